"""Over-constrained and coupled robots in MuJoCo: skid-steer turning against the ideal and the
contact models, exact-Ackermann steering through one input, and misaligned axles."""

import math
import warnings

import numpy as np
import pytest

from symkin import derive
from symkin.cli import main
from symkin.description.loader import with_forward
from symkin.targets.mjcf.layout import Steering, steer_range
from symkin.targets.mjcf.readback import mjcf_problems
from symkin.targets.mjcf.writer import mjcf_xml, physical_model
from tests.conftest import model_of, require_module


@pytest.fixture(autouse=True)
def _mujoco():
    require_module("mujoco")


def _with_module(robot, module_root):
    """A model of ``robot`` (any forward rule) and its generated NumPy module."""
    from symkin.files import write_files
    from symkin.runtime import load_module
    from symkin.targets import numpy as numpy_target

    model = derive(robot)
    folder = module_root / f"{robot.name}-{robot.forward}"
    write_files(folder, numpy_target.render(model))
    return model, load_module(folder / f"{robot.name}_numpy.py")


@pytest.mark.parametrize("name", ["skid4", "skid6"])
def test_skid_steer_turns_slower_than_its_track_says_and_the_contact_model_is_closer(
        name, numpy_of, module_root):
    """Left wheels 0.5 m/s, right 1.0 m/s: the robot turns left, slower than the geometric
    (v_R - v_L) / T (its wheels slide sideways); the ideal model (least squares, Sigma from
    the sliding rows) gives omega = 0, the contact model (v_R - v_L) / (chi T). Measured:
    skid4 0.475 rad/s (contact 0.487, geometric 0.901), skid6 0.403 (contact 0.381, 0.833)."""
    from symkin.paper import referee

    model, module = model_of(name), numpy_of(name)
    ideal = _with_module(with_forward(model.robot, "least-squares"), module_root)
    row = referee.skid_turn(model, module, ideal, (model, module), 0.5, 1.0, duration=6.0)
    geometric = 0.5 / row.track
    assert 0.0 < row.omega_physics < 0.7 * geometric
    assert row.omega_ideal == pytest.approx(0.0, abs=1e-12)
    assert row.omega_contact == pytest.approx(0.5 / (row.chi * row.track), rel=1e-9)
    assert abs(row.omega_contact - row.omega_physics) < 0.1 * row.omega_physics
    assert abs(row.omega_contact - row.omega_physics) < abs(row.omega_ideal - row.omega_physics)
    # the effective track: 1.7 to 2.4 times the geometric one, near the contact model's
    assert 1.7 < row.chi_physics < 2.4
    assert row.track_measured == pytest.approx(row.track_contact, rel=0.1)
    # the wheel servos hold the commanded speeds within 2 % (full-friction motors)
    assert row.wheels_left == pytest.approx(0.5, rel=0.02)
    assert row.wheels_right == pytest.approx(1.0, rel=0.02)


def test_a_skid_steer_turn_keeps_every_wheel_on_the_floor(numpy_of):
    """Wheels sliding sideways must not hop (MuJoCo's default solimp lets the solver raise a
    sliding contact's normal force: the robot bounced on 1-2 of its 4 wheels and barely
    turned): every tick of a skid4 turn has its four wheel contacts."""
    from symkin.paper import referee
    from symkin.physics import engine

    model, module = model_of("skid4"), numpy_of("skid4")
    u = referee.side_speeds(model, 0.5, 1.0)
    sim = engine.Simulator(model)
    contacts = []
    sim.run(lambda t: u, 0.01, 4.0, None, module.fk_local(u),
            observe=lambda t: contacts.append(int(sim.data.ncon)))
    assert len(contacts) == 401 and set(contacts) == {4}


def test_scrubbing_robots_get_full_friction_motors_and_the_others_keep_theirs():
    values = {p.symbol: float(p.value) for p in model_of("skid4").robot.parameters}
    skid = physical_model(model_of("skid4"), values)[1]
    assert skid.scrubbing and skid.timestep == 0.001
    assert skid.torque_limit == pytest.approx(1.0 * 50.0 * 9.81 * 0.165 / 4)
    assert skid.servo_gain == pytest.approx(skid.torque_limit * 0.165 / 0.01)
    for name in ("diffdrive", "car4", "mecanum"):
        model = model_of(name)
        values = {p.symbol: float(p.value) for p in model.robot.parameters}
        settings = physical_model(model, values)[1]
        assert not settings.scrubbing and settings.servo_gain == 20.0


@pytest.mark.parametrize("degrees", [10, 25, 35])
def test_car4_drives_a_circle_of_radius_wheelbase_over_tan_steer(degrees, numpy_of):
    """One steering input, both front wheels on exact Ackermann: the rear axle's centre
    drives a circle of radius W / tan(steer) (measured: within 0.01 %, also at the 35 deg
    limit), every front wheel at its own angle tan(delta) = W tan s / (W -+ T/2 tan s)."""
    from symkin.physics import engine

    model, module = model_of("car4"), numpy_of("car4")
    wheelbase, track, v, steer = 0.6, 0.4, 0.5, math.radians(degrees)
    twist = np.array([v, 0.0, v * math.tan(steer) / wheelbase])
    with warnings.catch_warnings():  # at 35 deg the IK's angle is the limit up to rounding
        warnings.simplefilter("ignore")
        u = np.asarray(module.ik_local(twist), dtype=float)
    u[2] = steer  # exactly the input
    sim = engine.Simulator(model)
    _, poses = sim.run(lambda t: u, 0.01, 15.0, None, twist)
    x, y = poses[:, 0], poses[:, 1]
    cx, cy, c = np.linalg.lstsq(np.c_[2 * x, 2 * y, np.ones_like(x)], x**2 + y**2,
                                rcond=None)[0]
    radius = math.sqrt(c + cx**2 + cy**2)
    assert radius == pytest.approx(wheelbase / math.tan(steer), rel=0.02)
    assert abs(cx) < 0.02 and cy == pytest.approx(radius, rel=0.02)
    import mujoco

    angles = [sim.data.qpos[sim.mj.jnt_qposadr[mujoco.mj_name2id(
        sim.mj, mujoco.mjtObj.mjOBJ_JOINT, f"steer_{w}")]] for w in ("front_left", "front_right")]
    inner = math.atan2(wheelbase * math.sin(steer),
                       wheelbase * math.cos(steer) - track / 2 * math.sin(steer))
    outer = math.atan2(wheelbase * math.sin(steer),
                       wheelbase * math.cos(steer) + track / 2 * math.sin(steer))
    assert angles == pytest.approx([inner, outer], abs=2e-3)


def test_a_coupled_wheel_follows_its_coupling_and_its_hinge_covers_its_reach():
    robot = model_of("car4").robot
    values = {p.symbol: float(p.value) for p in robot.parameters}
    s = math.radians(20)
    angles = Steering(robot, values).angles([s])
    assert angles == pytest.approx([math.atan2(0.6 * math.sin(s), 0.6 * math.cos(s) - 0.2
                                               * math.sin(s)),
                                    math.atan2(0.6 * math.sin(s), 0.6 * math.cos(s) + 0.2
                                               * math.sin(s))], abs=1e-14)
    # the inner wheel at the input's 35 deg limit: atan(W tan 35 / (W - T/2 tan 35))
    limit = math.radians(35)
    reach = math.atan(0.6 * math.tan(limit) / (0.6 - 0.2 * math.tan(limit)))
    for w in robot.steered:
        assert steer_range(robot, w, values) == pytest.approx(reach, abs=1e-12)
    # an independently steered wheel: its own limit
    ackermann = model_of("ackermann").robot
    front = ackermann.steered[0]
    assert steer_range(ackermann, front, {p.symbol: float(p.value)
                                          for p in ackermann.parameters}) == \
        pytest.approx(math.radians(40))


def test_check_finds_a_coupled_wheels_steering_range_too_small(tmp_path):
    model = model_of("car4")
    path = tmp_path / "car4.xml"
    path.write_text(mjcf_xml(model))
    assert mjcf_problems(model, path) == []
    text = path.read_text().replace('range="-0.740167429 0.740167429"',
                                    'range="-0.610865238 0.610865238"', 1)
    path.write_text(text)
    problems = mjcf_problems(model, path)
    assert len(problems) == 1 and "front_left: steering hinge range" in problems[0]


@pytest.mark.parametrize("name", ["car4", "skid4", "skid6"])
def test_check_shows_the_mjcf_row_ok_without_notices(name, capsys):
    assert main(["check", name, "--targets", "mjcf", "-q"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if "MJCF wheels" in line)
    assert row.split()[-2] == "ok"
    assert "mjcf:" not in out


def test_parallel_yaw_drift_is_the_contact_models_not_the_ideal_ones(numpy_of, module_root):
    """Straight ahead 10 s at 0.5 m/s with both wheels turned +2 deg: physics drifts 5 m x
    sin 2 deg = 0.1745 m left, the contact model the same within 1 %, the ideal model 0.
    Toe-in: no drift in any, but physics loses distance (0.18 %) as the contact model does
    (v cos delta), while the ideal model gains (v / cos delta)."""
    from symkin.paper import referee

    model, module = model_of("diffdrive"), numpy_of("diffdrive")
    contact = _with_module(with_forward(model.robot, "contact"), module_root)
    d = math.radians(2)
    rows = {r.case: r for r in referee.straight_runs(
        model, module, contact, d, cases={"parallel yaw": {"delta_left": d, "delta_right": d},
                                         "toe-in": {"delta_left": -d, "delta_right": d}})}
    drift = rows["parallel yaw"]
    assert drift.physics[1] == pytest.approx(5.0 * math.sin(d), rel=0.01)
    assert np.sign(drift.contact[1]) == np.sign(drift.physics[1])
    assert drift.contact[1] == pytest.approx(drift.physics[1], rel=0.01)
    assert abs(drift.ideal[1]) < 1e-12
    assert drift.closer(1) == "contact"
    scrub, nominal = rows["toe-in"], rows["nominal"]
    assert abs(scrub.physics[1]) < 1e-3
    assert scrub.physics[0] < nominal.physics[0]
    assert scrub.contact[0] < 5.0 < scrub.ideal[0]


def test_skid_and_car_simulate_with_mujoco(capsys):
    for name, primitive in (("skid4", "forward"), ("skid6", "backward"), ("car4", "forward")):
        assert main(["simulate", name, "--primitive", primitive, "--engine", "mujoco",
                     "-q"]) == 0
    assert main(["simulate", "car4", "--trajectory", "circle", "--engine", "mujoco",
                 "--start", "moving", "-q"]) == 0
    out = capsys.readouterr().out
    assert "car4, circle, mujoco" in out
    rmse = float(out.split("car4, circle, mujoco")[1].split("RMSE ")[1].split(" m")[0])
    assert rmse < 0.01  # exact Ackermann: the car follows the 1 m circle within 1 cm


def test_the_referee_scores_the_contact_model_on_the_circle(numpy_of, module_root):
    """Diff drive, 1 m circle, every wheel +2 deg: the contact model predicts about half of
    the physical effect (measured 0.52), the ideal model none of it (0.02)."""
    from symkin.paper import referee
    from symkin.sim.trajectories import circle

    model, module = model_of("diffdrive"), numpy_of("diffdrive")
    contact = _with_module(with_forward(model.robot, "contact"), module_root)
    d = math.radians(2)
    (row,) = referee.referee(model, module, circle(), d, contact=contact,
                             extra={"parallel yaw": {"delta_left": d, "delta_right": d}}
                             )[-1:]
    assert row.case == "parallel yaw" and row.contact_prediction is not None
    assert abs(row.explained) < 0.2
    assert row.contact_explained > 0.3 and row.contact_explained > row.explained + 0.3
