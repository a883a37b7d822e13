"""The simulation study's building blocks, against known answers."""

import math

import numpy as np
import pytest

from symkin import SymkinError
from symkin.sim import study
from symkin.sim.integrators import arc_step, integrate
from symkin.sim.study import run_primitive, run_trajectory
from symkin.sim.trajectories import circle, lemniscate
from tests.conftest import model_of


@pytest.fixture
def primitive(numpy_of):
    """The primitive ``name`` of the preset ``robot`` (its paper table)."""
    return lambda robot, name: study.primitive(model_of(robot), numpy_of(robot), name)


def test_straight_primitive_ends_where_speed_times_time_says(numpy_of, primitive):
    run = run_primitive(numpy_of("diffdrive"), primitive("diffdrive", "forward"))
    assert np.allclose(run.poses[-1], [5.0, 0.0, 0.0], atol=1e-12)  # 0.5 m/s for 10 s


def test_in_place_rotation_keeps_the_position(numpy_of, primitive):
    for robot, name in (("diffdrive", "rotate_ccw"), ("mecanum", "rotate_ccw"),
                        ("omni3", "rotate")):
        run = run_primitive(numpy_of(robot), primitive(robot, name))
        assert np.max(np.abs(run.poses[:, :2])) < 1e-12, robot
        assert abs(run.poses[-1, 2]) > 1.0


def test_ackermann_arc_has_radius_wheelbase_over_tan_steer(numpy_of, primitive):
    mod = numpy_of("ackermann")
    for name in ("left_10deg", "left_20deg", "right_20deg"):
        prim = primitive("ackermann", name)
        run = run_primitive(mod, prim, integrator="exact")
        steer = prim.u[2]
        radius = 0.6 / math.tan(abs(steer))
        centre = np.array([0.0, math.copysign(radius, steer)])
        distances = np.linalg.norm(run.poses[:, :2] - centre, axis=1)
        assert np.allclose(distances, radius, atol=1e-9), name


def test_mecanum_lateral_primitive_moves_only_sideways(numpy_of, primitive):
    run = run_primitive(numpy_of("mecanum"), primitive("mecanum", "left"))
    assert np.max(np.abs(run.poses[:, 0])) < 1e-12 and np.max(np.abs(run.poses[:, 2])) < 1e-12
    assert run.poses[-1, 1] == pytest.approx(5.0, abs=1e-12)


def test_omni3_primitives_come_from_the_ik_without_drift(numpy_of, primitive):
    run = run_primitive(numpy_of("omni3"), primitive("omni3", "diagonal"))
    assert np.allclose(run.poses[-1], [2.0, 2.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("robot", ["diffdrive", "ackermann", "omni3", "mecanum"])
def test_euler_is_first_order_rk4_fourth_order_on_the_circle(robot, numpy_of):
    model, mod = model_of(robot), numpy_of(robot)

    def rmse(integrator, dt):
        return float(run_trajectory(model, mod, circle(), dt, integrator).metrics()["rmse"])

    assert rmse("euler", 0.01) / rmse("euler", 0.005) == pytest.approx(2.0, rel=0.01)
    assert rmse("rk4", 0.2) / rmse("rk4", 0.1) == pytest.approx(16.0, rel=0.05)


def test_exact_arc_matches_the_closed_form_circle(numpy_of):
    run = run_trajectory(model_of("diffdrive"), numpy_of("diffdrive"), circle(), 0.01, "exact")
    assert float(run.metrics()["max"]) < 1e-9


def test_arc_step_is_exact_for_a_constant_twist():
    twist = np.array([0.4, 0.1, 0.7])
    pose = np.array([0.3, -0.2, 0.5])
    # ten small steps equal one big one
    small = pose.copy()
    for _ in range(10):
        small = arc_step(small, twist, 0.1)
    assert np.allclose(small, arc_step(pose, twist, 1.0), atol=1e-14)
    straight = arc_step(np.zeros(3), np.array([1.0, 0.0, 0.0]), 2.0)
    assert np.allclose(straight, [2.0, 0.0, 0.0])


def test_rollouts_are_batched(numpy_of):
    mod = numpy_of("diffdrive")
    u = np.array([[0.5, 0.5], [-0.2, 0.2], [0.3, 0.5]])
    times, poses = integrate(mod, np.zeros(3), lambda t: u, 0.01, 1.0)
    assert poses.shape == (101, 3, 3)
    for i in range(3):
        _, single = integrate(mod, np.zeros(3), lambda t, i=i: u[i], 0.01, 1.0)
        assert np.allclose(poses[:, i], single, atol=0)


def test_modelled_misalignment_is_as_good_as_ideal_and_neglected_is_worse(numpy_of):
    model, mod = model_of("diffdrive"), numpy_of("diffdrive")
    true = {"delta_left": math.radians(5), "delta_right": math.radians(2)}
    ideal = float(run_trajectory(model, mod, circle()).metrics()["rmse"])
    modelled = float(run_trajectory(model, mod, circle(), params=true).metrics()["rmse"])
    neglected = float(run_trajectory(model, mod, circle(), params=true,
                                     command_params={}).metrics()["rmse"])
    assert modelled == pytest.approx(ideal, rel=1e-6)
    assert neglected > 5 * modelled


def test_infeasible_trajectory_is_refused_with_the_angle_it_needs(numpy_of):
    model, mod = model_of("ackermann"), numpy_of("ackermann")
    run_trajectory(model, mod, lemniscate())  # a = 3 m: needs 38.6 deg, limit 40 deg
    with pytest.raises(SymkinError, match=r"would need a steering angle of 70\.8 deg, its "
                                          r"limit is 40\.0 deg"):
        run_trajectory(model, mod, lemniscate(a=1.0, b=1.0))


def test_lemniscate_starts_at_the_origin_and_closes(numpy_of):
    for phase in (0.0, 0.7, math.pi / 4):
        q, qdot = lemniscate(phase=phase).state(np.array([0.0, 40.0]))
        assert np.allclose(q[:, :2], 0.0, atol=1e-12)
        assert np.linalg.norm(qdot[0, :2]) > 0.1


def test_the_default_lemniscate_starts_at_q0_zero_heading_along_x():
    """phi = pi/4: the top of the right lobe, tangent +x; phi = 0: the crossing point,
    heading atan2(b, a) = 33.7 deg for a = 3 m, b = 2 m."""
    trajectory = lemniscate()
    assert trajectory.parameters["phase"] == pytest.approx(math.pi / 4)
    q, qdot = trajectory.state(0.0)
    assert q == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    w = 2 * math.pi / 40.0
    assert qdot[:2] == pytest.approx([3.0 * w * math.cos(math.pi / 4), 0.0], abs=1e-12)
    q, _ = lemniscate(phase=0.0).state(0.0)
    assert math.degrees(q[2]) == pytest.approx(math.degrees(math.atan2(2.0, 3.0)))
    assert math.degrees(q[2]) == pytest.approx(33.69, abs=0.01)
    # the paper's form y = b sin(arg) cos(arg): y spans +-b/2 about the lobes' centre
    t = np.linspace(0.0, 40.0, 4001)
    q, _ = trajectory.state(t)
    assert np.ptp(q[:, 1]) == pytest.approx(2.0, abs=1e-6)
    assert np.ptp(q[:, 0]) == pytest.approx(6.0, abs=1e-6)


def _steering_from_curvature(a: float, b: float, wheelbase: float = 0.6) -> float:
    """The bicycle's steering atan(W kappa) at the largest curvature of the Gerono lemniscate
    x = a sin s, y = (b/2) sin 2s, from its closed-form derivatives on a fine grid, deg."""
    s = np.linspace(0.0, 2 * math.pi, 2_000_001)
    dx, dy = a * np.cos(s), b * np.cos(2 * s)
    ddx, ddy = -a * np.sin(s), -2 * b * np.sin(2 * s)
    kappa = np.abs(dx * ddy - dy * ddx) / (dx**2 + dy**2) ** 1.5
    return math.degrees(math.atan(wheelbase * kappa.max()))


def test_required_steering_is_the_bicycles_at_the_largest_curvature(numpy_of):
    model, mod = model_of("ackermann"), numpy_of("ackermann")
    for (a, b), expected in (((3.0, 2.0), 38.6), ((1.0, 2.0), 78.7), ((1.0, 1.0), 70.8)):
        for phase in (0.0, math.pi / 4):  # the phase moves the start, not the path
            need = study.required_steering(model, mod, lemniscate(a=a, b=b, phase=phase), {})
            assert list(need) == ["steer"]  # by steering input
            assert math.degrees(need["steer"]) == pytest.approx(expected, abs=0.05)
            assert math.degrees(need["steer"]) == pytest.approx(
                _steering_from_curvature(a, b), abs=0.05)
    # on the circle of radius 1 m: atan(W / R)
    need = study.required_steering(model, mod, circle(), {})["steer"]
    assert need == pytest.approx(math.atan(0.6), abs=1e-9)
    assert study.required_steering(model_of("diffdrive"), numpy_of("diffdrive"), circle(),
                                   {}) == {}
    with pytest.raises(SymkinError, match=r"would need a steering angle of 78\.7 deg"):
        study.check_steering(model, mod, lemniscate(a=1.0, b=2.0), {})



class _KinematicEngine:
    """An Engine for ``study.run_*_in`` without MuJoCo: ``module`` integrated exactly, the
    call recorded (the engine receives the commands, the start pose and the start twist)."""

    def __init__(self, module, params, call: dict):
        self.module, self.params, self.call = module, params, call

    def run(self, commands, dt, duration, q0=None, twist0=None, progress=None):
        self.call.update(q0=q0, twist0=twist0, duration=duration)
        start = np.zeros(3) if q0 is None else q0
        return integrate(self.module, start, commands, dt, duration, "exact", self.params)


def test_an_engine_given_to_the_study_runs_its_open_loop_commands(numpy_of):
    """sim does not import physics: the caller hands it the engine (physics.engine.Simulator
    in the CLI and the report); a kinematic stand-in gives the kinematic run back."""
    model, module = model_of("diffdrive"), numpy_of("diffdrive")
    calls: list[dict] = []

    def engine(built, params, command_params):
        assert built is model
        calls.append({"params": params, "command_params": command_params})
        return _KinematicEngine(module, params, calls[-1])

    trajectory = circle()
    study.run_trajectory_in(engine, model, module, trajectory, 0.01, command_params={})
    assert calls[-1]["twist0"] is None  # by default a run starts at rest
    run = study.run_trajectory_in(engine, model, module, trajectory, 0.01, command_params={},
                                  start="moving")
    assert calls[-1]["params"] is None and calls[-1]["command_params"] == {}
    assert calls[-1]["duration"] == trajectory.duration
    assert np.allclose(calls[-1]["twist0"], [2 * math.pi / 10.0, 0.0, 2 * math.pi / 10.0])
    assert np.array_equal(calls[-1]["twist0"], trajectory.initial_twist())
    kinematic = run_trajectory(model, module, trajectory, 0.01, "exact")
    # the engine gets the commands evaluated once on the whole grid (vectorised: within a
    # rounding of the kinematic run's, which evaluates them step by step)
    assert np.allclose(run.poses, kinematic.poses, rtol=0.0, atol=1e-12)
    assert np.array_equal(run.reference, kinematic.reference)
    prim = study.primitive(model, module, "forward")
    study.run_primitive_in(engine, model, module, prim, 0.01, 2.0)
    assert calls[-1]["twist0"] is None
    run = study.run_primitive_in(engine, model, module, prim, 0.01, 2.0, start="moving")
    assert calls[-1]["q0"] is None and calls[-1]["command_params"] is None
    assert np.allclose(calls[-1]["twist0"], [0.5, 0.0, 0.0])
    assert np.allclose(run.poses[-1], [1.0, 0.0, 0.0], atol=1e-12)


def test_cross_track_and_heading_errors_are_the_closed_forms_of_a_circle():
    """A robot 1 s late on the reference circle (R = 1 m, T = 10 s): its time-synchronised
    position RMSE is the chord of the lag, 2 R sin(pi / 10), its cross-track error 0 (up to
    the polyline's chord sagitta, R (1 - cos(pi / 1000))), its heading RMSE the lag's angle;
    a robot on a concentric circle 0.1 m outside, on time, has cross-track 0.1 m."""
    from symkin.sim.study import Run, cross_track_errors

    t = np.linspace(0.0, 10.0, 1001)
    w, radius = 2 * np.pi / 10.0, 1.0

    def on_circle(r: float, lag: float) -> np.ndarray:
        a = w * (t - lag)
        return np.stack([r * np.sin(a), radius - r * np.cos(a), a], -1)

    reference = on_circle(radius, 0.0)
    late = Run(t, on_circle(radius, 1.0), reference)  # once round: every point on the path
    assert float(late.metrics()["rmse"]) == pytest.approx(2 * radius * np.sin(np.pi / 10),
                                                          rel=1e-12)
    path = late.path_metrics()
    assert float(path["cross_track"]) < radius * (1 - np.cos(np.pi / 1000)) + 1e-15
    assert float(path["heading"]) == pytest.approx(w * 1.0, rel=1e-12)
    outside = cross_track_errors(on_circle(radius + 0.1, 0.0), reference)
    np.testing.assert_allclose(outside, 0.1, rtol=0, atol=1e-12)
    # a batch of runs (K, 2, 3) is each run against its own reference
    both = cross_track_errors(np.stack([reference, on_circle(radius + 0.1, 0.0)], 1),
                              np.stack([reference, reference], 1))
    np.testing.assert_allclose(both[:, 1], 0.1, rtol=0, atol=1e-12)
    assert float(np.max(both[:, 0])) < 1e-15
