"""The ROS 2 target: the controller chosen by structure, its parameters' values, and that the
controller's own kinematics (transcribed from ros2_controllers' sources, jazzy branch) drive the
robot as the model does."""

import math

import numpy as np
import pytest
import sympy as sp
import yaml

from symkin import derive, load_robot
from symkin.cli import main
from symkin.derivation.contact import effective_track
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import TARGETS, TargetNotApplicable, inapplicable, render_targets
from symkin.targets import numpy as numpy_target
from symkin.targets.ros2 import _number, controller_for, render
from tests.conftest import PRESETS, model_of

DRIVEN = {"diffdrive": "diff_drive_controller", "skid4": "diff_drive_controller",
          "skid6": "diff_drive_controller", "mecanum": "mecanum_drive_controller",
          "car4": "ackermann_steering_controller", "ackermann": "tricycle_steering_controller",
          "tricycle": "tricycle_controller"}
REFUSED = {"omni3": "beta = pi", "omni4": "beta = pi", "swerve4": "swerve drive"}


def text_of(model) -> str:
    ((name, text),) = render(model)
    assert name == f"{model.robot.name}_ros2_controllers.yaml"
    return text


def params_of(model) -> tuple[str, dict]:
    """(controller name, its ros__parameters) of the rendered file, loaded as YAML."""
    data = yaml.safe_load(text_of(model))
    manager = data.pop("controller_manager")  # the controller registered by its real type
    ((controller, block),) = data.items()
    assert list(block) == ["ros__parameters"]
    assert manager == {"ros__parameters": {controller: {"type": REGISTERED[controller]}}}
    return controller, block["ros__parameters"]


# the pluginlib classes of ros2_controllers (each controller's plugin description XML)
REGISTERED = {
    "diff_drive_controller": "diff_drive_controller/DiffDriveController",
    "mecanum_drive_controller": "mecanum_drive_controller/MecanumDriveController",
    "omni_wheel_drive_controller": "omni_wheel_drive_controller/OmniWheelDriveController",
    "ackermann_steering_controller": "ackermann_steering_controller/AckermannSteeringController",
    "bicycle_steering_controller": "bicycle_steering_controller/BicycleSteeringController",
    "tricycle_steering_controller": "tricycle_steering_controller/TricycleSteeringController",
    "tricycle_controller": "tricycle_controller/TricycleController",
}


def module_of(model, folder):
    (path,) = write_files(folder, numpy_target.render(model))
    return load_module(path)


def toml(tmp_path, name: str, text: str):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_every_preset_is_matched_or_refused():
    assert set(DRIVEN) | set(REFUSED) == set(PRESETS)
    for name in PRESETS:
        robot = model_of(name).robot
        if name in DRIVEN:
            assert controller_for(robot).name == DRIVEN[name]
            assert inapplicable(robot, "ros2") is None
        else:
            with pytest.raises(TargetNotApplicable, match=REFUSED[name]):
                controller_for(robot)
            reason = inapplicable(robot, "ros2")
            assert reason.startswith(f"no ROS 2 controller drives {name}: ") and "\n" not in reason


@pytest.mark.parametrize("name", sorted(DRIVEN))
def test_file_is_yaml_with_a_preamble_and_commented_values(name):
    model = model_of(name)
    text = text_of(model)
    head, rest = text.split("\ncontroller_manager:\n")
    assert head.startswith(f"# {model.robot.title}: parameters of the ROS 2 Jazzy controller")
    assert f"(sha256 {text.split('(sha256 ')[1][:16]})" in head and f"preset {name}" in head
    assert "template ros2/ROBOT_ros2_controllers.yaml.jinja" in head
    assert all(line.startswith("#") for line in head.splitlines())
    block = rest.split(f"\n{DRIVEN[name]}:\n")[1]
    for line in block.splitlines():
        if line.startswith("    ") and not line.rstrip().endswith(":") and "  # " not in line:
            raise AssertionError(f"a value without its comment: {line}")
        if line.startswith("    ") and ": " in line.split("  # ")[0]:
            comment = line.split("  # ", 1)[1]
            assert comment.startswith(("m;", "1;", "rad", "URDF", "the controller's default",
                                       "REP-105")), line
            if comment.startswith(("m;", "1;", "rad;")):
                assert "nominal" in comment or "calibrated" in comment, line
    controller, _ = params_of(model)
    assert controller == DRIVEN[name]


def test_output_is_byte_identical_on_repeated_runs(tmp_path, capsys):
    for out in ("a", "b"):
        assert main(["derive", "car4", "--emit", "ros2", "--out", str(tmp_path / out), "-q"]) == 0
    first, second = ((tmp_path / out / "car4" / "car4_ros2_controllers.yaml").read_bytes()
                     for out in ("a", "b"))
    assert first == second and first.decode() == text_of(derive(load_robot("car4")))


def test_diffdrive():
    controller, p = params_of(model_of("diffdrive"))
    assert controller == "diff_drive_controller"
    assert p["left_wheel_names"] == ["left_joint"] and p["right_wheel_names"] == ["right_joint"]
    assert p["wheel_separation"] == 0.40 and p["wheel_radius"] == 0.10
    assert p["wheel_separation_multiplier"] == 1.0
    assert p["left_wheel_radius_multiplier"] == p["right_wheel_radius_multiplier"] == 1.0
    # removed for Jazzy (ros2_controllers #958): the controller counts the names
    assert "wheels_per_side" not in p
    text = text_of(model_of("diffdrive"))
    assert "wheels_per_side" in text and "#958" in text
    assert "Joint names ASSUMED (<wheel>_joint for left, right)" in text
    assert 'joint = "..."' in text


@pytest.mark.parametrize(("name", "left", "right"), [
    ("skid4", ["front_left_joint", "rear_left_joint"],
     ["front_right_joint", "rear_right_joint"]),
    ("skid6", ["front_left_joint", "middle_left_joint", "rear_left_joint"],
     ["front_right_joint", "middle_right_joint", "rear_right_joint"]),
])
def test_skid_steer_separation_and_multiplier_are_the_effective_track(name, left, right):
    robot = model_of(name).robot
    track, chi = effective_track(robot)
    nominal = {k: float(v) for k, v in robot.nominal().items()}
    _, p = params_of(model_of(name))
    assert p["left_wheel_names"] == left and p["right_wheel_names"] == right
    assert len(p["left_wheel_names"]) == len(p["right_wheel_names"]) == len(left)
    assert p["wheel_separation"] == pytest.approx(float(track.xreplace(nominal)), rel=1e-15)
    assert p["wheel_separation_multiplier"] == pytest.approx(float(chi.xreplace(nominal)),
                                                             rel=1e-15)
    expected = {"skid4": (0.555, 1 + 0.512**2 / 0.555**2), "skid6": (0.6, 1 + 2 / 3 * 0.64 / 0.36)}
    assert p["wheel_separation"] == pytest.approx(expected[name][0], rel=1e-15)
    assert p["wheel_separation_multiplier"] == pytest.approx(expected[name][1], rel=1e-14)
    assert p["wheel_radius"] == {"skid4": 0.165, "skid6": 0.15}[name]
    assert "wheels_per_side" not in p
    assert f"which would be {len(left)}" in text_of(model_of(name))


def test_skid_steer_turns_as_the_contact_model_says(numpy_of):
    """diff_drive_controller's odometry, omega = (w_r - w_l) r / (multiplier separation), is the
    contact model's FK for every wheel of a side at that side's speed."""
    for name in ("skid4", "skid6"):
        _, p = params_of(model_of(name))
        mod = numpy_of(name)
        n = len(p["left_wheel_names"])
        rng = np.random.default_rng(1)
        for v_left, v_right in rng.uniform(-1, 1, (5, 2)):
            u = [v_left if y > 0 else v_right for y in _side_signs(model_of(name).robot)]
            assert len(u) == 2 * n
            omega = (v_right - v_left) / (p["wheel_separation_multiplier"] * p["wheel_separation"])
            vx, vy, w = mod.fk_local(u)
            assert w == pytest.approx(omega, rel=1e-12, abs=1e-15)
            assert vx == pytest.approx((v_left + v_right) / 2, abs=1e-12) and abs(vy) < 1e-12


def _side_signs(robot):
    nominal = robot.nominal()
    return [float(w.y.xreplace(nominal)) for w in robot.wheels]


def test_diffdrive_controller_commands_the_model_s_wheel_speeds(numpy_of):
    """diff_drive_controller.cpp: velocity_left = (v - omega s / 2) / r_left, ..."""
    _, p = params_of(model_of("diffdrive"))
    mod = numpy_of("diffdrive")
    for v, omega in np.random.default_rng(2).uniform(-1, 1, (5, 2)):
        s = p["wheel_separation"] * p["wheel_separation_multiplier"]
        left = (v - omega * s / 2) / (p["wheel_radius"] * p["left_wheel_radius_multiplier"])
        right = (v + omega * s / 2) / (p["wheel_radius"] * p["right_wheel_radius_multiplier"])
        np.testing.assert_allclose(mod.ik_local([v, 0.0, omega]) / 0.10, [left, right],
                                   rtol=1e-13, atol=1e-13)


def test_mecanum():
    controller, p = params_of(model_of("mecanum"))
    assert controller == "mecanum_drive_controller"
    assert list(p)[:4] == ["front_left_wheel_command_joint_name",
                           "front_right_wheel_command_joint_name",
                           "rear_right_wheel_command_joint_name",
                           "rear_left_wheel_command_joint_name"]
    assert [p[k] for k in list(p)[:4]] == ["front_left_joint", "front_right_joint",
                                           "rear_right_joint", "rear_left_joint"]
    k = p["kinematics"]
    assert k["wheels_radius"] == 0.0895
    assert k["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(0.20 + 0.225,
                                                                            rel=1e-15)
    assert k["base_frame_offset"] == {"x": 0.0, "y": 0.0, "theta": 0.0}
    assert "L + W (parameters L, W), nominal" in text_of(model_of("mecanum"))


def test_mecanum_controller_commands_the_model_s_wheel_speeds(numpy_of):
    """mecanum_drive_controller.cpp, update_and_write_commands (rad/s, its order FL FR RR RL)."""
    _, p = params_of(model_of("mecanum"))
    r = p["kinematics"]["wheels_radius"]
    k = p["kinematics"]["sum_of_robot_center_projection_on_X_Y_axis"]
    mod = numpy_of("mecanum")  # the description's order: FL, FR, RL, RR
    for vx, vy, w in np.random.default_rng(3).uniform(-1, 1, (5, 3)):
        fl, fr = (vx - vy - k * w) / r, (vx + vy + k * w) / r
        rr, rl = (vx - vy + k * w) / r, (vx + vy - k * w) / r
        np.testing.assert_allclose(mod.ik_local([vx, vy, w]) / r, [fl, fr, rl, rr], rtol=1e-13,
                                   atol=1e-13)


def _ros_steering_commands(p, v, omega, config, track=None):
    """steering_odometry.cpp, get_commands (open loop): (traction [right, left] or [one] in
    rad/s, steering [right, left] or [one] in rad)."""
    wheelbase = p["wheelbase"]
    radius = p.get("traction_wheels_radius", p.get("traction_wheel_radius"))
    phi = math.atan(omega * wheelbase / v)
    ws = v / radius
    if config == "bicycle":
        return [ws], [phi]
    if abs(phi) < 1e-6:  # the controller's shortcut (no division by zero), straight ahead
        return [ws, ws], [phi] if config == "tricycle" else [phi, phi]
    turning = wheelbase / math.tan(phi)
    traction = [ws * (turning + track * 0.5) / turning, ws * (turning - track * 0.5) / turning]
    if config == "tricycle":
        return traction, [phi]
    steering_track = p["steering_track_width"]
    alpha_r = math.atan2(2 * wheelbase * math.sin(phi),
                         2 * wheelbase * math.cos(phi) + steering_track * math.sin(phi))
    alpha_l = math.atan2(2 * wheelbase * math.sin(phi),
                         2 * wheelbase * math.cos(phi) - steering_track * math.sin(phi))
    return traction, [alpha_r, alpha_l]


def test_car4_ackermann_steering_controller(numpy_of):
    controller, p = params_of(model_of("car4"))
    assert controller == "ackermann_steering_controller"
    assert p["traction_joints_names"] == ["rear_right_joint", "rear_left_joint"]
    assert p["steering_joints_names"] == ["front_right_steer_joint", "front_left_steer_joint"]
    assert (p["wheelbase"], p["traction_track_width"], p["steering_track_width"],
            p["traction_wheels_radius"]) == (0.60, 0.40, 0.40, 0.15)
    robot = model_of("car4").robot
    mod = numpy_of("car4")  # u = [v_rear_left, v_rear_right, steer]
    wheels = {w.name: w for w in robot.wheels}
    steer = robot.steering[0].symbol
    nominal = robot.nominal()
    for v, omega in [(0.8, 0.3), (1.2, -0.9), (-0.5, 0.4), (1.0, 0.0)]:
        traction, steering = _ros_steering_commands(p, v, omega, "ackermann",
                                                    p["traction_track_width"])
        v_left, v_right, sigma = mod.ik_local([v, 0.0, omega])
        np.testing.assert_allclose(np.array([v_right, v_left]) / 0.15, traction, rtol=1e-12)
        coupled = [float(wheels[n].coupling.xreplace({**nominal, steer: sp.Float(sigma, 30)}))
                   for n in ("front_right", "front_left")]
        np.testing.assert_allclose(coupled, steering, rtol=1e-12, atol=1e-15)
        # the generated wheel_angles ([front_left, front_right]) are what the controller
        # commands the steering joints ([right, left])
        left, right = mod.wheel_angles([sigma])
        np.testing.assert_allclose([right, left], steering, rtol=1e-13, atol=1e-15)
    assert "the angles the generated wheel_angles function returns" in text_of(model_of("car4"))


def test_ackermann_preset_is_a_tricycle_steering_controller(numpy_of):
    controller, p = params_of(model_of("ackermann"))
    assert controller == "tricycle_steering_controller"
    assert p["traction_joints_names"] == ["rear_right_joint", "rear_left_joint"]
    assert p["steering_joints_names"] == ["front_steer_joint"]
    assert (p["wheelbase"], p["traction_track_width"], p["traction_wheels_radius"]) == (
        0.60, 0.40, 0.15)
    mod = numpy_of("ackermann")  # u = [v_rear_left, v_rear_right, steer]
    for v, omega in [(0.8, 0.3), (1.2, -0.9)]:
        traction, steering = _ros_steering_commands(p, v, omega, "tricycle",
                                                    p["traction_track_width"])
        v_left, v_right, steer = mod.ik_local([v, 0.0, omega])
        np.testing.assert_allclose([v_right / 0.15, v_left / 0.15, steer], traction + steering,
                                   rtol=1e-12)


def test_tricycle_preset_is_a_tricycle_controller(numpy_of):
    """A steered driven front wheel: tricycle_controller (twist_to_ackermann: Ws = v / (r cos
    alpha)); the steering library's bicycle/tricycle drive fixed traction wheels only."""
    controller, p = params_of(model_of("tricycle"))
    assert controller == "tricycle_controller"
    assert p["traction_joint_name"] == "front_joint"
    assert p["steering_joint_name"] == "front_steer_joint"
    assert (p["wheelbase"], p["wheel_radius"]) == (0.50, 0.10)
    assert p["steering"]["max_position"] == pytest.approx(math.radians(80), rel=1e-15)
    mod = numpy_of("tricycle")  # u = [v_front, steer_front]
    for v, omega in [(0.8, 0.3), (1.2, -0.9)]:
        alpha = math.atan(omega * p["wheelbase"] / v)
        ws = v / (p["wheel_radius"] * math.cos(alpha))
        v_front, steer = mod.ik_local([v, 0.0, omega])
        np.testing.assert_allclose([v_front / 0.10, steer], [ws, alpha], rtol=1e-12)


def test_bicycle_steering_controller(tmp_path):
    path = toml(tmp_path, "bike", """
[robot]
name = "bike"
title = "Rear-drive bicycle"
[parameters.r]
value = 0.3
unit = "m"
[parameters.W]
value = 1.1
unit = "m"
[[wheels]]
name = "rear"
type = "fixed"
x = 0
y = 0
beta = "pi/2"
radius = "r"
driven = true
joint = "rear_wheel"
[[wheels]]
name = "front"
type = "steered"
x = "W"
y = 0
beta = "pi/2"
radius = "r"
driven = false
steer_limit = "60deg"
steer_joint = "fork"
""")
    model = derive(load_robot(path))
    controller, p = params_of(model)
    assert controller == "bicycle_steering_controller"
    assert p == {"traction_joints_names": ["rear_wheel"], "steering_joints_names": ["fork"],
                 "wheelbase": 1.1, "traction_wheel_radius": 0.3,
                 "base_frame_id": "base_link", "odom_frame_id": "odom"}
    assert "ASSUMED" not in text_of(model)
    mod = module_of(model, tmp_path / "bike")
    traction, steering = _ros_steering_commands(p, 0.9, 0.4, "bicycle")
    v_rear, steer = mod.ik_local([0.9, 0.0, 0.4])
    np.testing.assert_allclose([v_rear / 0.3, steer], traction + steering, rtol=1e-12)


CALIBRATED = """
[robot]
name = "calbot"
title = "Calibrated differential drive"

[parameters.r_left]
value = 0.05
unit = "m"

[parameters.r_right]
value = 0.05
unit = "m"

[parameters.L]
value = 0.3
unit = "m"
description = "track"

[[wheels]]
name = "left"
type = "fixed"
alpha = "pi/2"
l = "L/2"
beta = 0
radius = "r_left"
driven = true
joint = "base_to_left_wheel"

[[wheels]]
name = "right"
type = "fixed"
alpha = "-pi/2"
l = "L/2"
beta = "pi"
radius = "r_right"
driven = true
joint = "base_to_right_wheel"

[[wheels]]
name = "caster"
type = "castor"
x = -0.2
y = 0
beta = "pi/2"
offset = 0.03
radius = 0.02
driven = false

[calibration]
source = "UMBmark, 2026-12-01"
L = 0.312
r_left = 0.0495
delta_right = "-0.3deg"
"""


def test_joint_names_and_calibration_multipliers(tmp_path):
    model = derive(load_robot(toml(tmp_path, "calbot", CALIBRATED)))
    controller, p = params_of(model)
    assert controller == "diff_drive_controller"
    assert p["left_wheel_names"] == ["base_to_left_wheel"]
    assert p["right_wheel_names"] == ["base_to_right_wheel"]
    # nominal values, calibration in the multipliers as calibrated / nominal
    assert p["wheel_separation"] == 0.3 and p["wheel_radius"] == 0.05
    assert p["wheel_separation_multiplier"] == pytest.approx(0.312 / 0.3, rel=1e-15)
    assert p["left_wheel_radius_multiplier"] == pytest.approx(0.0495 / 0.05, rel=1e-15)
    assert p["right_wheel_radius_multiplier"] == 1.0
    text = text_of(model)
    assert "ASSUMED" not in text
    assert "0.312 / 0.3 (L calibrated)" in text and "0.0495 / 0.05 (r_left calibrated)" in text
    # the calibrated misalignment is stated, not dropped; the castor is named as passive
    flat = " ".join(line.lstrip("# ") for line in text.splitlines())
    assert "Misalignment delta_right = -0.3 deg (calibrated): no parameter of " \
           "diff_drive_controller expresses it" in flat
    assert "Calibration applied: L = 0.312 m, r_left = 0.0495 m, delta_right = -0.3 deg." in flat
    assert "Passive wheels caster" in flat


def test_calibrated_skid_steer_multiplier_is_chi_times_track_over_nominal(tmp_path):
    from symkin.description.loader import preset_path

    text = preset_path("skid4").read_text().replace('name = "skid4"', 'name = "skidcal"')
    path = toml(tmp_path, "skidcal", text + "\n[calibration]\nT = 0.6\nlateral_weight = 0.8\n")
    _, p = params_of(derive(load_robot(path)))
    chi = 1 + 0.8 * 0.512**2 / 0.6**2
    assert p["wheel_separation"] == 0.555
    assert p["wheel_separation_multiplier"] == pytest.approx(chi * 0.6 / 0.555, rel=1e-14)


def test_calibration_without_a_multiplier_goes_into_the_value(tmp_path):
    from symkin.description.loader import preset_path

    text = preset_path("mecanum").read_text().replace('name = "mecanum"', 'name = "meccal"')
    path = toml(tmp_path, "meccal", text + "\n[calibration]\nL = 0.21\nr = 0.09\n")
    model = derive(load_robot(path))
    _, p = params_of(model)
    assert p["kinematics"]["wheels_radius"] == 0.09
    assert p["kinematics"]["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(
        0.21 + 0.225, rel=1e-15)
    assert "calibrated (L = 0.21; nominal 0.425)" in text_of(model)


def test_omniwheels_rolling_clockwise_about_the_centre_use_omni_wheel_drive_controller(tmp_path):
    """omni_wheel_drive_controller.cpp: w_i = (sin(t_i) vx - cos(t_i) vy - R omega) / r, t_i =
    wheel_offset + 2 pi i / n: a wheel with beta = 0. The presets' beta = pi spins the other
    way, which no parameter expresses (refused, above)."""
    wheels = "".join(f"""
[[wheels]]
name = "w{i + 1}"
type = "swedish"
alpha = "{a}"
l = "L"
beta = 0
gamma = 0
radius = "r"
driven = true
""" for i, a in enumerate(("5*pi/6", "-pi/2", "pi/6")))
    path = toml(tmp_path, "omnib", '[robot]\nname = "omnib"\ntitle = "Three omniwheels"\n'
                '[parameters.r]\nvalue = 0.075\nunit = "m"\n'
                '[parameters.L]\nvalue = 0.2\nunit = "m"\n' + wheels)
    model = derive(load_robot(path))
    controller, p = params_of(model)
    assert controller == "omni_wheel_drive_controller"
    assert p["wheel_names"] == ["w1_joint", "w2_joint", "w3_joint"]  # anticlockwise from w1
    assert p["wheel_offset"] == pytest.approx(5 * math.pi / 6, rel=1e-15)
    assert (p["robot_radius"], p["wheel_radius"]) == (0.2, 0.075)
    mod = module_of(model, tmp_path / "omnib")
    for vx, vy, w in np.random.default_rng(4).uniform(-1, 1, (5, 3)):
        ros = [(math.sin(p["wheel_offset"] + 2 * math.pi * i / 3) * vx
                - math.cos(p["wheel_offset"] + 2 * math.pi * i / 3) * vy
                - w * p["robot_radius"]) / p["wheel_radius"] for i in range(3)]
        np.testing.assert_allclose(mod.ik_local([vx, vy, w]) / 0.075, ros, rtol=1e-12,
                                   atol=1e-12)


DIFF = """
[robot]
name = "{name}"
title = "A two-wheeled robot"
{forward}
[parameters.r]
value = 0.1
unit = "m"
[parameters.L]
value = 0.4
unit = "m"
[[wheels]]
name = "left"
type = "fixed"
x = "{x}"
y = "L/2"
beta = "{beta}"
radius = "r"
driven = true
[[wheels]]
name = "right"
type = "fixed"
x = "{x}"
y = "-L/2"
beta = "pi/2 - atan2(-L/2, {x})"
radius = "r"
driven = true
"""


@pytest.mark.parametrize(("x", "beta", "fragment"), [
    ("0", "0.05", "wheel left does not roll along the body x axis (its axle at 92.8648 deg"),
    ("0", "pi", "wheel left: a positive speed drives the robot backward"),
])
def test_a_robot_that_is_not_what_the_controller_assumes_is_refused(tmp_path, x, beta,
                                                                    fragment):
    path = toml(tmp_path, "odd", DIFF.format(name="odd", forward="", x=x, beta=beta))
    with pytest.raises(TargetNotApplicable, match="no ROS 2 controller drives odd: ") as info:
        controller_for(load_robot(path))
    assert fragment in str(info.value)


def test_an_axle_off_the_origin_keeps_its_values_and_says_where_the_odometry_is(tmp_path):
    """The controller's parameters do not depend on where the origin is along x; its odometry
    is the axle centre's motion, which the file says."""
    path = toml(tmp_path, "ahead", DIFF.format(name="ahead", forward="", x="0.2",
                                               beta="pi/2 - atan2(L/2, 0.2)"))
    model = derive(load_robot(path))
    controller, params = params_of(model)
    assert controller == "diff_drive_controller"
    assert params["wheel_separation"] == 0.4 and params["wheel_radius"] == 0.1
    assert "the motion of the axle's centre, 0.2 m ahead of this description's origin" in \
        " ".join(line.lstrip("# ") for line in text_of(model).splitlines())


def test_skid_steer_needs_the_contact_model(tmp_path):
    from symkin.description.loader import preset_path

    text = preset_path("skid6").read_text().replace('forward = "contact"\n', "")
    text = text.replace('name = "skid6"', 'name = "ideal6"')
    start = text.index("[parameters.lateral_weight]")
    text = text[:start] + text[text.index("[[wheels]]"):]
    with pytest.raises(TargetNotApplicable, match='set forward = "contact" in'):
        controller_for(load_robot(toml(tmp_path, "ideal6", text)))


def test_parallel_steering_is_not_what_ackermann_steering_controller_commands():
    from tests.docs.examples import toml_blocks

    kart = next(b for b in toml_blocks() if 'name = "kart"' in b)  # docs/guide/describing.md
    robot = load_robot_text(kart)
    with pytest.raises(TargetNotApplicable, match="not exact Ackermann"):
        controller_for(robot)


def load_robot_text(text):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "robot.toml"
        path.write_text(text)
        return load_robot(path)


def test_assumed_joint_names_that_clash_are_refused(tmp_path):
    from symkin.description.loader import preset_path

    text = preset_path("car4").read_text().replace('name = "rear_left"',
                                                   'name = "front_left_steer"')
    path = toml(tmp_path, "car4", text)
    with pytest.raises(TargetNotApplicable, match="'front_left_steer_joint' stands for two"):
        controller_for(load_robot(path))


def test_explicit_ros2_for_a_robot_no_controller_drives_exits_2_and_writes_nothing(
        tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["derive", "swerve4", "--emit", "numpy,ros2", "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        "symkin: error: no ROS 2 controller drives swerve4: every wheel is steered (4 steered, "
        "4 driven: a swerve drive): the steering controllers of ros2_controllers (Jazzy) need a "
        "fixed axle, and it has no controller for independently steered wheels"]
    assert not out.exists()


def test_emit_all_skips_ros2_with_a_notice_and_writes_the_rest(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["derive", "omni3", "--emit", "all", "--out", str(out), "-q"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [line for line in err if line.startswith("symkin: notice: ros2 skipped: no "
                                                          "ROS 2 controller drives omni3: ")]
    assert len(err) == 1
    assert sorted(p.name for p in (out / "omni3").iterdir()) == [
        "omni3.h", "omni3.md", "omni3.tex", "omni3.xml", "omni3_casadi.py", "omni3_numpy.py"]
    assert main(["derive", "diffdrive", "--emit", "all", "--out", str(out), "-q"]) == 0
    assert capsys.readouterr().err == ""
    assert (out / "diffdrive" / "diffdrive_ros2_controllers.yaml").is_file()


def test_render_targets_raises_for_a_robot_no_controller_drives():
    with pytest.raises(TargetNotApplicable):
        render_targets(model_of("swerve4"), ["ros2"])
    assert "ros2" in TARGETS


@pytest.mark.parametrize("value", [0.4, 1e-05, 2.5e-12, 1.8510478045613177, 3e20, 100.0])
def test_numbers_load_back_exactly_as_floats(value):
    loaded = yaml.safe_load(f"v: {_number(value)}")["v"]
    assert isinstance(loaded, float) and loaded == value
