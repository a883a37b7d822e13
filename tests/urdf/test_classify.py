"""The importer's decisions on small URDFs written here: swerve modules (actuated continuous
steering), a world link on a floating joint, actuation read from transmissions, --driven,
passive swivels, nested steering joints (refused), the description's own grammar."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin import SymkinError
from symkin.cli import main
from symkin.derivation import derive
from symkin.description.domain import numeric
from symkin.urdf import ImportOptions, import_description, load_urdf
from symkin.verify.check import numpy_target


def _wheel(name: str, parent: str, xyz: str, radius: float = 0.05, rpy: str = "-1.5707963 0 0"
           ) -> str:
    return f"""
  <joint name="{name}_joint" type="continuous">
    <parent link="{parent}"/><child link="{name}"/>
    <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="0 0 1"/>
  </joint>
  <link name="{name}"><collision><geometry><cylinder radius="{radius}" length="0.03"/>
  </geometry></collision></link>"""


def _module(name: str, x: float, y: float, steer_type: str = "continuous", trail: float = 0.0
            ) -> str:
    limit = '<limit lower="-1.2" upper="1.2" effort="1" velocity="1"/>' \
        if steer_type == "revolute" else ""
    return f"""
  <joint name="{name}_steer_joint" type="{steer_type}">
    <parent link="base_link"/><child link="{name}_module"/>
    <origin xyz="{x} {y} 0"/><axis xyz="0 0 1"/>{limit}
  </joint>
  <link name="{name}_module"/>""" + _wheel(name, f"{name}_module", f"{-trail} 0 0")


def _write(tmp_path, body: str, extra: str = "", name: str = "robot.urdf"):
    path = tmp_path / name
    path.write_text(f'<robot name="testbot">\n  <link name="base_link"/>{body}\n{extra}'
                    "</robot>\n")
    return path


def _control(*joints: tuple[str, str]) -> str:
    inner = "".join(f'<joint name="{j}"><command_interface name="{kind}"/></joint>'
                    for j, kind in joints)
    return f'<ros2_control name="c" type="system">{inner}</ros2_control>\n'


def test_swerve_modules_are_steered_wheels_without_limits(tmp_path, capsys):
    corners = [("fl", 0.3, 0.25), ("fr", 0.3, -0.25), ("rl", -0.3, 0.25), ("rr", -0.3, -0.25)]
    body = "".join(_module(n, x, y) for n, x, y in corners)
    control = _control(*[(f"{n}_steer_joint", "position") for n, _, _ in corners],
                       *[(f"{n}_joint", "velocity") for n, _, _ in corners])
    path = _write(tmp_path, body, control)
    robot, _ = load_urdf(path)
    assert [w.type.value for w in robot.wheels] == ["steered"] * 4
    assert all(w.steer_limit is None and w.driven for w in robot.wheels)
    assert [w.steer_joint for w in robot.wheels] == [f"{n}_steer_joint" for n, _, _ in corners]
    module = numpy_target(derive(robot), None)
    twist = np.array([0.4, 0.3, 0.5])
    u = np.asarray(module.ik_local(twist), dtype=float)
    for i, (_, x, y) in enumerate(corners):  # each wheel rolls along its contact velocity
        cx, cy = twist[0] - twist[2] * y, twist[1] + twist[2] * x
        assert abs(abs(u[i]) - math.hypot(cx, cy)) < 1e-9
        assert abs(math.remainder(u[4 + i] - math.atan2(cy, cx), math.pi)) < 1e-9
    assert main(["check", str(path), "--samples", "3", "--targets", "numpy", "-q"]) == 0


def test_a_passive_swivel_is_a_castor_and_a_limited_one_steers(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    swivel = _module("front", 0.3, 0.0, "continuous", trail=0.04)
    robot, imported = load_urdf(_write(tmp_path, body + swivel))
    assert [w.type.value for w in robot.wheels] == ["fixed", "fixed", "castor"]
    assert float(robot.wheels[2].offset) == pytest.approx(0.04)
    assert "castor wheel (the continuous vertical-axis joint front_steer_joint above it: not " \
        "actuated), offset 0.04 m" in imported.text
    steered = _module("front", 0.3, 0.0, "revolute")
    robot, imported = load_urdf(_write(tmp_path, body + steered, name="steered.urdf"))
    assert [w.type.value for w in robot.wheels] == ["fixed", "fixed", "steered"]
    assert float(robot.wheels[2].steer_limit) == pytest.approx(1.2)


def test_actuation_from_transmissions_and_the_driven_option(tmp_path):
    body = (_wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
            + _wheel("idler", "base_link", "-0.3 0 0"))
    transmissions = "".join(f'<transmission name="t_{s}"><joint name="{s}_joint">'
                            "<hardwareInterface>VelocityJointInterface</hardwareInterface>"
                            "</joint></transmission>" for s in ("left", "right"))
    path = _write(tmp_path, body, transmissions)
    robot, imported = load_urdf(path)
    assert [w.driven for w in robot.wheels] == [True, True, False]
    assert "driven: left_joint, right_joint (the file's ros2_control/transmission joints)" \
        in imported.text
    robot, imported = load_urdf(path, ImportOptions(driven=("left_joint", "idler_joint")))
    assert [w.driven for w in robot.wheels] == [True, False, True]
    assert "(--driven)" in imported.text


def test_a_world_link_on_a_floating_joint_is_not_the_body(tmp_path):
    body = _wheel("left", "base_link", "0.1 0.2 0") + _wheel("right", "base_link", "0.1 -0.2 0")
    path = tmp_path / "world.urdf"
    path.write_text('<robot name="w"><link name="world"/>'
                    '<joint name="float" type="floating"><parent link="world"/>'
                    '<child link="base_link"/><origin xyz="5 5 0" rpy="0 0 1"/></joint>'
                    f'<link name="base_link"/>{body}</robot>')
    robot, imported = load_urdf(path)
    values = robot.nominal()
    assert [numeric(w.x, values) for w in robot.wheels] == pytest.approx([0.1, 0.1])
    assert "base frame: link base_link (the root world holds it by a floating joint)" in \
        imported.text


def test_two_steering_joints_above_one_wheel_are_refused(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + f"""
  <joint name="outer" type="revolute"><parent link="base_link"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="a"/>
  <joint name="inner" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="b"/>{_wheel("odd", "b", "0 0 0")}"""
    with pytest.raises(SymkinError, match="two vertical-axis joints above the wheel"):
        import_description(_write(tmp_path, body))


def test_uneven_wheels_get_parameters_per_axle(tmp_path):
    """Front and rear radii and tracks differ: one parameter each, named by the axle."""
    body = (_wheel("fl", "base_link", "0.3 0.25 0.06", 0.06) +
            _wheel("fr", "base_link", "0.3 -0.25 0.06", 0.06) +
            _wheel("rl", "base_link", "-0.2 0.3 0.08", 0.08) +
            _wheel("rr", "base_link", "-0.2 -0.3 0.08", 0.08))
    robot, imported = load_urdf(_write(tmp_path, body))
    declared = {p.name: float(p.value) for p in robot.parameters if p.misalignment_of is None}
    assert declared == {"front_wheel_radius": 0.06, "rear_wheel_radius": 0.08,
                        "front_track": 0.5, "rear_track": 0.6, "front_axle": 0.3,
                        "rear_axle": 0.2, "lateral_weight": 1.0}
    assert 'x = "-rear_axle"' in imported.text and 'y = "front_track/2"' in imported.text
    assert 'forward = "contact"' in imported.text  # two axles of fixed wheels


def test_a_yawed_mount_beyond_rounding_is_a_misalignment(tmp_path):
    body = (_wheel("left", "base_link", "0 0.2 0", rpy="-1.5707963 0 0.01") +
            _wheel("right", "base_link", "0 -0.2 0"))
    robot, imported = load_urdf(_write(tmp_path, body))
    assert float(robot.parameter("delta_left").value) == pytest.approx(0.01, abs=1e-7)
    assert float(robot.parameter("delta_right").value) == 0
    assert "kept as the misalignment delta" in imported.text
    # within ROUNDING (0.002 rad) it is taken as rounding of the written rpy
    body = (_wheel("left", "base_link", "0 0.2 0", rpy="-1.5707963 0 0.0015") +
            _wheel("right", "base_link", "0 -0.2 0"))
    robot, imported = load_urdf(_write(tmp_path, body, name="rounded.urdf"))
    assert float(robot.parameter("delta_left").value) == 0
    assert "rpy 0.0015 taken as 0 deg (written rounded, as 1.57 for pi/2): joint 'left_joint'" \
        in imported.text


def test_simulate_takes_a_urdf(tmp_path, capsys):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    path = _write(tmp_path, body)
    assert main(["simulate", str(path), "--primitive", "forward", "--T", "1", "-q"]) == 0
    out = capsys.readouterr().out
    assert "final pose: x = " in out


def test_wheel_names_step_around_the_parameters(tmp_path):
    body = _wheel("track", "base_link", "0 0.2 0") + _wheel("steer", "base_link", "0 -0.2 0")
    robot, _ = load_urdf(_write(tmp_path, body))
    assert [w.name for w in robot.wheels] == ["track_2", "steer_2"]
    assert [w.joint for w in robot.wheels] == ["track_joint", "steer_joint"]


def test_a_swivel_without_trail_in_a_file_without_actuation_needs_the_users_word(tmp_path):
    corners = [("fl", 0.3, 0.25), ("fr", 0.3, -0.25), ("rl", -0.3, 0.25), ("rr", -0.3, -0.25)]
    path = _write(tmp_path, "".join(_module(n, x, y) for n, x, y in corners))
    with pytest.raises(SymkinError, match=r"joint fl_steer_joint: a continuous vertical-axis "
                       r"joint right above wheel fl_joint \(no trail\), and the file says "
                       r"nothing about actuation: a swerve module \(give --steered "
                       r"fl_steer_joint\) or a castor \(give --castor fl_steer_joint\)\?"):
        import_description(path)
    steers = tuple(f"{n}_steer_joint" for n, _, _ in corners)
    robot, imported = load_urdf(path, ImportOptions(steered=steers))
    assert [w.type.value for w in robot.wheels] == ["steered"] * 4
    assert "(no limit, --steered)" in imported.text
    assert "--steered fl_steer_joint,fr_steer_joint" in imported.text.splitlines()[0]
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    path = _write(tmp_path, body + _module("front", 0.3, 0.0), name="castor.urdf")
    robot, _ = load_urdf(path, ImportOptions(castors=("front_steer_joint",)))
    assert [w.type.value for w in robot.wheels] == ["fixed", "fixed", "castor"]
    with pytest.raises(SymkinError, match="--steered left_joint: not a vertical-axis joint "
                       r"above a wheel \(those are: front_steer_joint\)"):
        import_description(path, ImportOptions(castors=("front_steer_joint",),
                                               steered=("left_joint",)))


def test_a_round_link_on_a_horizontal_joint_above_the_ground_is_not_a_wheel(tmp_path):
    """A mobile manipulator's shoulder (a cylinder on a horizontal revolute joint, 0.5 m up)
    is not a wheel, and the castor below stays a castor."""
    body = (_wheel("left", "base_link", "0 0.2 0.05") + _wheel("right", "base_link",
                                                              "0 -0.2 0.05")
            + _wheel("shoulder", "base_link", "0.1 0 0.5", 0.04)
            + '<joint name="ball_joint" type="fixed"><parent link="base_link"/>'
              '<child link="ball"/><origin xyz="-0.2 0 0.02"/></joint><link name="ball">'
              '<collision><geometry><sphere radius="0.02"/></geometry></collision></link>')
    robot, imported = load_urdf(_write(tmp_path, body))
    assert [(w.name, w.type.value) for w in robot.wheels] == [
        ("left", "fixed"), ("right", "fixed"), ("ball", "castor")]
    assert "joint shoulder_joint: turns about a horizontal axis with a cylinder, but 0.46 m " \
        "above the ground the wheels touch: not a wheel" in imported.text
    assert any("shoulder_joint" in w for w in imported.warnings)


def test_a_toed_wheel_is_misaligned_from_the_axle_up_to_ten_degrees(tmp_path):
    """A 10 deg toe is a misalignment of the straight wheel (not 15 deg minus 5)."""
    toe = math.radians(10)
    body = (_wheel("left", "base_link", "0 0.2 0", rpy=f"-1.5707963 0 {-toe!r}") +
            _wheel("right", "base_link", "0 -0.2 0", rpy=f"-1.5707963 0 {toe!r}"))
    robot, imported = load_urdf(_write(tmp_path, body))
    assert float(robot.parameter("delta_left").value) == pytest.approx(-toe, abs=1e-7)
    assert float(robot.parameter("delta_right").value) == pytest.approx(toe, abs=1e-7)
    assert 'forward = "contact"' not in imported.text


def test_steering_limits_must_reach_both_sides(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    module = _module("front", 0.3, 0.0, "revolute").replace('lower="-1.2"', 'lower="0.1"')
    with pytest.raises(SymkinError, match=r"joint front_steer_joint: steering limits \[0.1, "
                       r"1.2\] rad do not reach both sides of straight ahead"):
        import_description(_write(tmp_path, body + module))


def test_rear_steered_wheels_are_not_coupled_as_a_front_axle(tmp_path):
    """Steered knuckles behind the fixed axle: each steers on its own input, and at zero
    steering every wheel rolls forward (no coupling whose wheelbase is negative)."""
    body = (_wheel("fl", "base_link", "0.5 0.2 0") + _wheel("fr", "base_link", "0.5 -0.2 0")
            + _module("rl", -0.5, 0.2, "revolute") + _module("rr", -0.5, -0.2, "revolute"))
    robot, imported = load_urdf(_write(tmp_path, body))
    assert not robot.steering and "exact Ackermann" not in imported.text
    values = robot.nominal()
    for w in robot.wheels:  # alpha + beta = pi/2: rolls along +x at zero steering
        assert math.remainder(numeric(w.alpha + w.beta, values) - math.pi / 2,
                              2 * math.pi) == pytest.approx(0, abs=1e-12)


def test_a_mecanum_pattern_negates_any_angle(tmp_path):
    from symkin.urdf.inputs import negated as _negated

    assert [_negated(t) for t in ("45deg", "-45deg", "pi/4", "-40deg-5deg", "a+b")] == [
        "-45deg", "45deg", "-pi/4", "-(-40deg-5deg)", "-(a+b)"]


def test_joint_names_ros_cannot_carry_are_left_out_with_a_note(tmp_path):
    body = (_wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
            ).replace("left_joint", "left wheel joint")
    robot, imported = load_urdf(_write(tmp_path, body))
    assert [w.joint for w in robot.wheels] == [None, "right_joint"]
    assert [w.name for w in robot.wheels] == ["left_wheel", "right"]
    assert "joint 'left wheel joint': not a name ROS 2 parameters take" in imported.text


def test_a_misspelled_xacro_argument_is_refused(capsys):
    from tests.conftest import ROOT

    rover = ROOT / "examples" / "urdf" / "rover.urdf.xacro"
    assert main(["import", str(rover), "--xacro-arg", "wheel_radiu:=0.06"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"symkin: error: {rover}: xacro: --xacro-arg wheel_radiu: no file declares "
                   "or reads this argument (wheel_radius)")
