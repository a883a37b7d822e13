"""``NAME=VALUE`` assignments read against a robot (``symkin simulate --set``)."""

import math

import pytest

from symkin.description import load_robot
from symkin.description.assignments import parse_assignments
from symkin.errors import SymkinError


def test_values_in_the_description_grammar_are_read_in_si_units():
    robot = load_robot("diffdrive")
    values = parse_assignments(robot, ["delta_left=2deg", "L=0.5"], "--set")
    assert values == {"delta_left": pytest.approx(math.radians(2)), "L": 0.5}
    assert parse_assignments(robot, [], "--set") == {}


@pytest.mark.parametrize(("items", "message"), [
    (["L"], "--set 'L': expected NAME=VALUE"),
    (["delta_nose=1deg"], "--set 'delta_nose=1deg': diffdrive has no parameter 'delta_nose' "
     "(parameters: "),
    (["L=half"], "--set 'L=half': "),
    (["L=0"], "--set 'L=0': L must be positive, got 0 m"),
    (["delta_left=95deg"], "a misalignment must be below 90 deg"),
])
def test_a_bad_assignment_is_one_line_naming_the_option(items, message):
    with pytest.raises(SymkinError) as info:
        parse_assignments(load_robot("diffdrive"), items, "--set")
    assert message in str(info.value) and "\n" not in str(info.value)
