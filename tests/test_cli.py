"""The command line: outputs, exit codes and one-line errors."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symkin.cli import main
from symkin.verify import check as check_module


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list_shows_presets_with_type_and_wheel_count(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0
    lines = {line.split()[0]: line.split() for line in out.splitlines()[1:]}
    assert set(lines) == {"ackermann", "diffdrive", "mecanum", "omni3", "omni4", "swerve4",
                          "tricycle"}
    assert lines["mecanum"][1:5] == ["(3,0)", "holonomic", "4", "4"]
    assert lines["ackermann"][1:5] == ["(1,1)", "non-holonomic", "3", "2"]
    assert lines["swerve4"][1] == "(1,2)"


def test_show_prints_the_model(capsys):
    code, out, _ = run(capsys, "show", "diffdrive")
    assert code == 0
    assert "type (2,0)" in out and "J# =" in out and "v_left [m/s]" in out
    code, out, _ = run(capsys, "show", "mecanum", "--misaligned")
    assert code == 0 and "_g00 = _j00**2 + _j10**2" in out and "sin(delta_front_left)" in out


def test_show_draws_a_large_nominal_form_through_its_named_terms(capsys):
    """Five uneven omniwheels: J# expanded has entries of thousands of nodes (drawing them
    took 12 s and gave a page of art); shown through the terms of the Gram inverse."""
    robot = Path(__file__).parent / "corpus" / "good" / "omni5_polar.toml"
    code, out, _ = run(capsys, "show", str(robot))
    assert code == 0 and "J# through named terms:" in out
    assert "_det = _c00*_g00 + _c01*_g01 + _c02*_g02" in out
    assert max(len(line) for line in out.splitlines()) < 2000


def test_derive_writes_every_target_into_robot_folder(capsys, tmp_path):
    code, out, err = run(capsys, "derive", "omni3", "--emit", "all", "--out", str(tmp_path))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "omni3").iterdir()) == [
        "omni3.h", "omni3.tex", "omni3.xml", "omni3_casadi.py", "omni3_numpy.py"]
    assert "deriving omni3" in err and "rendering latex" in err
    assert str(tmp_path / "omni3" / "omni3_numpy.py") in out
    # no temporary files are left behind
    assert not list((tmp_path / "omni3").glob(".*"))


def test_derive_angular_speeds(capsys, tmp_path):
    code, _, _ = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(tmp_path),
                     "--wheel-speed", "angular", "-q")
    assert code == 0
    text = (tmp_path / "diffdrive" / "diffdrive_numpy.py").read_text()
    assert "phidot_left [rad/s]" in text


def test_user_description_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "mybot.toml"
    path.write_text(preset_path("tricycle").read_text().replace('name = "tricycle"',
                                                                 'name = "mybot"'))
    code, out, _ = run(capsys, "derive", str(path), "--emit", "numpy", "--out",
                       str(tmp_path / "out"), "-q")
    assert code == 0 and (tmp_path / "out" / "mybot" / "mybot_numpy.py").exists()
    code, out, _ = run(capsys, "check", str(path), "--samples", "4", "-q")
    assert code == 0 and "all" in out.splitlines()[-1]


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


def test_check_passes_and_prints_a_table(capsys):
    code, out, _ = run(capsys, "check", "ackermann", "--samples", "5", "--seed", "7", "-q")
    assert code == 0
    assert "fk_global" in out and "FK(IK(xi)) = xi" in out and "FAIL" not in out


def test_check_fails_naming_function_and_target_when_a_target_is_broken(capsys, monkeypatch):
    original = check_module.numpy_target

    def broken(model, generated):
        module = original(model, generated)
        good = module.fk_global
        module.fk_global = lambda pose, u, params=None: good(pose, u, params) * (1 + 1e-9)
        return module

    monkeypatch.setattr(check_module, "numpy_target", broken)
    code, out, _ = run(capsys, "check", "mecanum", "--samples", "3", "-q")
    assert code == 1
    assert "fk_global (numpy)" in out.splitlines()[-1]
    fk_line = next(line for line in out.splitlines() if line.split()[0] == "fk_global")
    assert "FAIL" in fk_line


def test_environment_errors_are_one_line_too(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(blocker),
                       "-q")
    assert code == 2 and err.count("\n") == 1 and str(blocker) in err
    (tmp_path / "gen" / "diffdrive").mkdir(parents=True)
    code, _, err = run(capsys, "check", "diffdrive", "--generated", str(tmp_path / "gen"), "-q")
    assert code == 2 and "diffdrive_numpy.py: not generated" in err


def test_steered_wheel_on_the_fixed_axle_is_refused_cleanly(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "odd.toml"
    path.write_text(preset_path("tricycle").read_text().replace('\nx = "W"', "\nx = 0"))
    code, _, err = run(capsys, "derive", str(path), "-q")
    assert code == 2 and "no regular parametrisation" in err


def test_generated_code_names_the_description_file_not_the_typed_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "sub" / "mybot.toml"
    path.parent.mkdir()
    path.write_text(preset_path("diffdrive").read_text().replace('name = "diffdrive"',
                                                                 'name = "mybot"'))
    run(capsys, "derive", str(path), "--emit", "numpy,c", "--out", str(tmp_path / "o"), "-q")
    text = (tmp_path / "o" / "mybot" / "mybot_numpy.py").read_text()
    assert "Generated from mybot.toml" in text and str(tmp_path) not in text


@pytest.mark.parametrize(("target", "runner"), [("casadi", "CasadiRunner"), ("c", "CRunner")])
def test_check_names_a_broken_casadi_or_c_target(capsys, monkeypatch, target, runner):
    from symkin.verify import runners

    cls = getattr(runners, runner)
    original = cls.call

    def broken(self, spec, args, params):
        status, value = original(self, spec, args, params)
        return status, value * (1 + 1e-8) if spec.name == "dfdu" else value

    monkeypatch.setattr(cls, "call", broken)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "3", "-q")
    assert code == 1 and f"dfdu ({target})" in out.splitlines()[-1]


def test_simulate_primitive_and_trajectory_with_csv_and_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "simulate", "mecanum", "--primitive", "left")
    assert code == 0 and "x = 0.000000 m, y = 5.000000 m" in out
    csv, png = tmp_path / "run.csv", tmp_path / "run.png"
    code, out, _ = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                       "--set", "delta_left=5deg", "--set", "delta_right=2deg",
                       "--neglect-misalignment", "--csv", str(csv), "--plot", str(png))
    assert code == 0 and "position RMSE 2.819e-02 m" in out
    assert csv.read_text().splitlines()[0] == "t,x,y,theta,x_ref,y_ref,theta_ref"
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_monte_carlo(capsys):
    code, out, err = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                         "--misalign-spread", "1deg", "--samples", "500")
    assert code == 0 and "500 robots" in out and "p95" in out and "rollouts" in err


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "diffdrive"], "exactly one of --primitive"),
    (["simulate", "diffdrive", "--primitive", "jump"], "unknown primitive 'jump'"),
    (["simulate", "omni4", "--primitive", "jump"], "unknown primitive 'jump' for omni4 "
     "(available: forward, backward, left, right, rotate_ccw, rotate_cw)"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--set", "delta_nose=1deg"],
     "has no parameter 'delta_nose'"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--set", "L"], "expected NAME=VALUE"),
    (["simulate", "ackermann", "--trajectory", "lemniscate", "--T", "40", "--set", "W=1.5"],
     "would need a steering angle"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--hold-heading"],
     "needs a holonomic robot"),
])
def test_simulate_mistakes_are_one_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1


@pytest.mark.parametrize(("argv", "message"), [
    (["--T", "0"], "--T must be a positive"),
    (["--T", "-1"], "--T must be a positive"),
    (["--dt", "nan"], "--dt must be a positive"),
    (["--T", "1e12"], "at most"),
    (["--dt", "0.3"], "not a whole number"),
    (["--T", "10.005", "--dt", "0.01"], "not a whole number"),
    (["--seed", "-1"], "--seed must be >= 0"),
    (["--set", "L=0"], "L must be positive"),
    (["--misalign-spread", "1deg", "--csv", "x.csv"], "--csv is not available"),
])
def test_simulate_refuses_bad_numbers(capsys, argv, message):
    code, _, err = run(capsys, "simulate", "diffdrive", "--primitive", "forward", *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_check_fails_a_nan_and_does_not_pass_it(capsys, monkeypatch):
    from symkin.verify import runners

    original = runners.NumpyRunner.call

    def nan_fk(self, spec, args, params):
        status, value = original(self, spec, args, params)
        return status, value * np.nan if spec.name == "fk_global" else value

    monkeypatch.setattr(runners.NumpyRunner, "call", nan_fk)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "2", "--targets", "numpy",
                       "-q")
    assert code == 1 and "fk_global (numpy)" in out.splitlines()[-1]


def test_version(capsys):
    import symkin

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"symkin {symkin.__version__}"


def test_signed_option_values_reach_the_validation(capsys):
    """'--misalign-spread -1deg' is a value, not an option: symkin's own message, not
    argparse's 'expected one argument'."""
    code, _, err = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                       "--misalign-spread", "-1deg")
    assert code == 2 and "--misalign-spread must be a positive angle" in err
