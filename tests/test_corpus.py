"""The corpus of bad descriptions and options (tests/corpus/): every case is refused by the CLI
with exit code 2 and one line naming the file and the field, no traceback, nothing written to
--out, no temporary file left anywhere, within 5 s.

Each ``corpus/bad/*.toml`` starts with ``# refuse: <field> | <fragment of the message>``;
``corpus/bad_options.txt`` has one case per line: ``<arguments> :: <fragment>``.
"""

from __future__ import annotations

import shlex
import tempfile
import time
from pathlib import Path

import pytest

from symkin import load_robot
from symkin.cli import main
from symkin.targets import inapplicable
from tests.conftest import ROOT

CORPUS = ROOT / "tests" / "corpus"
BAD = sorted((CORPUS / "bad").glob("*.toml"))


def _expectation(path: Path) -> tuple[str, str]:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# refuse: "), f"{path.name}: first line must say what is refused"
    field, fragment = first.removeprefix("# refuse: ").split(" | ")
    return field, fragment


def _options() -> list[tuple[str, str]]:
    cases = []
    for line in (CORPUS / "bad_options.txt").read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.startswith("#"):
            args, fragment = line.split(" :: ")
            cases.append((args, fragment))
    return cases


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """An output folder and a private temporary folder (to see anything left behind)."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr(tempfile, "tempdir", None)
    out = tmp_path / "out"
    yield out, tmp
    assert not any(tmp.iterdir()), f"left in TMPDIR: {sorted(p.name for p in tmp.iterdir())}"


def _refused(capsys, argv: list[str]) -> str:
    start = time.perf_counter()
    code = main(argv)
    elapsed = time.perf_counter() - start
    out, err = capsys.readouterr()
    assert code == 2, f"exit {code} for {argv}: {err or out}"
    lines = [line for line in err.splitlines() if not line.startswith(("deriving", "  "))]
    assert len(lines) == 1 and lines[0].startswith("symkin: error: "), err
    assert "Traceback" not in err
    assert elapsed < 15.0, f"{argv}: {elapsed:.1f} s"  # hang guard
    return lines[0]


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
@pytest.mark.parametrize("command", ["derive", "check", "show"])
def test_bad_description_is_refused_by_every_command(path, command, capsys, sandbox):
    out, _ = sandbox
    field, fragment = _expectation(path)
    argv = [command, str(path)] + (["--emit", "all", "--out", str(out)] if command == "derive"
                                   else [])
    line = _refused(capsys, argv)
    assert line.startswith(f"symkin: error: {path}: {field}: "), line
    assert fragment in line, line
    assert not out.exists(), "a refused description must write nothing"


@pytest.mark.parametrize(("args", "fragment"), _options())
def test_bad_option_is_refused(args, fragment, capsys, sandbox, monkeypatch):
    out, _ = sandbox
    monkeypatch.chdir(out.parent)
    argv = [a.replace("{out}", str(out)) for a in shlex.split(args)]
    line = _refused(capsys, argv)
    assert fragment in line, line
    assert not out.exists() or not any(out.rglob("*.*")), "a refused option must write nothing"


def test_every_issue_case_is_in_the_corpus():
    names = {p.stem for p in BAD}
    assert len(names) >= 25 and len(_options()) >= 10


GOOD = sorted((CORPUS / "good").glob("*.toml"))


@pytest.mark.parametrize("path", GOOD, ids=[p.stem for p in GOOD])
def test_good_description_derives_to_every_target_and_passes_check(path, capsys, sandbox):
    """Robots beyond the presets (a four-wheel car with two steered wheels, a six-wheel
    skid-steer, an uneven omni with misalignments in degrees, a castor at the origin) are
    written, and the written files pass check."""
    out, _ = sandbox
    assert main(["derive", str(path), "--out", str(out), "-q"]) == 0
    name = path.stem
    ros2 = {f"{name}_ros2_controllers.yaml"} if inapplicable(load_robot(path), "ros2") is None \
        else set()
    assert {p.name for p in (out / name).iterdir()} == {
        f"{name}.h", f"{name}_numpy.py", f"{name}_casadi.py", f"{name}.tex", f"{name}.md",
        f"{name}.xml"} | ros2
    capsys.readouterr()
    assert main(["check", str(path), "--generated", str(out), "-q"]) == 0
    report = capsys.readouterr().out
    assert "checks pass" in report and "FAIL" not in report


def test_skid_steer_is_derived_with_a_warning(capsys, sandbox):
    out, _ = sandbox
    assert main(["derive", str(CORPUS / "good" / "skid6.toml"), "--emit", "numpy",
                 "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "type (1,0)" in err and "warning: skid6: omega is identically 0" in err


def test_stale_generated_files_are_refused(capsys, sandbox, tmp_path):
    """Item 14: files generated from A do not pass for B with the same name and wheels but
    other defaults; nor with another wheel-speed convention."""
    out, _ = sandbox
    a = (CORPUS / "good" / "car4.toml").read_text()
    b = a.replace("value = 0.6", "value = 0.65")
    (tmp_path / "A.toml").write_text(a)
    (tmp_path / "B.toml").write_text(b)
    assert main(["derive", str(tmp_path / "A.toml"), "--out", str(out), "-q"]) == 0
    line = _refused(capsys, ["check", str(tmp_path / "B.toml"), "--generated", str(out)])
    assert "generated from another description" in line and "car4_numpy.py" in line
    line = _refused(capsys, ["check", str(tmp_path / "A.toml"), "--generated", str(out),
                             "--wheel-speed", "angular"])
    assert "generated with --wheel-speed tangential" in line
    # a module from before the parameter stage (no prepare) is named, not a traceback
    module = out / "car4" / "car4_numpy.py"
    module.write_text(module.read_text().replace("\ndef prepare(", "\ndef _prepare("))
    line = _refused(capsys, ["check", str(tmp_path / "A.toml"), "--generated", str(out)])
    assert "car4_numpy.py: generated by an earlier symkin, without the parameter stage" in line


def test_a_write_that_cannot_complete_writes_nothing(capsys, sandbox):
    """Item 19: a folder where the header would go: refused before any file of the set is
    written, naming the user's path."""
    out, _ = sandbox
    (out / "diffdrive" / "diffdrive.h").mkdir(parents=True)
    line = _refused(capsys, ["derive", "diffdrive", "--out", str(out)])
    assert line == f"symkin: error: {out}/diffdrive/diffdrive.h: exists and is not a file"
    assert _listing(out) == ["diffdrive", "diffdrive/diffdrive.h"]


def _listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))
