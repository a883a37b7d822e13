"""``symkin``: exit codes, one-line errors, help and version for every command."""

import signal
import subprocess
import sys

import pytest

from symkin.cli import main
from symkin.files import Terminated
from tests.cli.conftest import run


@pytest.mark.parametrize(("argv", "message"), [
    (["derive", "hovercraft"], "unknown robot 'hovercraft'"),
    (["derive", "mecanum", "--emit", "numpy,fortran"], "unknown target 'fortran'"),
    (["show", "nothere.toml"], "nothere.toml: cannot read"),
    (["check", "mecanum", "--samples", "0"], "--samples must be at least 1"),
])
def test_user_mistakes_give_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and message in err and err.startswith("symkin: error:")


def test_bad_description_from_the_console_has_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[robot]\nname = "bad"\n[[wheels]]\nname = "w"\ntype = "hover"\n')
    result = subprocess.run([sys.executable, "-m", "symkin", "derive", str(path)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip() == (
        f"symkin: error: {path}: wheels[0] (w).type: unknown wheel type 'hover' "
        "(allowed: fixed, steered, castor, swedish)"
    )


def test_help_everywhere(capsys):
    for argv in (["--help"], ["derive", "--help"], ["check", "--help"], ["show", "--help"],
                 ["list", "--help"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 0
        assert "usage: symkin" in capsys.readouterr().out


def test_version(capsys):
    import symkin

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"symkin {symkin.__version__}"


@pytest.mark.parametrize("table, fragment", [
    ("radius_middle = 0.1", "calibration.radius_middle: not a declared parameter, and no wheel"),
    ("radius_left = -0.1", "calibration.radius_left: must be positive"),
])
def test_bad_calibration_keys_exit_2_with_one_line(capsys, tmp_path, table, fragment):
    from tests.conftest import calibrated_diffdrive

    path = calibrated_diffdrive(tmp_path, f"\n[calibration]\n{table}\n")
    for command in ("derive", "show", "check"):
        code, _, err = run(capsys, command, str(path))
        lines = [line for line in err.splitlines() if not line.startswith(("deriving", "  "))]
        assert code == 2 and len(lines) == 1 and fragment in lines[0], err


def test_a_signal_while_a_module_is_imported_ends_the_run_without_a_traceback(
        monkeypatch, capsys):
    """A SIGINT that lands in a class body's __set_name__ (a dataclass field of a module the
    command imports late) reaches the CLI as the RuntimeError Python 3.11 wraps it in; a
    SIGTERM during a C extension's initialisation as an ImportError."""
    import symkin.cli.list_ as list_command

    class Interrupting:
        def __set_name__(self, owner, name):
            raise KeyboardInterrupt

    def importing(args):
        type("ImportOptions", (), {"xacro_args": Interrupting()})  # as the import would
        return 0

    monkeypatch.setattr(list_command, "run", importing)
    assert main(["list"]) == 130
    assert capsys.readouterr().err == "symkin: interrupted\n"

    def extension(args):  # what CPython raises when a C extension's init is interrupted
        try:
            raise Terminated(signal.SIGTERM)
        except Terminated as exc:
            raise ImportError("initialization failed") from exc

    monkeypatch.setattr(list_command, "run", extension)
    assert main(["list"]) == 143
    assert capsys.readouterr().err == "symkin: terminated\n"

    def failing(args):
        raise RuntimeError("a bug, not a signal")

    monkeypatch.setattr(list_command, "run", failing)
    with pytest.raises(RuntimeError, match="a bug"):
        main(["list"])
