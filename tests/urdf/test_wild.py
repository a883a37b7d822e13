"""URDF layouts from public robot packages that the importer must read as their authors meant
(issue 25): the ros2_control car demo's virtual wheels and mimic joints, drive wheels declared
fixed, typos in ros2_control, left and right swapped, near-symmetric skid-steers, "no limit"
written as 1e16, castors of every shape, continuous Ackermann knuckles, mecanum wheels without
--swedish, and joints that would move a wheel freely.

Expected values are the files' own numbers (written in each test), the controllers' published
parameter names, and the bicycle and Ackermann formulas, never the importer's output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from symkin import SymkinError
from symkin.cli import main
from symkin.derivation import derive
from symkin.description.domain import numeric
from symkin.urdf import ImportOptions, import_description, load_urdf
from symkin.verify.check import numpy_target
from tests.conftest import ROOT
from tests.urdf.test_classify import _control, _module, _wheel, _write

CARLIKE = ROOT / "tests" / "urdf" / "fixtures" / "carlike.urdf.xacro"
WHEELBASE, TRACK, RADIUS, STEER_LIMIT = 0.30, 0.24, 0.045, 0.45  # the fixture's properties


def _ros2(argv: list[str], tmp_path, capsys) -> tuple[str, dict, str]:
    assert main(["derive", *argv, "--emit", "ros2", "--out", str(tmp_path), "-q"]) == 0
    out, err = capsys.readouterr()
    (path,) = out.split()
    data = yaml.safe_load(open(path).read())
    registered = data.pop("controller_manager")["ros__parameters"]
    ((name, block),) = data.items()
    assert registered == {name: {"type": registered[name]["type"]}}
    return name, block["ros__parameters"], err


def test_the_car_demo_commanding_its_virtual_wheels_is_their_bicycle(tmp_path, capsys):
    robot, imported = load_urdf(CARLIKE)
    values = robot.nominal()
    assert [(w.type.value, w.joint, w.steer_joint) for w in robot.wheels] == [
        ("fixed", "virtual_rear_wheel_joint", None),
        ("steered", None, "virtual_front_wheel_joint")]
    assert [numeric(w.x, values) for w in robot.wheels] == pytest.approx(
        [-WHEELBASE / 2, WHEELBASE / 2])
    assert [numeric(w.y, values) for w in robot.wheels] == pytest.approx([0, 0])
    assert float(robot.wheels[1].steer_limit) == pytest.approx(STEER_LIMIT)
    for follower in ("rear_right_wheel_joint", "rear_left_wheel_joint",
                     "front_right_wheel_joint", "front_left_wheel_joint"):
        assert f"joint {follower}: follows virtual_" in imported.text
    # the bicycle: the rear wheel rolls at vx, and the steering angle is atan(W omega / vx)
    module = numpy_target(derive(robot), None)
    vx, omega = 0.8, 0.5
    u = np.asarray(module.ik_local([vx, -omega * (-WHEELBASE / 2), omega]), dtype=float)
    np.testing.assert_allclose(u, [vx, math.atan(WHEELBASE * omega / vx)], rtol=1e-12)
    # the demo's controller, with the file's joints, in Humble's names (those of the demo's
    # carlikebot_controllers.yaml) and Jazzy's
    name, p, _ = _ros2([str(CARLIKE), "--ros-distro", "humble"], tmp_path / "h", capsys)
    assert name == "bicycle_steering_controller"
    assert p == {"rear_wheels_names": ["virtual_rear_wheel_joint"],
                 "front_wheels_names": ["virtual_front_wheel_joint"], "front_steering": True,
                 "wheelbase": WHEELBASE, "front_wheel_radius": RADIUS,
                 "rear_wheel_radius": RADIUS, "base_frame_id": "base_link",
                 "odom_frame_id": "odom"}
    name, p, _ = _ros2([str(CARLIKE)], tmp_path / "j", capsys)
    assert p["traction_joints_names"] == ["virtual_rear_wheel_joint"]
    assert p["steering_joints_names"] == ["virtual_front_wheel_joint"]
    assert p["traction_wheel_radius"] == RADIUS and "front_steering" not in p


def test_the_car_demo_commanding_its_real_wheels_is_an_ackermann_car(tmp_path, capsys):
    options = ImportOptions(xacro_args={"commanded": "real", "prefix": "car1/"})
    robot, imported = load_urdf(CARLIKE, options)
    assert [(w.type.value, w.joint, w.steer_joint) for w in robot.wheels] == [
        ("fixed", "car1/rear_right_wheel_joint", None),
        ("fixed", "car1/rear_left_wheel_joint", None),
        ("steered", None, "car1/front_right_wheel_joint"),
        ("steered", None, "car1/front_left_wheel_joint")]
    assert "virtual wheel (no collision shape, followed through mimic) the file does not " \
        "command: left out" in imported.text
    # the joints named right sit at y > 0 (as in the demo): where the geometry says, warned
    values = robot.nominal()
    assert [numeric(w.y, values) for w in robot.wheels] == pytest.approx(
        [TRACK / 2, -TRACK / 2, TRACK / 2, -TRACK / 2])
    swapped = [w for w in imported.warnings if "placed where its geometry says" in w]
    assert len(swapped) == 4 and "joint car1/rear_right_wheel_joint: named right but at " \
        "y = +0.12 m, on the left" in swapped[0]
    assert len(robot.steer_inputs) == 1  # one coupled input, exact Ackermann
    argv = [str(CARLIKE), "--xacro-arg", "commanded:=real", "--xacro-arg", "prefix:=car1/"]
    name, p, err = _ros2(argv, tmp_path, capsys)
    assert name == "ackermann_steering_controller"
    # right then left, by where the wheels are (not by their names)
    assert p["traction_joints_names"] == ["car1/rear_left_wheel_joint",
                                          "car1/rear_right_wheel_joint"]
    assert p["steering_joints_names"] == ["car1/front_left_wheel_joint",
                                          "car1/front_right_wheel_joint"]
    assert (p["wheelbase"], p["traction_track_width"], p["steering_track_width"],
            p["traction_wheels_radius"]) == (WHEELBASE, TRACK, TRACK, RADIUS)
    assert p["base_frame_id"] == "car1/base_link"


def _knuckle(name: str, x: float, y: float, joint: str = "revolute", mimic: str = "",
             rpy: str = "-1.5707963267948966 0 0", outboard: float = 0.0) -> str:
    limit = '<limit lower="-0.6" upper="0.6" effort="5" velocity="3"/>' \
        if joint == "revolute" else '<limit effort="5" velocity="3"/>'
    return f"""
  <joint name="{name}_steer_joint" type="{joint}">
    <parent link="base_link"/><child link="{name}_knuckle"/>
    <origin xyz="{x} {y} 0"/><axis xyz="0 0 1"/>{limit}{mimic}
  </joint>
  <link name="{name}_knuckle"/>""" + _wheel(name, f"{name}_knuckle",
                                            f"0 {math.copysign(outboard, y)} 0", rpy=rpy)


def _rear() -> str:
    return _wheel("rear_left", "base_link", "-0.2 0.15 0") + \
        _wheel("rear_right", "base_link", "-0.2 -0.15 0")


def test_a_knuckle_that_mimics_the_other_is_coupled_to_its_input(tmp_path):
    mimic = '<mimic joint="front_left_steer_joint" multiplier="0.8" offset="0.05"/>'
    body = _rear() + _knuckle("front_left", 0.2, 0.15) + _knuckle("front_right", 0.2, -0.15,
                                                                  mimic=mimic)
    control = _control(("front_left_steer_joint", "position"), ("rear_left_joint", "velocity"),
                       ("rear_right_joint", "velocity"))
    robot, imported = load_urdf(_write(tmp_path, body, control))
    (steer,) = robot.steer_inputs
    assert str(steer) == "steer_front_left"
    left, right = robot.wheels[2:]
    assert left.coupling == steer and right.coupling is not None
    sigma = 0.3
    assert float(right.coupling.subs(steer, sigma)) == pytest.approx(0.8 * sigma + 0.05)
    assert 'steer_angle = "0.8*steer_front_left + 0.05"   # mimic' in imported.text
    # the mimic's line is no Ackermann geometry: the wheels slip, and the contact model says how
    assert robot.forward.value == "contact"
    # without the offset both front wheels are straight at input 0: straight ahead no wheel
    # slips, and the rear wheels roll at the speed
    robot, _ = load_urdf(_write(tmp_path, body.replace(' offset="0.05"', ""), control,
                                name="no_offset.urdf"))
    module = numpy_target(derive(robot), None)
    u = np.asarray(module.ik_local(np.array([0.6, 0.0, 0.0])), dtype=float)
    np.testing.assert_allclose(u, [0.6, 0.6, 0.0], atol=1e-12)


def test_continuous_knuckles_in_ackermann_geometry_turn_through_one_input(tmp_path):
    body = _rear() + _knuckle("front_left", 0.2, 0.15, "continuous") + \
        _knuckle("front_right", 0.2, -0.15, "continuous")
    control = _control(("front_left_steer_joint", "position"),
                       ("front_right_steer_joint", "position"),
                       ("rear_left_joint", "velocity"), ("rear_right_joint", "velocity"))
    robot, imported = load_urdf(_write(tmp_path, body, control))
    assert [str(s) for s in robot.steer_inputs] == ["steer"]
    assert "(the steering joints have no limits)" in imported.text
    # the inner wheel turns more: tan(inner) = W tan(sigma) / (W - (T/2) tan(sigma))
    values = {**robot.nominal(), robot.steer_inputs[0]: 0.3}
    inner = numeric(robot.wheels[2].coupling, values)
    assert math.tan(inner) == pytest.approx(0.4 * math.tan(0.3) / (0.4 - 0.15 * math.tan(0.3)))


def test_drive_wheels_declared_fixed_are_named_in_the_refusal(tmp_path, capsys):
    fixed = "".join(f"""
  <joint name="{side}_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="{side}_wheel"/>
    <origin xyz="0 {y} 0" rpy="-1.5707963267948966 0 0"/></joint>
  <link name="{side}_wheel"><collision><geometry><cylinder radius="0.09" length="0.04"/>
  </geometry></collision></link>""" for side, y in (("left", 0.16), ("right", -0.16)))
    swivel = _module("castor", -0.2, 0.0, "continuous", trail=0.03)
    control = "".join(f'<transmission name="t{s}"><joint name="{s}_wheel_joint"/></transmission>'
                      for s in ("left", "right"))
    path = _write(tmp_path, fixed + swivel, control)
    assert main(["import", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no wheel is driven" in err
    assert "left_wheel_joint (castor" in err and "a castor on a fixed joint" in err
    text = import_description  # the same decision is a line of the description
    with pytest.raises(SymkinError, match="no wheel is driven"):
        text(path)


def test_a_misspelled_ros2_control_joint_is_named_with_the_nearest(tmp_path, capsys):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    control = _control(("left_joint", "velocity"), ("rigth_joint", "velocity"))
    assert main(["import", str(_write(tmp_path, body, control))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the driven wheels do not determine the motion" in err
    assert "'rigth_joint' (did you mean 'right_joint'?)" in err
    assert "right_joint (fixed, y -0.2 m, not driven: no command interface or transmission)" \
        in err


def test_virtual_wheels_commanded_while_their_followers_are_imported_say_so(tmp_path):
    robot, imported = load_urdf(CARLIKE, ImportOptions(xacro_args={"commanded": "virtual"}))
    assert "a wheel of the model (the file commands the virtual wheels)" in imported.text


def test_limits_of_1e16_are_no_limits(tmp_path):
    body = _wheel("rear_left", "base_link", "-0.2 0.15 0") + \
        _wheel("rear_right", "base_link", "-0.2 -0.15 0") + f"""
  <joint name="front_steer_joint" type="revolute">
    <parent link="base_link"/><child link="front_fork"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1e16" upper="1e16" effort="1e16" velocity="1e16"/></joint>
  <link name="front_fork"/>{_wheel("front", "front_fork", "0 0 0")}"""
    robot, imported = load_urdf(_write(tmp_path, body))
    assert robot.wheels[2].type.value == "steered" and robot.wheels[2].steer_limit is None
    assert "joint 'front_steer_joint': limits [-1e+16, 1e+16] rad taken as no limit" in \
        imported.text
    assert "steer_rate_limit" not in imported.text  # 1e16 rad/s is no velocity limit either


@pytest.mark.parametrize("shape, across", [
    ('<sphere radius="0.2"/>', 0.4),  # a ball larger than castors usually are
    ('<cylinder radius="0.04" length="0.03"/>', 0.08)])  # a castor wheel drawn fixed
def test_every_castor_on_a_fixed_joint_is_a_support_with_a_line(tmp_path, shape, across):
    radius = across / 2
    body = _wheel("left", "base_link", "0 0.2 0", radius=radius) + \
        _wheel("right", "base_link", "0 -0.2 0", radius=radius) + f"""
  <joint name="castor_joint" type="fixed"><parent link="base_link"/><child link="castor"/>
    <origin xyz="-0.3 0 0" rpy="1.5707963267948966 0 0"/></joint>
  <link name="castor"><collision><geometry>{shape}</geometry></collision></link>"""
    path = _write(tmp_path, body)
    robot, imported = load_urdf(path)
    assert [w.type.value for w in robot.wheels] == ["fixed", "fixed", "castor"]
    assert numeric(robot.wheels[2].x, robot.nominal()) == pytest.approx(-0.3)
    assert "joint castor_joint: link castor, a " in imported.text and \
        "touching the ground: a castor" in imported.text
    # MuJoCo stands the robot on the file's castor, not on supports of its own
    from symkin.targets.mjcf import mjcf_xml

    xml = mjcf_xml(derive(robot))
    assert 'name="castor_castor' in xml and 'name="support' not in xml


def test_a_castor_above_the_ground_is_named_not_dropped_silently(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0") + """
  <joint name="caster_mount" type="fixed"><parent link="base_link"/><child link="caster_ball"/>
    <origin xyz="-0.3 0 0.1"/></joint>
  <link name="caster_ball"><collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>"""
    _, imported = load_urdf(_write(tmp_path, body))
    assert "joint caster_mount: link caster_ball, a sphere on a fixed joint, 0.13 m above the " \
        "ground the wheels touch: not a castor" in imported.text


def test_mecanum_wheels_without_swedish_are_named(tmp_path):
    corners = [("front_left_mecanum", "0.2 0.2 0"), ("front_right_mecanum", "0.2 -0.2 0"),
               ("rear_left_mecanum", "-0.2 0.2 0"), ("rear_right_mecanum", "-0.2 -0.2 0")]
    body = "".join(_wheel(n, "base_link", xyz) for n, xyz in corners)
    _, imported = load_urdf(_write(tmp_path, body))
    (hint,) = [w for w in imported.warnings if "mecanum or omni" in w]
    assert "front_left_mecanum_joint" in hint and "--swedish" in hint
    robot, imported = load_urdf(_write(tmp_path, body, name="x.urdf"),
                                ImportOptions(swedish={"*": "45deg"}))
    assert not [w for w in imported.warnings if "mecanum or omni" in w]


def test_a_planar_joint_between_base_and_wheel_is_refused_by_name(tmp_path, capsys):
    body = _wheel("left", "base_link", "0 0.2 0") + """
  <joint name="slider" type="planar"><parent link="base_link"/><child link="carriage"/>
    <axis xyz="0 0 1"/></joint>
  <link name="carriage"/>""" + _wheel("right", "carriage", "0 -0.2 0")
    assert main(["import", str(_write(tmp_path, body))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "joint slider: a planar joint between the base and wheel " \
        "right_joint" in err


def test_a_mimic_on_a_joint_that_turns_no_wheel_is_named(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0") + """
  <joint name="flag_joint" type="continuous"><parent link="base_link"/><child link="flag"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><mimic joint="left_joint"/></joint>
  <link name="flag"/>"""
    _, imported = load_urdf(_write(tmp_path, body))
    assert "joint flag_joint: mimics wheel joint left_joint but turns no wheel: left out" in \
        imported.warnings


def test_a_mimic_of_a_joint_the_file_lacks_is_refused(tmp_path, capsys):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    body = body.replace('<axis xyz="0 0 1"/>\n  </joint>',
                        '<axis xyz="0 0 1"/><mimic joint="ghost"/>\n  </joint>', 1)
    assert main(["import", str(_write(tmp_path, body))]) == 2
    assert "joint 'left_joint' mimic: joint 'ghost' is not defined" in capsys.readouterr().err


def test_a_near_symmetric_skid_steer_is_accepted_with_its_asymmetry(tmp_path, capsys):
    # Pioneer 3-AT style: front axle 0.135 m ahead, rear 0.134 m behind
    body = "".join(_wheel(n, "base_link", xyz, radius=0.11) for n, xyz in (
        ("fl", "0.135 0.156 0"), ("fr", "0.135 -0.156 0"), ("rl", "-0.134 0.156 0"),
        ("rr", "-0.134 -0.156 0")))
    name, p, _ = _ros2([str(_write(tmp_path, body))], tmp_path / "out", capsys)
    assert name == "diff_drive_controller" and p["wheel_separation"] == pytest.approx(0.312)
    # chi about the centre (x = +0.5 mm): 1 + w sum x'^2 / sum y^2, with w = 1
    x = 0.1345
    assert p["wheel_separation_multiplier"] == pytest.approx(1 + x**2 / 0.156**2)
    text = next((tmp_path / "out").glob("*/*.yaml")).read_text()
    assert "x = +0.5 mm" in text
    far = body.replace("-0.134 ", "-0.10 ")  # 35 mm: beyond the tolerance
    assert main(["derive", str(_write(tmp_path, far, name="far.urdf")), "--emit", "ros2",
                 "--out", str(tmp_path / "far"), "-q"]) == 2
    assert "beyond 1% of the wheelbase" in capsys.readouterr().err


def test_utf16_files_and_names_in_any_script_are_read_as_written(tmp_path):
    body = _wheel("räder_links", "base_link", "0 0.2 0") + \
        _wheel("колесо_право", "base_link", "0 -0.2 0")
    text = ('<?xml version="1.0" encoding="UTF-16"?>\n<robot name="u16bot">'
            f'<link name="base_link"/>{body}</robot>')
    path = tmp_path / "u16.urdf"
    path.write_bytes(text.encode("utf-16"))
    robot, imported = load_urdf(path)
    assert len(robot.wheels) == 2
    assert "joint 'колесо_право_joint': not a name ROS 2 parameters take" in imported.text


def test_a_300_character_name_gets_the_length_as_its_reason(tmp_path):
    long = "w" * 300
    body = _wheel(long + "l", "base_link", "0 0.2 0") + _wheel(long + "r", "base_link",
                                                                 "0 -0.2 0")
    robot, imported = load_urdf(_write(tmp_path, body))
    assert len(robot.wheels) == 2 and all(len(w.name) <= 40 for w in robot.wheels)
    assert f"{len(long) + 7} characters, longer than the 100 a joint = field takes" in \
        imported.text


def test_velocity_limits_reach_the_diff_drive_controller(tmp_path, capsys):
    body = "".join(_wheel(n, "base_link", xyz) for n, xyz in (("left", "0 0.2 0"),
                                                             ("right", "0 -0.2 0")))
    body = body.replace("</joint>", '<limit effort="2" velocity="12.5"/></joint>')
    name, p, _ = _ros2([str(_write(tmp_path, body))], tmp_path / "o", capsys)
    # |v| <= r w_max = 0.05 * 12.5; turning on the spot |omega| <= 2 r w_max / T
    assert p["linear"]["x"] == {"has_velocity_limits": True, "max_velocity": 0.625,
                                "min_velocity": -0.625}
    assert p["angular"]["z"]["max_velocity"] == pytest.approx(2 * 0.625 / 0.4)


def test_check_generated_checks_the_targets_the_folder_holds(tmp_path, capsys):
    assert main(["derive", "diffdrive", "--emit", "numpy", "--out", str(tmp_path), "-q"]) == 0
    capsys.readouterr()
    assert main(["check", "diffdrive", "--generated", str(tmp_path), "--samples", "3",
                 "-q"]) == 0
    out, err = capsys.readouterr()
    assert "checking numpy (the targets in" in err and "not generated there: casadi" in err
    assert out.splitlines()[-1].strip().startswith("all") and "pass" in out.splitlines()[-1]


def test_transmission_reductions_and_their_signs_reach_the_ros2_file(tmp_path, capsys):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    gears = "".join(f"""
  <transmission name="t_{side}"><plugin>transmission_interface/SimpleTransmission</plugin>
    <actuator name="{side}_motor" role="actuator1"/>
    <joint name="{side}_joint" role="joint1"><mechanical_reduction>{n}</mechanical_reduction>
    </joint></transmission>""" for side, n in (("left", 30), ("right", -30)))
    control = f'<ros2_control name="c" type="system">{gears}' + "".join(
        f'<joint name="{s}_joint"><command_interface name="velocity"/></joint>'
        for s in ("left", "right")) + "</ros2_control>"
    path = _write(tmp_path, body, control)
    robot, imported = load_urdf(path)
    assert [w.transmission_reduction for w in robot.wheels] == [30.0, -30.0]
    assert "transmission_reduction = -30   # actuator right_motor turns per wheel turn" in \
        imported.text
    _, _, _ = _ros2([str(path)], tmp_path / "o", capsys)
    text = next((tmp_path / "o").glob("*/*.yaml")).read_text()
    assert "left_joint 30, right_joint -30" in " ".join(text.split())


def test_long_lists_in_a_refusal_stay_short(tmp_path, capsys):
    body = "".join(_wheel("w" * 200 + str(i), "base_link", f"0 {0.1 * i - 1} 0")
                   for i in range(30))
    assert main(["import", str(_write(tmp_path, body)), "--driven", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 2000 and "and 22 more" in err


def test_shapes_of_size_zero_are_placeholders_not_errors(tmp_path):
    # Pioneer 3-DX's description gives its hubcaps and sonar rings <box size="0 0 0"/>
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0") + """
  <joint name="cap_joint" type="fixed"><parent link="left"/><child link="hubcap"/></joint>
  <link name="hubcap"><collision><geometry><box size="0 0 0"/></geometry></collision></link>"""
    robot, imported = load_urdf(_write(tmp_path, body))
    assert len(robot.wheels) == 2
    assert "link 'hubcap' collision: a box of size 0 0 0, taken as no shape" in imported.text
    with pytest.raises(SymkinError, match="box size: must not be negative"):
        import_description(_write(tmp_path, body.replace('"0 0 0"', '"0 -1 0"'), name="n.urdf"))


def test_a_module_that_turns_round_is_modelled_at_its_steering_axis(tmp_path):
    # Neobotix MPO-700 style: continuous steering joints, each wheel 0.045 m to the side of
    # its axis (the same side for all four): at the axes the layout is the file's +-0.18 m
    corners = [("fl", 0.24, 0.18), ("fr", 0.24, -0.18), ("rl", -0.24, 0.18), ("rr", -0.24, -0.18)]
    body = "".join(f"""
  <joint name="{n}_caster_joint" type="continuous"><parent link="base_link"/>
    <child link="{n}_module"/><origin xyz="{x} {y} 0"/><axis xyz="0 0 1"/></joint>
  <link name="{n}_module"/>""" + _wheel(n, f"{n}_module", "0 -0.045 0") for n, x, y in corners)
    control = _control(*[(f"{n}_caster_joint", "position") for n, _, _ in corners],
                       *[(f"{n}_joint", "velocity") for n, _, _ in corners])
    robot, imported = load_urdf(_write(tmp_path, body, control))
    values = robot.nominal()
    got = [c for w in robot.wheels for c in (numeric(w.x, values), numeric(w.y, values))]
    assert got == pytest.approx([c for _, x, y in corners for c in (x, y)])
    assert sum("which turns it round: modelled as steered about that axis" in w
               for w in imported.warnings) == 4


def test_a_mecanum_wheel_that_rolls_backward_is_named_as_such(tmp_path, capsys):
    corners = [("front_left", "0.2 0.2 0", ""), ("front_right", "0.2 -0.2 0", "0 0 3.14159"),
               ("rear_left", "-0.2 0.2 0", ""), ("rear_right", "-0.2 -0.2 0", "0 0 3.14159")]
    body = "".join(f"""
  <joint name="{n}_mount" type="fixed"><parent link="base_link"/><child link="{n}_hub"/>
    <origin xyz="{xyz}" rpy="{rpy or '0 0 0'}"/></joint><link name="{n}_hub"/>"""
                   + _wheel(n, f"{n}_hub", "0 0 0") for n, xyz, rpy in corners)
    path = _write(tmp_path, body)
    assert main(["derive", str(path), "--swedish", "45deg", "--emit", "ros2", "--out",
                 str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "wheel front_right gives v = -vx -vy" in err and "it rolls backward for a " \
        "positive speed (its joint's axis points to the right, -y)" in err


def test_a_model_error_names_the_urdf_joint(tmp_path, capsys):
    # the loader's and the derivation's messages speak of [[wheels]] tables; for an imported
    # robot they are said of the URDF joint: the steering joint for a steering field
    body = _rear() + _knuckle("front_left", 0.2, 0.15) + _knuckle("front_right", 0.2, -0.15)
    control = _control(("front_left_steer_joint", "position"),
                       ("front_right_steer_joint", "position"),
                       ("rear_left_joint", "velocity"), ("rear_right_joint", "velocity"))
    path = _write(tmp_path, body, control)
    from symkin.urdf import in_urdf_terms, wheel_joints

    robot, _ = load_urdf(path)
    message = "x.urdf: wheels[3] (front_right).steer_angle: not consistent"
    assert in_urdf_terms(message, wheel_joints(robot)) == \
        "x.urdf: joint front_right_steer_joint steer_angle (wheel 4 as imported): not consistent"
    assert in_urdf_terms("wheels[0] (rear_left).radius: bad", wheel_joints(robot)) == \
        "joint rear_left_joint radius (wheel 1 as imported): bad"


@pytest.mark.parametrize("gazebo, says", [
    # Ridgeback style: each wheel's Gazebo friction one-directional
    ("".join(f'<gazebo reference="{c}"><mu1>1.0</mu1><mu2>0.0</mu2>'
             '<fdir1>1 -1 0</fdir1></gazebo>' for c in ("fl", "fr", "rl", "rr")),
     "Gazebo friction is one-directional"),
    # a holonomic Gazebo plugin moving a robot of plain wheels
    ('<gazebo><plugin name="base_controller" filename="libgazebo_ros_planar_move.so">'
     "</plugin></gazebo>", "Gazebo plugin libgazebo_ros_planar_move.so moves the body sideways")])
def test_gazebo_tags_of_swedish_wheels_are_a_hint(tmp_path, gazebo, says):
    body = "".join(_wheel(n, "base_link", xyz) for n, xyz in (
        ("fl", "0.2 0.2 0"), ("fr", "0.2 -0.2 0"), ("rl", "-0.2 0.2 0"), ("rr", "-0.2 -0.2 0")))
    _, imported = load_urdf(_write(tmp_path, body, gazebo))
    assert [w for w in imported.warnings if says in w and "--swedish" in w]
    _, plain = load_urdf(_write(tmp_path, body, name="plain.urdf"))
    assert not [w for w in plain.warnings if "--swedish" in w]


def test_mirrored_knuckles_written_one_continuous_are_placed_alike(tmp_path):
    # MIT racecar style: the right hinge is continuous, the left limited; each wheel 0.0225 m
    # outboard of its hinge: one axle, both at their wheel centres
    left = _knuckle("front_left", 0.325, 0.1, outboard=0.0225)
    right = _knuckle("front_right", 0.325, -0.1, "continuous", outboard=0.0225)
    control = _control(("front_left_steer_joint", "position"),
                       ("front_right_steer_joint", "position"),
                       ("rear_left_joint", "velocity"), ("rear_right_joint", "velocity"))
    robot, _ = load_urdf(_write(tmp_path, _rear() + left + right, control))
    values = robot.nominal()
    assert [numeric(w.y, values) for w in robot.wheels[2:]] == pytest.approx([0.1225, -0.1225])


def test_equal_friction_with_a_direction_is_a_tyre_not_a_roller(tmp_path):
    body = _wheel("left", "base_link", "0 0.2 0") + _wheel("right", "base_link", "0 -0.2 0")
    tyres = "".join(f'<gazebo reference="{s}"><mu1>0.9</mu1><mu2>0.7</mu2>'
                    "<fdir1>1 0 0</fdir1></gazebo>" for s in ("left", "right"))
    _, imported = load_urdf(_write(tmp_path, body, tyres))
    assert not [w for w in imported.warnings if "--swedish" in w]


def test_a_hinge_pin_drawn_as_a_cylinder_is_not_a_wheel(tmp_path, capsys):
    # Hunter 2 style: mesh-only wheels, 5 mm cylinders on the steering links
    pins = "".join(f"""
  <joint name="{s}_steer" type="revolute"><parent link="base_link"/><child link="{s}_pin"/>
    <origin xyz="0.3 {y} 0"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1"
    velocity="1"/></joint>
  <link name="{s}_pin"><collision><origin rpy="1.5707963 0 0"/><geometry>
    <cylinder radius="0.005" length="0.01"/></geometry></collision></link>""" for s, y in (
        ("left", 0.2), ("right", -0.2)))
    meshes = "".join(f"""
  <joint name="{s}_rear_joint" type="continuous"><parent link="base_link"/><child link="{s}_rear"/>
    <origin xyz="-0.3 {y} 0"/><axis xyz="0 1 0"/></joint>
  <link name="{s}_rear"><collision><geometry><mesh filename="w.stl"/></geometry></collision>
  </link>""" for s, y in (("left", 0.2), ("right", -0.2)))
    assert main(["import", str(_write(tmp_path, pins + meshes))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no wheel found" in err and "left_rear_joint (link " \
        "left_rear has no cylinder or sphere collision shape: not a wheel)" in err and \
        "a wheel drawn as a mesh needs a collision cylinder" in err


def test_every_wheel_that_rolls_backward_is_named(tmp_path, capsys):
    # AgileX Scout style: both left joints' axes written 0 -1 0
    body = "".join(_wheel(n, "base_link", xyz, rpy=rpy) for n, xyz, rpy in (
        ("front_left", "0.25 0.29 0", "1.5707963267948966 0 0"),
        ("front_right", "0.25 -0.29 0", "1.5707963267948966 0 0"),
        ("rear_left", "-0.25 0.29 0", "1.5707963267948966 0 0"),
        ("rear_right", "-0.25 -0.29 0", "1.5707963267948966 0 0")))
    path = _write(tmp_path, body.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 -1"/>', 0))
    assert main(["derive", str(path), "--emit", "ros2", "--out", str(tmp_path / "o"),
                 "-q"]) == 2
    err = capsys.readouterr().err
    assert "wheels front_left, front_right, rear_left, rear_right: a positive speed drives " \
        "the robot backward" in err
