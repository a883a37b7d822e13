"""The contact inverse of a robot with steering inputs (issue 23, point 5): the kart of
docs/guide/describing.md (parallel steering, rear wheels fixed and driven), against a
brute-force reference written here: the contact FK matrix K(sigma) built by hand from the
wheel geometry, a dense grid over the steering refined by golden-section search, and
numpy.linalg.lstsq for the wheel speeds at each steering."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from symkin.derivation.model import derive
from symkin.derivation.steered_inverse import STEPS
from symkin.description.loader import load_robot, preset_path
from symkin.printing.functions import function_specs
from symkin.runtime import casadi_module, numpy_module
from symkin.targets import render_targets
from symkin.targets.c.runner import CRunner, find_c_compiler

KART = Path(__file__).parents[1] / "corpus" / "good" / "kart.toml"
W, T, LIMIT, WEIGHT = 0.9, 0.7, math.radians(30), 1.0  # as kart.toml declares


@pytest.fixture(scope="module")
def kart():
    model = derive(load_robot(KART))
    return model, numpy_module(model)


def hand_K2(left: float, right: float) -> np.ndarray:
    """K = (A^T A + w B^T B)^-1 A^T (3 x 2) from the geometry: a wheel at (x, y) rolling
    along the angle psi has the rolling row [cos psi, sin psi, x sin psi - y cos psi] and the
    sliding row [-sin psi, cos psi, x cos psi + y sin psi]; rear wheels at psi = 0, the front
    wheels at psi = left, right."""
    def rows(x, y, psi):
        c, s = math.cos(psi), math.sin(psi)
        return [c, s, x * s - y * c], [-s, c, x * c + y * s]
    (a_l, b_l), (a_r, b_r) = rows(0, T / 2, 0), rows(0, -T / 2, 0)
    (_, b_fl), (_, b_fr) = rows(W, T / 2, left), rows(W, -T / 2, right)
    A, B = np.array([a_l, a_r]), np.array([b_l, b_r, b_fl, b_fr])
    return np.linalg.solve(A.T @ A + WEIGHT * B.T @ B, A.T)


def hand_K(sigma: float) -> np.ndarray:
    """The kart's K: both front wheels at sigma (parallel steering)."""
    return hand_K2(sigma, sigma)


def _residual(sigma: float, twist: np.ndarray) -> float:
    K = hand_K(sigma)
    u, *_ = np.linalg.lstsq(K, twist, rcond=None)
    return float(np.sum((K @ u - twist) ** 2))


def brute_force(twist: np.ndarray) -> tuple[float, float]:
    """(sigma*, r*): a 4001-point grid over [-limit, limit], then golden-section search on
    the bracket around its best point."""
    grid = np.linspace(-LIMIT, LIMIT, 4001)
    values = [_residual(s, twist) for s in grid]
    i = int(np.argmin(values))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    ratio = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        if _residual(a, twist) <= _residual(b, twist):
            hi = b
        else:
            lo = a
    best = (lo + hi) / 2
    return (best, _residual(best, twist)) if _residual(best, twist) <= values[i] \
        else (float(grid[i]), values[i])


def _achievable(rng, count):
    out = []
    for _ in range(count):
        sigma, u = rng.uniform(-LIMIT, LIMIT), rng.uniform(-1, 1, 2)
        out.append(hand_K(sigma) @ u)
    return out


# the first two have their least residual inside the limits (no root there), the others at
# a limit (a spin: at either)
NOT_ACHIEVABLE = [np.array(t) for t in ([0.16, -0.4, 0.34], [-0.52, 0.75, -0.88],
                                        [0.0, 0.0, 1.0], [0.5, 0.3, 0.2], [0.2, -0.4, 0.1],
                                        [1.0, 0.0, 1.5], [0.0, 0.5, 0.0])]


def test_the_hand_contact_matrix_is_the_kart_fk(kart):
    model, mod = kart
    for sigma in (-0.4, 0.0, 0.3):
        np.testing.assert_allclose(mod.jacobian_fk(steering=[sigma]), hand_K(sigma),
                                   atol=1e-13)
    assert (model.inverse.kind, model.inverse.rank) == ("contact", 2)


def test_the_steered_contact_inverse_is_the_default_of_a_contact_robot(tmp_path):
    """Without ``inverse``, a steered contact robot gets the contact inverse (the forward
    model's kind), the same IK as asked for; ``inverse = "rolling"`` keeps the rolling one;
    four steering inputs (not derived) default to the rolling one."""
    text = KART.read_text(encoding="utf-8")
    for rule, expected in (("", "contact"), ('inverse = "rolling"', "rolling")):
        path = tmp_path / "kart.toml"
        path.write_text(text.replace('inverse = "contact"', rule), encoding="utf-8")
        assert derive(load_robot(path)).inverse.kind == expected
    swerve = load_robot("swerve4")
    path = tmp_path / "swerve.toml"
    path.write_text(preset_path("swerve4").read_text(encoding="utf-8").replace(
        "[robot]\n", '[robot]\nforward = "contact"\n', 1), encoding="utf-8")
    contact = load_robot(path)
    assert (swerve.inverse.value, contact.forward.value, contact.inverse.value) == (
        "rolling", "contact", "rolling")


def test_achievable_twists_are_driven_exactly(kart):
    _, mod = kart
    for twist in _achievable(np.random.default_rng(3), 40):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            u = mod.ik_local(twist)
        np.testing.assert_allclose(hand_K(u[2]) @ u[:2], twist, atol=1e-9)
        np.testing.assert_allclose(mod.fk_local(u), twist, atol=1e-9)
        assert abs(u[2]) <= LIMIT
        # the least-norm (here: the only) wheel speeds at that steering
        np.testing.assert_allclose(u[:2], np.linalg.lstsq(hand_K(u[2]), twist, rcond=None)[0],
                                   atol=1e-9)


def test_the_nearest_achievable_twist_is_the_brute_force_minimum(kart):
    _, mod = kart
    for twist in NOT_ACHIEVABLE:
        sigma, r = brute_force(twist)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            u = mod.ik_local(twist)
        assert [w.category.__name__ for w in caught] == ["TwistNotAchievableWarning"]
        got = float(np.sum((mod.fk_local(u) - twist) ** 2))
        assert got == pytest.approx(r, rel=1e-9, abs=1e-15)
        tie = abs(_residual(-sigma, twist) - r) < 1e-12  # a spin: +-sigma alike
        assert u[2] == pytest.approx(sigma, abs=1e-6) or (tie and u[2] == pytest.approx(
            -sigma, abs=1e-6))
        np.testing.assert_allclose(u[:2], np.linalg.lstsq(hand_K(u[2]), twist, rcond=None)[0],
                                   atol=1e-9)


def test_a_batch_is_the_samples_one_by_one(kart):
    _, mod = kart
    twists = np.array(_achievable(np.random.default_rng(4), 5) + NOT_ACHIEVABLE)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch = mod.ik_local(twists)
        single = np.array([mod.ik_local(t) for t in twists])
    np.testing.assert_allclose(batch, single, atol=1e-15)


def test_every_target_runs_the_steps_as_one_loop(kart):
    """The Newton steps are a loop of STEPS passes in NumPy, CasADi and C (ik_local and
    ik_global, direct and prepared), never unrolled; the reference check evaluates unrolled
    (model.ik: the same steps one after the other)."""
    model, _ = kart
    files = dict(render_targets(model, ["numpy", "casadi", "c"]))
    loops = {"kart_numpy.py": f"for _ in range({STEPS}):",
             "kart_casadi.py": f"for _ in range({STEPS}):",
             "kart.h": f"for (int _pass = 0; _pass < {STEPS}; ++_pass) {{"}
    for name, loop in loops.items():
        assert files[name].count(loop) == 4, name
        assert "_n0_1 " not in files[name] and "_n0 " in files[name]
    assert sum(t.symbol.name.startswith("_n0_") for t in model.ik.terms) == STEPS


def test_c_and_casadi_agree_with_the_reference(kart, tmp_path):
    model, mod = kart
    if find_c_compiler() is None:
        pytest.skip("no C compiler")
    casadi_mod = casadi_module(model)
    spec = next(s for s in function_specs(model) if s.name == "ik_local")
    runners = [CRunner(model, tmp_path / p, p) for p in ("double", "float")]
    twists = _achievable(np.random.default_rng(5), 4) + NOT_ACHIEVABLE[:3]
    for index, twist in enumerate(twists):
        reachable = index < 4
        reference = (None if reachable else brute_force(twist)[0])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            expected = mod.ik_local(twist)
            for u in (np.array(casadi_mod.ik_local(twist), dtype=float).ravel(),
                      np.array(casadi_mod.ik_local_prepared(
                          twist, casadi_mod.prepare(casadi_mod.params_vector())),
                          dtype=float).ravel()):
                np.testing.assert_allclose(u, expected, atol=1e-10)
        if reference is not None:
            assert abs(expected[2]) == pytest.approx(abs(reference), abs=1e-6)
        for runner in runners:
            single = runner.name == "c-float"
            for prepared in (False, True):
                status, u = runner.call(spec, [twist], None, prepared=prepared)
                if reachable:
                    assert status == CRunner.OK or single
                    np.testing.assert_allclose(hand_K(u[2]) @ u[:2], twist,
                                               atol=1e-4 if single else 1e-9)
                else:
                    assert status == CRunner.ERR_UNACHIEVABLE
                np.testing.assert_allclose(u, expected, atol=2e-3 if single else 1e-9)



# ------------------------------------------------ two steering inputs (m = 2)

def _two_inputs() -> str:
    """The kart with each front wheel on its own steering input (s_left, s_right)."""
    text = KART.read_text(encoding="utf-8")
    text = text[:text.index("[steering.steer]")] + text[text.index("[[wheels]]"):]
    text = text.replace('name = "kart"', 'name = "kart2"')
    for side in ("left", "right"):
        text = text.replace(f'name = "front_{side}"\n',
                            f'name = "front_{side}"\nsteer_input = "s_{side}"\n')
    return text.replace('steer_angle = "steer"', 'steer_limit = "30deg"')


def _residual2(sigma, twist) -> float:
    K = hand_K2(*sigma)
    u, *_ = np.linalg.lstsq(K, twist, rcond=None)
    return float(np.sum((K @ u - twist) ** 2))


def _golden(f, lo: float, hi: float) -> float:
    ratio = (math.sqrt(5) - 1) / 2
    for _ in range(60):
        a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        lo, hi = (lo, b) if f(a) <= f(b) else (a, hi)
    return (lo + hi) / 2


def brute_force2(twist: np.ndarray) -> float:
    """The least residual over a 61 x 61 grid of both steering inputs, refined by
    coordinate-wise golden-section search (8 rounds, each on a 4 times narrower bracket)."""
    grid = np.linspace(-LIMIT, LIMIT, 61)
    best, *sigma = min((_residual2((a, b), twist), a, b) for a in grid for b in grid)
    width = grid[1] - grid[0]
    for _ in range(8):
        for axis in (0, 1):
            def along(v, axis=axis):
                return _residual2([v if k == axis else sigma[k] for k in (0, 1)], twist)
            v = _golden(along, max(sigma[axis] - width, -LIMIT), min(sigma[axis] + width, LIMIT))
            if along(v) < best:
                sigma[axis], best = v, along(v)
        width /= 4
    return best


@pytest.fixture(scope="module")
def kart2(tmp_path_factory):
    path = tmp_path_factory.mktemp("kart2") / "kart2.toml"
    path.write_text(_two_inputs(), encoding="utf-8")
    model = derive(load_robot(path))
    return model, numpy_module(model)


def test_two_steering_inputs_drive_achievable_twists_exactly(kart2):
    model, mod = kart2
    assert [s.name for s in model.steers] == ["s_left", "s_right"]
    assert (model.inverse.kind, model.inverse.rank) == ("contact", 2)
    np.testing.assert_allclose(mod.jacobian_fk(steering=[0.2, -0.1]), hand_K2(0.2, -0.1),
                               atol=1e-13)
    rng = np.random.default_rng(6)
    for _ in range(30):
        sigma, u0 = rng.uniform(-LIMIT, LIMIT, 2), rng.uniform(-1, 1, 2)
        twist = hand_K2(*sigma) @ u0
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            u = mod.ik_local(twist)
        assert np.all(np.abs(u[2:]) <= LIMIT)
        np.testing.assert_allclose(hand_K2(*u[2:]) @ u[:2], twist, atol=1e-9)
        np.testing.assert_allclose(
            u[:2], np.linalg.lstsq(hand_K2(*u[2:]), twist, rcond=None)[0], atol=1e-9)


def test_two_steering_inputs_reach_the_brute_force_minimum(kart2, tmp_path):
    model, mod = kart2
    spec = next(s for s in function_specs(model) if s.name == "ik_local")
    runner = CRunner(model, tmp_path / "double", "double") if find_c_compiler() else None
    for twist in NOT_ACHIEVABLE[:5]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            u = mod.ik_local(twist)
        assert [w.category.__name__ for w in caught] == ["TwistNotAchievableWarning"]
        got = float(np.sum((mod.fk_local(u) - twist) ** 2))
        assert got == pytest.approx(brute_force2(twist), rel=1e-7, abs=1e-14)
        if runner is not None:
            for prepared in (False, True):
                status, c_u = runner.call(spec, [twist], None, prepared=prepared)
                assert status == CRunner.ERR_UNACHIEVABLE
                np.testing.assert_allclose(c_u, u, atol=1e-9)
