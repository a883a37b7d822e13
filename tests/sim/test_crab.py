"""Open-loop commands under the contact model (issue 23, point 2): the heading offset by the
crab angle of the robot's plane of achievable twists, against references written apart from
the code (the crab angle from a least-squares solve on the numeric K, Mandow's chi)."""

import functools
import math

import numpy as np
import pytest

from symkin.derivation import derive
from symkin.description.loader import load_robot
from symkin.errors import SymkinError
from symkin.runtime import numpy_module
from symkin.sim import study
from symkin.sim.integrators import integrate
from symkin.sim.trajectories import circle, crab_angle, lemniscate
from tests.conftest import model_of

TABLE6 = {"delta_left": math.radians(5.0), "delta_right": math.radians(2.0)}


@functools.cache
def _model(name: str, which: str | None, ik: str | None = None):
    model = derive(study.model_robot(load_robot(name), which, ik))
    return model, numpy_module(model, None)


def _numeric_k(module, params) -> np.ndarray:
    """K (3 x N): the contact FK of the unit wheel-speed vectors."""
    return np.column_stack([module.fk_local(e, params) for e in np.eye(module.N_INPUTS)])


def _crab_on_the_circle(module, params, speed: float, turn: float) -> float:
    """beta = atan2(vy, vx) of the achievable twist with omega = turn and |v| = speed, from
    the numeric K: u = a + t b with K_omega a = turn (least squares) and K_omega b = 0, t a
    root of |K_v (a + t b)| = speed."""
    k = _numeric_k(module, params)
    a = np.linalg.lstsq(k[2:], [turn], rcond=None)[0]
    b = np.linalg.svd(k[2:])[2][-1]  # the null direction of the omega row
    p, q = k[:2] @ a, k[:2] @ b
    roots = np.roots([q @ q, 2 * p @ q, p @ p - speed**2])
    v = [p + t * q for t in roots.real]
    vx, vy = max(v, key=lambda w: w[0])  # forward travel
    return math.atan2(vy, vx)


def test_the_misaligned_diffdrive_crabs_by_the_angle_its_contact_model_says():
    model, module = _model("diffdrive", "contact")
    assert model.inverse.kind == "contact"
    c = circle()
    speed = turn = 2 * math.pi / c.duration  # radius 1 m
    expected = _crab_on_the_circle(module, TABLE6, speed, turn)
    assert math.degrees(expected) == pytest.approx(3.2018, abs=1e-4)  # the 3.2 deg
    commanded = study.commanded_trajectory(model, module, c, TABLE6)
    t = np.linspace(0.0, c.duration, 101)
    tangent, crabbed = c.state(t)[0][:, 2], commanded.state(t)[0][:, 2]
    assert np.allclose(tangent - crabbed, expected, atol=1e-12, rtol=0)  # constant
    assert np.allclose(c.state(t)[0][:, :2], commanded.state(t)[0][:, :2], atol=0, rtol=0)
    # the reference twist is achievable: FK(IK(xi_ref)) = xi_ref
    assert study.twist_residual(module, commanded, TABLE6) < 1e-12


def test_the_misaligned_diffdrive_follows_the_circle_within_6mm():
    """0.107 m with the rolling IK (the commands ignore the drift), 4.4 mm (the Euler error of
    the ideal robot, 4.441e-3 m) with the contact inverse at the crab heading."""
    model, module = _model("diffdrive", "contact")
    run = study.run_trajectory(model, module, circle(), 0.01, "euler", TABLE6)
    assert float(run.metrics()["rmse"]) < 6e-3
    assert run.poses[0, 2] == pytest.approx(-math.radians(3.2018), abs=1e-5)  # started at it
    ideal = study.run_trajectory(model_of("diffdrive"), *_model("diffdrive", None)[1:],
                                 circle(), 0.01, "euler")
    assert float(run.metrics()["rmse"]) == pytest.approx(float(ideal.metrics()["rmse"]),
                                                         rel=1e-6)
    rolling = study.run_trajectory(*_model("diffdrive", "contact", "rolling"), circle(), 0.01,
                                   "euler", TABLE6)
    assert float(rolling.metrics()["rmse"]) == pytest.approx(0.1074, abs=1e-4)


def test_on_the_lemniscate_the_quasi_static_crab_angle_varies_with_the_turn():
    """beta*(t) solves n_x s cos b + n_y s sin b + n_omega psi_dot = 0 at each time; its rate
    (implicit differentiation) is the numerical derivative; the residual n_omega beta_dot
    leaves the reference twist achievable within 3e-5 and the run within 7 mm (6.1 mm; the
    rolling IK: 0.52 m)."""
    model, module = _model("diffdrive", "contact")
    lem = study.commanded_trajectory(model, module, lemniscate(), TABLE6)
    t = np.linspace(0.0, lem.duration, 40001)
    qdot = lem.state(t)[1]
    beta = lemniscate().state(t)[0][:, 2] - lem.state(t)[0][:, 2]
    k = _numeric_k(module, TABLE6)
    normal = np.linalg.svd(k)[0][:, 2]  # left null vector: n . K u = 0 for every u
    _, _, dx, dy, ddx, ddy = lemniscate().position(t)
    speed, turn = np.hypot(dx, dy), (dx * ddy - dy * ddx) / (dx**2 + dy**2)
    residual = normal[0] * speed * np.cos(beta) + normal[1] * speed * np.sin(beta) \
        + normal[2] * turn
    assert np.max(np.abs(residual)) < 1e-12
    assert np.ptp(beta) > math.radians(0.5)  # it varies along the path (0.8 deg)
    rate = lemniscate().state(t)[1][:, 2] - qdot[:, 2]
    assert np.allclose(rate[1:-1], np.gradient(beta, t)[1:-1], atol=1e-6, rtol=0)
    assert study.twist_residual(module, lem, TABLE6) < 3e-5
    run = study.run_trajectory(model, module, lemniscate(), 0.01, "euler", TABLE6)
    assert float(run.metrics()["rmse"]) < 7e-3


def test_the_crab_angle_of_the_ideal_plane_is_zero_and_a_too_tight_turn_is_refused():
    beta, rate = crab_angle((0.0, -1.0, 0.0), 1.0, 2.0, 0.3, 0.4)
    assert beta == 0.0 and rate == 0.0
    beta, _ = crab_angle((math.sin(0.1), -math.cos(0.1), 0.0), 1.0, 5.0)  # a constant crab
    assert beta == pytest.approx(0.1, abs=1e-15)
    with pytest.raises(ValueError, match="turns too tightly for its speed"):
        crab_angle((0.0, -0.6, 0.8), 0.1, 1.0)


def _skid4():
    return model_of("skid4")


def test_skid4_contact_inverse_gives_mandows_track_factor_and_fk_of_ik_is_the_twist(numpy_of):
    """v_R - v_L = chi T omega, chi = 1 + w L^2 / T^2 (Mandow et al. 2007; w = lateral_weight,
    L the wheelbase, T the track), each side's wheels at the side's speed."""
    module = numpy_of("skid4")
    p = module.DEFAULT_PARAMS
    chi = 1 + p["lateral_weight"] * p["L"] ** 2 / p["T"] ** 2
    assert chi == pytest.approx(1.851, abs=1e-3)
    rng = np.random.default_rng(7)
    twists = np.column_stack([rng.uniform(-1, 1, 50), np.zeros(50), rng.uniform(-2, 2, 50)])
    u = module.ik_local(twists)
    fl, rl, fr, rr = u.T
    assert np.allclose(fl, rl, rtol=0, atol=1e-12) and np.allclose(fr, rr, rtol=0, atol=1e-12)
    assert np.allclose(fr - fl, chi * p["T"] * twists[:, 2], rtol=0, atol=1e-12)
    assert np.allclose((fr + fl) / 2, twists[:, 0], rtol=0, atol=1e-12)
    assert np.allclose(module.fk_local(u), twists, rtol=0, atol=1e-12)


def test_skid4_follows_the_circle_within_a_centimetre(numpy_of):
    """2.25 m with the rolling IK; 4.4 mm (Euler) with the contact inverse, heading along
    the tangent (its plane of twists is the ideal vy = 0: no crab)."""
    model, module = _skid4(), numpy_of("skid4")
    assert model.inverse.kind == "contact" and study.twist_normal(model, module, None) is None
    run = study.run_trajectory(model, module, circle(), 0.01, "euler")
    assert float(run.metrics()["rmse"]) < 0.01
    rolling = study.run_trajectory(*_model("skid4", None, "rolling"), circle(), 0.01, "euler")
    assert float(rolling.metrics()["rmse"]) == pytest.approx(2.25, abs=0.01)


@pytest.mark.parametrize("name", ["diffdrive", "ackermann", "omni3", "mecanum"])
def test_the_rolling_ik_keeps_todays_commands_and_heading(name, numpy_of):
    """Table 5's runs: the commands of the global IK along the tangent heading, unchanged."""
    model, module = model_of(name), numpy_of(name)
    for trajectory in (circle(), lemniscate()):
        assert study.commanded_trajectory(model, module, trajectory, None) is trajectory
        run = study.run_trajectory(model, module, trajectory, 0.01, "euler")
        q0, _ = trajectory.state(0.0)
        times, poses = integrate(module, q0, lambda t, ref=trajectory: module.ik_global(
            *ref.state(t), None), 0.01, trajectory.duration, "euler", None)
        assert np.array_equal(run.poses, poses) and np.array_equal(run.times, times)


def test_the_aligned_diffdrive_under_the_contact_inverse_keeps_the_tangent_heading():
    """The ideal plane vy = 0 gives beta = 0: the same reference, the same run as the rolling
    IK up to the inverses' rounding."""
    model, module = _model("diffdrive", "contact")
    assert study.commanded_trajectory(model, module, circle(), {}) == circle()
    run = study.run_trajectory(model, module, circle(), 0.01, "euler")
    ideal = study.run_trajectory(model_of("diffdrive"), _model("diffdrive", None)[1],
                                 circle(), 0.01, "euler")
    assert np.allclose(run.poses, ideal.poses, rtol=0, atol=1e-12)


def test_the_ik_choice_is_refused_where_the_contact_inverse_cannot_be_derived():
    robot = load_robot("diffdrive")
    with pytest.raises(SymkinError, match="--ik contact inverts the contact model"):
        study.model_robot(robot, None, "contact")
    with pytest.raises(SymkinError, match="derived for one or two steering inputs and two "
                       r"driven wheels or more \(this robot: 4, 4\)"):
        study.model_robot(load_robot("swerve4"), "contact", "contact")
    assert study.model_robot(robot, "contact").inverse.value == "contact"
    assert study.model_robot(robot, "contact", "rolling").inverse.value == "rolling"
    # a steered robot: the contact inverse chooses the steering (one input, two driven wheels)
    assert study.model_robot(load_robot("car4"), "contact").inverse.value == "contact"
    assert study.model_robot(load_robot("car4"), "contact", "rolling").inverse.value == "rolling"
    assert study.model_robot(load_robot("swerve4"), "contact").inverse.value == "rolling"
    assert study.model_robot(load_robot("skid4"), None, "rolling").inverse.value == "rolling"


def test_a_parallel_yaw_crabs_by_its_yaw_angle_on_any_path():
    """Both wheels turned by +2 deg: the contact model's twists satisfy vy = tan(2 deg) vx with
    no omega term (n_omega = 0), so the crab angle is the yaw itself, constant, whatever the
    turn, and the lemniscate is then exactly achievable too."""
    model, module = _model("diffdrive", "contact")
    yaw = {"delta_left": math.radians(2.0), "delta_right": math.radians(2.0)}
    normal = study.twist_normal(model, module, yaw)
    assert abs(normal[2]) < 1e-12
    for trajectory in (circle(), lemniscate()):
        commanded = study.commanded_trajectory(model, module, trajectory, yaw)
        t = np.linspace(0.0, trajectory.duration, 501)
        beta = trajectory.state(t)[0][:, 2] - commanded.state(t)[0][:, 2]
        assert np.allclose(beta, math.radians(2.0), rtol=0, atol=1e-12)
        assert study.twist_residual(module, commanded, yaw) < 1e-12
        run = study.run_trajectory(model, module, trajectory, 0.01, "euler", yaw)
        aligned = study.run_trajectory(model, module, trajectory, 0.01, "euler")
        assert float(run.metrics()["rmse"]) == pytest.approx(float(aligned.metrics()["rmse"]),
                                                             rel=1e-6)


def _kart_crab(speed: float, turn: float) -> float:
    """The kart's least crab angle, independently: for 20001 steerings within +-30 deg the
    normal of the plane of K(sigma) (the cross product of hand_K's columns) and the root
    nearest 0 of n . (s cos b, s sin b, psi_dot) = 0 in closed form, the least |b|."""
    from tests.derivation.test_steered_inverse import LIMIT, hand_K

    best = math.inf
    for sigma in np.linspace(-LIMIT, LIMIT, 20001):
        k = hand_K(sigma)
        n = np.cross(k[:, 0], k[:, 1])
        c = -n[2] * turn / (math.hypot(n[0], n[1]) * speed)
        if abs(c) > 1:
            continue
        phi, gap = math.atan2(n[1], n[0]), math.acos(c)
        for root in (phi + gap, phi - gap):
            root = math.atan2(math.sin(root), math.cos(root))
            best = root if abs(root) < abs(best) else best
    return best


def test_a_steered_contact_robot_follows_the_circle_at_its_crab_heading():
    """The kart (parallel steering) cannot turn without crabbing: of the planes its steerings
    choose from, the heading nearest the tangent is the least crab angle (an independent
    search over the hand-derived K), constant on the circle, where the reference twist is
    then achievable and the circle followed to the Euler error of an aligned robot; no
    fixed plane (twist_normal) and no steering-limit warning from building the planes."""
    import warnings

    from tests.conftest import ROOT

    model = derive(load_robot(ROOT / "tests" / "corpus" / "good" / "kart.toml"))
    assert model.inverse.kind == "contact" and model.steers
    module = numpy_module(model)
    reference = circle()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert study.twist_normal(model, module, {}) is None
        commanded = study.commanded_trajectory(model, module, reference, {})
    t = np.linspace(0.0, reference.duration, 101)
    beta = reference.state(t)[0][:, 2] - commanded.state(t)[0][:, 2]
    speed, turn = 2 * math.pi / reference.duration, 2 * math.pi / reference.duration
    assert np.allclose(beta, _kart_crab(speed, turn), rtol=0, atol=1e-4)
    assert abs(beta[0]) > math.radians(5)  # a real crab: about 8 deg
    assert study.twist_residual(module, commanded, {}) < 1e-12
    run = study.run_trajectory(model, module, reference, 0.01, "euler", {})
    tangent = study.run_trajectory(model, module, reference.crabbing(np.array([0, -1.0, 0])),
                                   0.01, "euler", {})
    assert float(run.metrics()["rmse"]) < 0.005 < 0.3 < float(tangent.metrics()["rmse"])


def test_exact_ackermann_under_the_contact_model_keeps_the_tangent_heading():
    """car4's steering achieves the tangent twist of any turn within its limit: no crab."""
    model, module = _model("car4", "contact")
    assert model.inverse.kind == "contact"
    commanded = study.commanded_trajectory(model, module, circle(radius=3.0), None)
    t = np.linspace(0.0, 10.0, 51)
    assert np.allclose(commanded.state(t)[0], circle(radius=3.0).state(t)[0], atol=1e-15)
    assert study.twist_residual(module, commanded, None) < 1e-12
