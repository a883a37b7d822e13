"""``symkin list``: the presets with their structural class."""

from tests.cli.conftest import run


def test_list_shows_presets_with_type_and_wheel_count(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0
    lines = {line.split()[0]: line.split() for line in out.splitlines()[1:]}
    assert set(lines) == {"ackermann", "car4", "diffdrive", "mecanum", "omni3", "omni4",
                          "skid4", "skid6", "swerve4", "tricycle"}
    assert lines["mecanum"][1:5] == ["(3,0)", "holonomic", "4", "4"]
    assert lines["ackermann"][1:5] == ["(1,1)", "non-holonomic", "3", "2"]
    assert lines["swerve4"][1] == "(1,2)"
