"""``symkin calibrate``: where the results go (the calibration itself:
tests/calibration/test_calibrate_cli.py)."""

import pytest

from tests.cli.conftest import assert_refused


@pytest.mark.parametrize(("argv", "message"), [
    (["--out", ""], "--out '': an empty path (name a file)"),
    (["--plot", ""], "--plot '': an empty path (name a file)"),
    (["--out", "adir"], "--out adir: is a folder, not a file"),
    (["--plot", "adir"], "--plot adir: is a folder, not a file"),
    (["--out", "afile/cal.toml"], "--out afile/cal.toml: {tmp}/afile is a file, not a folder"),
    (["--plot", "ro/residuals.png"], "--plot ro/residuals.png: {tmp}/ro is not writable"),
])
def test_a_bad_destination_is_refused_before_the_fit(capsys, places, no_work, argv, message):
    """A bad --out used to be found only after the fit."""
    assert_refused(capsys, places, ["calibrate", "diffdrive", "run.csv", *argv], message)


@pytest.mark.parametrize(("csv", "message"), [
    ("", "--csv '': an empty path (name a file)"),
    ("adir", "--csv adir: is a folder, not a file"),
    ("afile/plan.csv", "--csv afile/plan.csv: {tmp}/afile is a file, not a folder"),
    ("ro/plan.csv", "--csv ro/plan.csv: {tmp}/ro is not writable"),
])
def test_a_bad_plan_destination_is_refused_before_the_plan(capsys, places, no_work, csv,
                                                           message):
    assert_refused(capsys, places, ["calibrate", "--plan", "diffdrive", "--csv", csv], message)
