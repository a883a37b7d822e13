"""Every output option of every command against every bad destination, in one table: each is
refused in one line naming the option and the path, exit 2, before any work (deriving,
importing, fitting, the paper: ``no_work`` fails the test if one starts; and within 2 s), and
nothing is written. A destination whose folders do not exist yet is no mistake: every command
creates them (the nearest existing one must be a writable folder)."""

import time

import pytest

from symkin.description import preset_path
from tests.cli.conftest import assert_refused, run
from tests.conftest import ROOT

LOG = "run.csv"  # calibrate's log: never read, the destinations are refused first
# (command line with {} for the destination, the option, "file" or "folder", a file name)
OPTIONS = [
    (["derive", "diffdrive", "--out", "{}"], "--out", "folder", ""),
    (["paper", "--out", "{}"], "--out", "folder", ""),
    (["simulate", "diffdrive", "--primitive", "forward", "--csv", "{}"], "--csv", "file",
     "run.csv"),
    (["simulate", "diffdrive", "--primitive", "forward", "--plot", "{}"], "--plot", "file",
     "run.png"),
    (["calibrate", "diffdrive", LOG, "--out", "{}"], "--out", "file", "cal.toml"),
    (["calibrate", "diffdrive", LOG, "--plot", "{}"], "--plot", "file", "residuals.png"),
    (["calibrate", "--plan", "diffdrive", "--csv", "{}"], "--csv", "file", "plan.csv"),
    (["import", "robot.urdf", "--out", "{}"], "--out", "file", "robot.toml"),
]
# (destination, what is wrong with it) for each kind; NAME: the option's file name
BAD = {
    "file": [
        ("", "'': an empty path (name a file)"),
        (" ", "' ': an empty path (name a file)"),
        ("adir", "adir: is a folder, not a file"),  # a folder where a file is needed
        ("adir/", "adir/: names a folder, not a file"),
        ("afile/NAME", "afile/NAME: {tmp}/afile is a file, not a folder"),  # root too
        ("afile/sub/NAME", "afile/sub/NAME: {tmp}/afile is a file, not a folder"),
        ("ro/NAME", "ro/NAME: {tmp}/ro is not writable"),
        ("ro/new/NAME", "ro/new/NAME: {tmp}/ro is not writable"),
    ],
    "folder": [
        ("", "'': an empty path (name a folder)"),
        (" ", "' ': an empty path (name a folder)"),
        ("afile", "afile: is a file, not a folder"),  # a file where a folder is needed
        ("afile/sub", "afile/sub: {tmp}/afile is a file, not a folder"),
        ("ro", "ro: {tmp}/ro is not writable"),
        ("ro/sub", "ro/sub: {tmp}/ro is not writable"),
    ],
}
CASES = [(argv, option, destination.replace("NAME", name), problem.replace("NAME", name))
         for argv, option, kind, name in OPTIONS for destination, problem in BAD[kind]]


@pytest.mark.parametrize(("argv", "option", "destination", "problem"), CASES,
                         ids=[f"{a[0]}{' --plan' * ('--plan' in a)} {o} {d!r}"
                              for a, o, d, _ in CASES])
def test_every_bad_destination_of_every_command_is_refused_before_any_work(
        capsys, places, no_work, argv, option, destination, problem):
    start = time.perf_counter()
    assert_refused(capsys, places, [a.replace("{}", destination) for a in argv],
                   f"{option} {problem}")
    assert time.perf_counter() - start < 2.0


def test_the_table_has_every_output_option_of_every_command():
    """A new output option joins the table (or this fails): the options whose metavar names a
    file or a folder, over every command's parser."""
    from symkin.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    outputs = set()
    for name, sub in commands.items():
        for action in sub._actions:
            if action.option_strings and action.metavar in ("DIR", "FILE", "CALIBRATED.toml",
                                                             "ROBOT.toml"):
                outputs.add((name, action.option_strings[0]))
    # check --generated DIR reads a folder: not an output
    assert outputs - {("check", "--generated")} == {(a[0], o) for a, o, _, _ in OPTIONS}


def test_a_destination_under_missing_folders_is_created_by_every_command(capsys, tmp_path,
                                                                         monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = ROOT / "examples" / "calibration" / "diffdrive_squares.csv"
    urdf = ROOT / "examples" / "urdf" / "rover.urdf.xacro"
    written = {
        "new/d/diffdrive/diffdrive_numpy.py": ["derive", "diffdrive", "--emit", "numpy",
                                               "--out", "new/d", "-q"],
        "new/s/run.csv": ["simulate", "diffdrive", "--primitive", "forward", "--csv",
                          "new/s/run.csv", "-q"],
        "new/sp/run.png": ["simulate", "diffdrive", "--primitive", "forward", "--plot",
                           "new/sp/run.png", "-q"],
        "new/c/cal.toml": ["calibrate", "diffdrive", str(log), "--out", "new/c/cal.toml",
                           "-q"],
        "new/cp/residuals.png": ["calibrate", "diffdrive", str(log), "--plot",
                                 "new/cp/residuals.png", "-q"],
        "new/p/plan.csv": ["calibrate", "--plan", "diffdrive", "--csv", "new/p/plan.csv",
                           "-q"],
        "new/i/rover.toml": ["import", str(urdf), "--out", "new/i/rover.toml", "-q"],
    }
    for path, argv in written.items():
        code, out, err = run(capsys, *argv)
        assert code == 0 and (tmp_path / path).is_file(), (argv, err)
    assert preset_path("diffdrive").read_text() != (tmp_path / "new/c/cal.toml").read_text()
    # the paper (its work replaced: it takes half a minute) is given the folder to create
    import symkin.paper

    seen = []
    monkeypatch.setattr(symkin.paper, "write_paper",
                        lambda folder, settings, progress: seen.append(folder) or "report.md")
    assert run(capsys, "paper", "--out", "new/paper/report", "-q")[0] == 0
    assert [str(f) for f in seen] == ["new/paper/report"]
