"""URDF and xacro files in the styles of public robot packages (tests/urdf/fixtures/, whose
README says what each imitates) are imported, and the imported model agrees with the geometry
written down by hand in fixtures/expected.json (not computed by the importer):

* each wheel's kind, joint, contact point (x, y) and radius, in the URDF's joint order;
* the inverse kinematics: every driven wheel's speed is its contact point's velocity along its
  rolling direction, (vx - omega y) cos psi + (vy + omega x) sin psi (divided by cos gamma
  along psi + gamma for a Swedish wheel), to 1e-9;
* the forward kinematics returns the twist for twists the wheels allow;
* ``symkin check`` passes on the URDF itself.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from symkin.cli import main
from symkin.derivation import derive
from symkin.description.domain import numeric
from symkin.urdf import ImportOptions, import_description, load_urdf
from symkin.urdf.tree import ROUNDING
from symkin.verify.check import numpy_target
from tests.conftest import ROOT

FIXTURES = ROOT / "tests" / "urdf" / "fixtures"
EXPECTED = json.loads((FIXTURES / "expected.json").read_text())
TOLERANCE = 1e-9
ANGLE_TOLERANCE = 2e-8  # rad: expected.json gives directions in degrees with 6 decimals


def _options(entry: dict) -> ImportOptions:
    given = entry.get("options", {})
    swedish = {joint: f"{angle}deg" for joint, angle in given.get("swedish", {}).items()}
    return ImportOptions(
        xacro_args=dict(given.get("xacro_args", {})),
        package_dirs={k: FIXTURES / v for k, v in given.get("package_dirs", {}).items()},
        swedish=swedish, base=entry.get("base"))


def _cli_options(entry: dict) -> list[str]:
    options = _options(entry)
    argv = [f"--xacro-arg={k}:={v}" for k, v in options.xacro_args.items()]
    argv += [f"--package-dir={k}={v}" for k, v in options.package_dirs.items()]
    argv += [f"--swedish={v}" if k == "*" else f"--swedish={k}={v}"
             for k, v in options.swedish.items()]
    return argv + ([f"--base={options.base}"] if options.base else [])


@pytest.fixture(scope="module", params=sorted(EXPECTED))
def imported(request):
    entry = EXPECTED[request.param]
    robot, found = load_urdf(FIXTURES / entry["file"], _options(entry))
    return entry, robot, found


def _rolling(entry_wheel: dict) -> float:
    """The wheel's rolling direction (rad); within ROUNDING of a multiple of 15 degrees it is
    that multiple: the importer takes such a rest as rounding of the written rpy (and says
    so in the description), unless the fixture records it as a deliberate misalignment."""
    angle = math.radians(entry_wheel["rolling_deg"])
    rest = math.remainder(angle, math.pi / 12)
    if abs(rest) <= ROUNDING and "misalignment_deg" not in entry_wheel:
        return angle - rest
    return angle


def test_wheels_are_found_in_the_urdf_order_with_their_geometry(imported):
    entry, robot, _ = imported
    expected = entry["wheels"]
    assert [w.type.value for w in robot.wheels] == [e["kind"] for e in expected]
    values = robot.nominal(misaligned=True)
    for w, e in zip(robot.wheels, expected):
        if e["kind"] != "castor":
            assert w.joint == e["joint"]
        assert w.steer_joint == e.get("steer_joint")
        x, y = numeric(w.x, values), numeric(w.y, values)
        # a castor on a swivel sits at its swivel axis, the wheel trailing by its offset (the
        # description's castor convention)
        ex, ey = (e["swivel_x"], e["swivel_y"]) if "swivel_x" in e else (e["x"], e["y"])
        assert abs(x - ex) < TOLERANCE and abs(y - ey) < TOLERANCE, (w.name, x, y)
        if e["kind"] == "castor":
            assert abs(numeric(w.offset, values) - e["castor_offset"]) < TOLERANCE
            if e["radius"] is not None:
                assert abs(numeric(w.radius, values) - e["radius"]) < TOLERANCE
            continue
        assert abs(numeric(w.radius, values) - e["radius"]) < TOLERANCE
        # the rolling direction: psi = alpha + beta + delta - pi/2 (the axle's minus pi/2), exact
        # up to what the importer documents as rounding of the written rpy
        psi = numeric(w.alpha + w.beta + w.delta - sp_pi_2(), values)
        off = math.remainder(psi - _rolling(e), 2 * math.pi)
        assert abs(off) < ANGLE_TOLERANCE, (w.name, off)
        if "gamma_deg" in e:
            assert abs(numeric(w.gamma, values) - math.radians(e["gamma_deg"])) < TOLERANCE
        if e["kind"] == "steered" and w.steer_limit is not None:
            assert abs(float(w.steer_limit) - min(map(abs, e["steer_limit"]))) < TOLERANCE


def sp_pi_2():
    import sympy as sp

    return sp.pi / 2


def _geometry_speed(e: dict, twist: np.ndarray, steer: float = 0.0) -> float:
    """A wheel's tangential speed from the hand-written geometry."""
    vx, vy, omega = twist
    psi = _rolling(e) + steer
    gamma = math.radians(e.get("gamma_deg", 0.0))
    cx, cy = vx - omega * e["y"], vy + omega * e["x"]
    return (cx * math.cos(psi + gamma) + cy * math.sin(psi + gamma)) / math.cos(gamma)


def _admissible(entry: dict, rng: np.random.Generator) -> list[np.ndarray]:
    """Twists every fixed standard wheel allows (no sliding): their contact velocity is along
    their rolling direction (the robot's admissible motions, from the expected geometry)."""
    fixed = [e for e in entry["wheels"] if e["kind"] == "fixed"]
    twists = []
    for _ in range(4):
        # moderate turns: within a car's steering limits
        vx, vy, omega = 1 + 0.3 * rng.normal(), rng.normal(), 0.3 * rng.normal()
        if fixed:
            # the sliding constraint of one fixed wheel decides vy (axles through y = 0...)
            e = fixed[0]
            psi = _rolling(e)
            # -(vx - omega y) sin psi + (vy + omega x) cos psi = 0
            vy = ((vx - omega * e["y"]) * math.sin(psi)) / math.cos(psi) - omega * e["x"]
        twists.append(np.array([vx, vy, omega]))
    if len({(e["x"], round(_rolling(e) % math.pi, 9)) for e in fixed}) > 1:
        # fixed wheels on two axles (skid-steer): only straight motion is free of slip
        twists = [np.array([t[0], 0.0, 0.0]) for t in twists]
    return twists


def test_inverse_kinematics_is_the_geometry(imported):
    entry, robot, _ = imported
    model = derive(robot)
    module = numpy_target(model, None)
    rng = np.random.default_rng(7)
    driven = [e for e in entry["wheels"] if e["kind"] != "castor" and
              next(w for w in robot.wheels if w.joint == e["joint"]).driven]
    for twist in _admissible(entry, rng):
        u = np.asarray(module.ik_local(twist), dtype=float)
        speeds = u[:len(driven)]
        steers = u[len(driven):]
        if robot.steered:
            # the steering angle the IK chose: the wheel then rolls along its contact velocity
            steered = next(e for e in entry["wheels"] if e["kind"] == "steered")
            cx = twist[0] - twist[2] * steered["y"]
            cy = twist[1] + twist[2] * steered["x"]
            angle = math.atan2(cy, cx) - _rolling(steered)
            angle = math.remainder(angle, math.pi)
            reference = [_geometry_speed(e, twist, angle if e["kind"] == "steered" else 0.0)
                         for e in driven]
            if len(robot.steer_inputs) == 1 and not robot.steering:
                assert abs(math.remainder(steers[0] - angle, math.pi)) < TOLERANCE
        else:
            reference = [_geometry_speed(e, twist) for e in driven]
        np.testing.assert_allclose(speeds, reference, atol=TOLERANCE, rtol=0)
        if robot.forward.value != "contact" or not twist[1] and not twist[2]:
            back = np.asarray(module.fk_local(u), dtype=float)
            np.testing.assert_allclose(back, twist, atol=TOLERANCE, rtol=0)


def test_ackermann_steering_is_the_bicycle_angle_at_the_front_axle():
    entry = EXPECTED["ackermann_car"]
    robot, _ = load_urdf(FIXTURES / entry["file"], _options(entry))
    module = numpy_target(derive(robot), None)
    rear = [e for e in entry["wheels"] if e["kind"] == "fixed"]
    front = [e for e in entry["wheels"] if e["kind"] == "steered"]
    wheelbase = front[0]["x"] - rear[0]["x"]
    for v, omega in ((1.0, 0.3), (0.5, -0.5), (-0.7, 0.2)):
        twist = np.array([v, -omega * rear[0]["x"], omega])  # the rear axle does not slide
        u = np.asarray(module.ik_local(twist), dtype=float)
        assert abs(u[-1] - math.atan(wheelbase * omega / v)) < TOLERANCE
        np.testing.assert_allclose(u[:2], [_geometry_speed(e, twist) for e in rear],
                                   atol=TOLERANCE)


def test_warnings_are_reported_and_clean_files_have_none(imported):
    entry, _, found = imported
    for fragment in entry.get("expect_warning", []):
        assert any(fragment in w for w in found.warnings), (fragment, found.warnings)
    for fragment in entry.get("forbid_warning", []):
        assert not any(fragment in w for w in found.warnings), found.warnings


def test_the_description_names_the_geometry_and_lists_every_decision(imported):
    entry, robot, found = imported
    declared = [p.name for p in robot.parameters if p.misalignment_of is None]
    rolling = [e for e in entry["wheels"] if e["kind"] != "castor"]
    assert "wheel_radius" in declared or any("wheel_radius" in n for n in declared)
    if len({abs(e["y"]) for e in rolling} - {0.0}) == 1 and \
            len({e["y"] > 0 for e in rolling if e["y"]}) == 2:
        assert "track" in declared
    assert "# Every decision of the importer" in found.text
    assert "driven:" in found.text and "wheel order:" in found.text


def test_symkin_check_passes_on_the_urdf(imported, capsys):
    entry, _, _ = imported
    argv = ["check", str(FIXTURES / entry["file"]), *_cli_options(entry), "--samples", "4",
            "--targets", "numpy,casadi,c", "-q"]
    assert main(argv) == 0, capsys.readouterr()
    assert "checks pass" in capsys.readouterr().out


def test_wheel_order_is_the_users_choice():
    entry = EXPECTED["mecanum"]
    order = ("fl_wheel_joint", "fr_wheel_joint", "rl_wheel_joint", "rr_wheel_joint")
    options = _options(entry)
    robot, found = load_urdf(FIXTURES / entry["file"],
                             ImportOptions(**{**options.__dict__, "order": order}))
    assert tuple(w.joint for w in robot.wheels) == order
    assert "wheel order: fl_wheel_joint, fr_wheel_joint, rl_wheel_joint, rr_wheel_joint " \
        "(--wheel-order)" in found.text


def test_import_writes_a_description_that_loads_the_same(tmp_path, capsys):
    entry = EXPECTED["diffbot"]
    out = tmp_path / "diffbot.toml"
    assert main(["import", str(FIXTURES / entry["file"]), "--out", str(out), "-q"]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    text = out.read_text()
    assert text == import_description(FIXTURES / entry["file"]).text
    again = tmp_path / "again.toml"
    assert main(["import", str(FIXTURES / entry["file"]), "--out", str(again), "-q"]) == 0
    assert again.read_bytes() == out.read_bytes()
    capsys.readouterr()
    assert main(["show", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "v_wheel_left" in shown and "track" in shown


def test_derive_from_a_urdf_names_it_in_the_preamble(tmp_path, capsys):
    entry = EXPECTED["skid4"]
    path = FIXTURES / entry["file"]
    assert main(["derive", str(path), *_cli_options(entry), "--emit", "c", "--out",
                 str(tmp_path), "-q"]) == 0
    header = (tmp_path / "skid4" / "skid4.h").read_text()
    assert "skid4.urdf.xacro, imported" in header
    assert "wheel_radius" in header and "track" in header


def test_xacro_arguments_change_the_imported_values():
    a = _options(EXPECTED["skid4"])
    big = EXPECTED["skid4_big_wheels"]
    robot, _ = load_urdf(FIXTURES / big["file"], _options(big))
    values = {p.name: float(p.value) for p in robot.parameters}
    radius = {e["radius"] for e in big["wheels"]}
    assert values["wheel_radius"] == pytest.approx(radius.pop(), abs=1e-12)
    default, _ = load_urdf(FIXTURES / big["file"], a)
    assert float(default.parameter("wheel_radius").value) == pytest.approx(
        EXPECTED["skid4"]["wheels"][0]["radius"], abs=1e-12)


def test_plain_urdf_is_not_passed_to_xacro(monkeypatch):
    """A file without xacro markup never reaches the child process."""
    import subprocess

    def refuse(*args, **kwargs):
        raise AssertionError("xacro was run on a plain URDF")

    monkeypatch.setattr(subprocess, "run", refuse)
    robot, _ = load_urdf(FIXTURES / EXPECTED["diffbot"]["file"])
    assert robot.name == "diffbot"


def test_fixture_folder_is_complete():
    files = {e["file"] for e in EXPECTED.values()}
    assert all((FIXTURES / f).is_file() for f in files)
    assert {"urdf", "xacro", "urdf-with-xacro-markup"} <= {e["format"] for e in
                                                           EXPECTED.values()}
    kinds = {w["kind"] for e in EXPECTED.values() for w in e["wheels"]}
    assert kinds == {"fixed", "steered", "castor", "swedish"}
    assert Path(FIXTURES / "README.md").is_file()


def _ros2(entry_name: str, tmp_path, capsys, path: Path | None = None) -> tuple[str, dict]:
    import yaml

    entry = EXPECTED[entry_name]
    path = path or FIXTURES / entry["file"]
    assert main(["derive", str(path), *_cli_options(entry), "--emit", "ros2", "--out",
                 str(tmp_path), "-q"]) == 0
    (written,) = [Path(line) for line in capsys.readouterr().out.split()]
    data = yaml.safe_load(written.read_text())
    registered = data.pop("controller_manager")["ros__parameters"]
    ((controller, block),) = data.items()
    assert list(registered) == [controller] and "type" in registered[controller]
    return controller, block["ros__parameters"]


def test_ros2_from_urdf_differential_drive_carries_the_urdf_names(tmp_path, capsys):
    entry = EXPECTED["namespaced_robot_robot1"]
    controller, params = _ros2("namespaced_robot_robot1", tmp_path, capsys)
    left, right, _ = entry["wheels"]
    assert controller == "diff_drive_controller"
    assert params["left_wheel_names"] == [left["joint"]] == ["robot1/wheel_left_joint"]
    assert params["right_wheel_names"] == [right["joint"]]
    assert params["wheel_separation"] == pytest.approx(left["y"] - right["y"], abs=1e-12)
    assert params["wheel_radius"] == pytest.approx(left["radius"], abs=1e-12)


def test_ros2_from_urdf_skid_steer_lists_each_side(tmp_path, capsys):
    from symkin.derivation.contact import effective_track

    entry = EXPECTED["skid4"]
    controller, params = _ros2("skid4", tmp_path, capsys)
    wheels = entry["wheels"]
    assert controller == "diff_drive_controller"
    assert params["left_wheel_names"] == [w["joint"] for w in wheels if w["y"] > 0]
    assert params["right_wheel_names"] == [w["joint"] for w in wheels if w["y"] < 0]
    assert params["wheel_separation"] == pytest.approx(2 * wheels[0]["y"], abs=1e-12)
    assert params["wheel_radius"] == pytest.approx(wheels[0]["radius"], abs=1e-12)
    robot, _ = load_urdf(FIXTURES / entry["file"], _options(entry))
    track, chi = effective_track(robot)
    # chi = 1 + (wheelbase / track)^2 at lateral weight 1, from the hand-written geometry
    wheelbase = wheels[0]["x"] - wheels[2]["x"]
    assert params["wheel_separation_multiplier"] == pytest.approx(
        1 + (wheelbase / (2 * wheels[0]["y"])) ** 2, rel=1e-12)


def test_ros2_from_urdf_mecanum_names_each_corner(tmp_path, capsys):
    entry = EXPECTED["mecanum"]
    controller, params = _ros2("mecanum", tmp_path, capsys)
    by_corner = {(w["x"] > 0, w["y"] > 0): w for w in entry["wheels"]}
    assert controller == "mecanum_drive_controller"
    for corner, (front, left) in {"front_left": (True, True), "front_right": (True, False),
                                  "rear_left": (False, True),
                                  "rear_right": (False, False)}.items():
        assert params[f"{corner}_wheel_command_joint_name"] == by_corner[front, left]["joint"]
    fl = by_corner[True, True]
    kinematics = params["kinematics"]
    assert kinematics["wheels_radius"] == pytest.approx(fl["radius"], abs=1e-12)
    assert kinematics["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(
        fl["x"] + fl["y"], abs=1e-12)


def test_ros2_from_urdf_ackermann_car_names_its_knuckles(tmp_path, capsys):
    """The fixture's right knuckle turns about -z, which a steering controller cannot drive
    (refused, with the reason); with its axis turned round, the car gets its controller."""
    entry = EXPECTED["ackermann_car"]
    assert main(["derive", str(FIXTURES / entry["file"]), "--emit", "ros2", "--out",
                 str(tmp_path / "refused")]) == 2
    assert "its steering joint front_right_steering_joint turns about -z" in \
        capsys.readouterr().err
    text = (FIXTURES / entry["file"]).read_text()
    assert text.count('<axis xyz="0 0 -1"/>') == 1
    fixed = tmp_path / "ackermann_car.urdf"
    fixed.write_text(text.replace('<axis xyz="0 0 -1"/>', '<axis xyz="0 0 1"/>'))
    controller, params = _ros2("ackermann_car", tmp_path, capsys, fixed)
    rear = sorted((w for w in entry["wheels"] if w["kind"] == "fixed"), key=lambda w: w["y"])
    front = sorted((w for w in entry["wheels"] if w["kind"] == "steered"), key=lambda w: w["y"])
    assert controller == "ackermann_steering_controller"
    assert params["traction_joints_names"] == [w["joint"] for w in rear]  # right, then left
    assert params["steering_joints_names"] == [w["steer_joint"] for w in front]
    assert params["wheelbase"] == pytest.approx(front[0]["x"] - rear[0]["x"], abs=1e-12)
    assert params["traction_track_width"] == pytest.approx(rear[1]["y"] - rear[0]["y"],
                                                           abs=1e-12)


def test_ros2_refuses_a_urdf_whose_wheel_joint_turns_backward(tmp_path, capsys):
    """diffbot's right wheel rolls backward for a positive joint speed (its axis is -y): a
    ROS 2 drive controller would turn it the wrong way."""
    entry = EXPECTED["diffbot"]
    assert main(["derive", str(FIXTURES / entry["file"]), "--emit", "ros2", "--out",
                 str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("symkin: error: no ROS 2 controller drives diffbot: wheel "
                              "wheel_right: a positive speed drives the robot backward")
    assert not any(tmp_path.iterdir())
