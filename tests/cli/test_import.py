"""``symkin import``: where the description goes (the import itself: tests/urdf)."""

import pytest

from tests.cli.conftest import assert_refused


@pytest.mark.parametrize(("out", "message"), [
    ("", "--out '': an empty path (name a file)"),
    ("adir", "--out adir: is a folder, not a file"),
    ("adir/", "--out adir/: names a folder, not a file"),
    ("afile/robot.toml", "--out afile/robot.toml: {tmp}/afile is a file, not a folder"),
    ("ro/robot.toml", "--out ro/robot.toml: {tmp}/ro is not writable"),
])
def test_a_bad_destination_is_refused_before_the_import(capsys, places, no_work, out, message):
    assert_refused(capsys, places, ["import", "robot.urdf", "--out", out], message)
