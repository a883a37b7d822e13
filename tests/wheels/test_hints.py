"""The hints on the wheel kinds (what the targets and the physics read instead of the type):
their values per kind, no comparison with a ``WheelType`` member outside ``symkin.wheels``,
and a toy kind registered in place of the fixed one that the MJCF writer, its readback and
the ROS 2 controller choice follow."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from symkin import derive, load_robot
from symkin.targets.mjcf.writer import mjcf_xml
from symkin.targets.ros2 import controller_for
from symkin.wheels import KINDS, WheelBody, WheelKind, WheelType

ROOT = Path(__file__).resolve().parents[2] / "symkin"


def test_the_hints_of_each_kind():
    hints = {t: (k.has_rollers, k.body, k.not_driven is None) for t, k in KINDS.items()}
    assert hints == {WheelType.FIXED: (False, WheelBody.DISC, True),
                     WheelType.STEERED: (False, WheelBody.DISC, True),
                     WheelType.CASTOR: (False, WheelBody.BALL, False),
                     WheelType.SWEDISH: (True, WheelBody.ROLLERS, True)}


def _member_comparisons(path: Path) -> list[int]:
    """Lines of ``path`` that compare (is, ==, in, ...) with ``WheelType.<MEMBER>``."""
    def member(node: ast.expr) -> bool:
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            return any(member(e) for e in node.elts)
        return (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id == "WheelType")

    tree = ast.parse(path.read_text(), filename=str(path))
    lines = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Compare)
             and any(member(e) for e in (n.left, *n.comparators))]
    lines += [n.lineno for n in ast.walk(tree)
              if isinstance(n, ast.MatchValue) and member(n.value)]
    return lines


def test_only_the_kinds_compare_with_a_wheel_type():
    outside = [p for p in sorted(ROOT.rglob("*.py")) if p.relative_to(ROOT).parts[0] != "wheels"]
    found = [f"{path.relative_to(ROOT.parent)}:{line}"
             for path in outside for line in _member_comparisons(path)]
    assert found == [], "ask the wheel's kind (symkin.wheels) instead"


def test_the_check_sees_a_comparison(tmp_path):
    path = tmp_path / "ladder.py"
    path.write_text("a = w.type is WheelType.CASTOR\nb = w.type in (WheelType.FIXED, x)\n"
                    "match w.type:\n    case WheelType.SWEDISH:\n        pass\n")
    assert _member_comparisons(path) == [1, 2, 4]


class BallCastor(WheelKind):
    """A toy fifth kind: a ball transfer unit, which constrains nothing, takes no offset and
    is a frictionless ball in a physical model; registered for ``type = "fixed"`` so that any
    code still reading the type would treat it as a fixed wheel."""

    type = WheelType.FIXED
    slides = False
    constrains = False
    not_driven = "a ball cannot be driven"
    body = WheelBody.BALL


BALL = """
[[wheels]]
name = "ball"
type = "fixed"
x = 0.35
y = 0
beta = 0
radius = 0.03
driven = false
"""


@pytest.fixture
def ball_robot(monkeypatch, tmp_path):
    """The mecanum preset with a passive ball ahead of it, read with the toy kind."""
    monkeypatch.setitem(KINDS, WheelType.FIXED, BallCastor())
    preset = ROOT / "description" / "presets" / "mecanum.toml"
    path = tmp_path / "mecanum_ball.toml"
    path.write_text(preset.read_text().replace('name = "mecanum"', 'name = "mecanum_ball"')
                    + BALL)
    return load_robot(path)


def test_the_ros2_controller_choice_asks_the_kind(ball_robot):
    # as a fixed wheel the ball would be refused ("a passive fixed wheel beside Swedish ones")
    controller = controller_for(ball_robot)
    assert controller.name == "mecanum_drive_controller"
    assert any(note.startswith("Passive wheels ball (castor or free Swedish) constrain "
                               "nothing") for note in controller.notes)


def test_the_mjcf_writer_and_its_readback_ask_the_kind(ball_robot, tmp_path):
    model = derive(ball_robot)
    xml = mjcf_xml(model)
    assert 'name="castor_ball"' in xml  # a ball of the chassis, as the castors are
    assert "spin_ball" not in xml and "wheel ball" not in xml
    pytest.importorskip("mujoco")
    from symkin.targets.mjcf.readback import mjcf_problems, mjcf_rows, model_rows

    path = tmp_path / "mecanum_ball.xml"
    path.write_text(xml)
    assert mjcf_problems(model, path) == []
    assert mjcf_rows(model, path) == pytest.approx(model_rows(model), abs=1e-9)
