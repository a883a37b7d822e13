"""The inverse of the contact model (issue 23, point 1), against independent references:
numpy.linalg.pinv and lstsq of the numeric contact FK matrix K, Mandow et al.'s (2007)
effective-track coefficient chi computed by hand, and the rolling IK it replaces."""

from __future__ import annotations

import math
import tomllib
import warnings

import numpy as np
import pytest

from symkin.derivation.model import derive
from symkin.description.loader import load_robot, parse_robot, preset_path
from symkin.printing.functions import function_specs
from symkin.runtime import casadi_module, numpy_module
from symkin.targets.c.runner import CRunner
from tests.conftest import require_tool

# a differential drive whose wheels are yawed by delta_left = +5 deg, delta_right = +2 deg
# (Table 6's case), under the contact model, with a castor that has no constraint row
MISALIGNED = """
[robot]
name = "yawed"
forward = "contact"
{inverse}
[parameters.r]
value = 0.1
unit = "m"
[parameters.L]
value = 0.4
unit = "m"
[[wheels]]
name = "left"
type = "fixed"
alpha = "pi/2"
l = "L/2"
beta = 0
radius = "r"
driven = true
delta = "5deg"
[[wheels]]
name = "right"
type = "fixed"
alpha = "-pi/2"
l = "L/2"
beta = "pi"
radius = "r"
driven = true
delta = "2deg"
"""

# a skid-steer whose wheels all roll at 30 deg to the body x axis: its K has rank 2 and
# produces vx and vy together (no twist component is structurally zero)
SLANTED = """
[robot]
name = "slanted"
forward = "contact"
[parameters.w]
value = 0.3
unit = "m"
{wheels}
"""


def _robot(text: str, name: str = "test.toml"):
    return parse_robot(tomllib.loads(text), name)


def _robot_file(tmp_path, text: str):
    """The robot of ``text`` loaded from a file (generated code names its source file)."""
    path = tmp_path / "yawed.toml"
    path.write_text(text)
    return load_robot(path)


def _values(model, overrides=None, misaligned=True):
    values = {k: float(v) for k, v in model.robot.nominal(misaligned=misaligned).items()}
    for name, v in (overrides or {}).items():
        values[model.robot.parameter(name).symbol] = v
    return values


def _K(model, values) -> np.ndarray:
    return np.array(model.jsharp.evaluate(values, 30).tolist(), dtype=float)


def _ik(model, values, twist) -> np.ndarray:
    return np.array(model.ik.evaluate({**values, **dict(zip(model.twist, twist))}, 30)
                    .tolist(), dtype=float).ravel()


SKID4_POINTS = [{}, {"L": 0.6, "T": 0.5}, {"lateral_weight": 2.5}, {"r": 0.1, "L": 0.3}]


@pytest.mark.parametrize("overrides", SKID4_POINTS)
def test_skid4_ik_is_the_pseudo_inverse_and_turns_with_mandows_effective_track(overrides):
    model = derive(load_robot("skid4"))
    assert (model.inverse.kind, model.inverse.rank) == ("contact", 2)
    values = _values(model, overrides)
    K = _K(model, values)
    p = {s.name: v for s, v in values.items()}
    L, T, w = p["L"], p["T"], p["lateral_weight"]
    # Mandow et al.: chi = n (sum y^2 + w sum x^2) / (2 Y^2), n wheels a side, Y = sum of the
    # left wheels' y; here n = 2, y = +-T/2, x = +-L/2, Y = T
    chi = 2 * (4 * (T / 2) ** 2 + w * 4 * (L / 2) ** 2) / (2 * T ** 2)
    for twist in ([0.4, 0.0, 0.7], [-0.2, 0.0, 0.3], [0.0, 0.0, -1.1]):
        u = _ik(model, values, twist)
        np.testing.assert_allclose(u, np.linalg.pinv(K) @ twist, atol=1e-12)
        np.testing.assert_allclose(K @ u, twist, atol=1e-12)  # admissible: FK(IK) = xi
        left, right = u[:2], u[2:]  # fl, rl | fr, rr
        assert left[0] == pytest.approx(left[1], abs=1e-12)
        assert right[0] == pytest.approx(right[1], abs=1e-12)
        assert right[0] - left[0] == pytest.approx(chi * T * twist[2], abs=1e-12)
        assert (right[0] + left[0]) / 2 == pytest.approx(twist[0], abs=1e-12)
    assert chi == pytest.approx(1 + w * L ** 2 / T ** 2)


def test_misaligned_skid4_keeps_vx_and_omega_and_crabs():
    """Under a misalignment K has rank 3, but the IK stays the structural one: the requested
    vx and omega exactly, at wheel speeds near the nominal ones (no huge sideways effort)."""
    model = derive(load_robot("skid4"))
    values = _values(model, {"delta_front_left": math.radians(3),
                             "delta_rear_right": math.radians(-2)})
    twist = np.array([0.5, 0.0, 0.4])
    u = _ik(model, values, twist)
    achieved = _K(model, values) @ u
    assert achieved[[0, 2]] == pytest.approx(twist[[0, 2]], abs=1e-12)
    assert np.max(np.abs(u - _ik(model, _values(model), twist))) < 0.05


def test_misaligned_differential_drive_inverse_is_the_pseudo_inverse():
    model = derive(_robot(MISALIGNED.format(inverse="")))
    assert (model.inverse.kind, model.inverse.rank) == ("contact", 2)
    rng = np.random.default_rng(3)
    for delta_l, delta_r in ((5, 2), (-4, 7)):
        values = _values(model, {"delta_left": math.radians(delta_l),
                                 "delta_right": math.radians(delta_r)})
        K = _K(model, values)
        for u in rng.uniform(-1, 1, (3, 2)):
            twist = K @ u  # achievable: the robot drives it, crabbing sideways
            assert abs(twist[1]) > 1e-4
            got = _ik(model, values, twist)
            np.testing.assert_allclose(got, u, atol=1e-12)
            np.testing.assert_allclose(got, np.linalg.pinv(K) @ twist, atol=1e-12)


def test_a_skid_steer_whose_range_is_no_coordinate_plane_uses_the_factorisation():
    wheels = "".join(
        f'[[wheels]]\nname = "{n}"\ntype = "fixed"\nx = "{x}"\ny = "{y}"\n'
        f'beta = "pi/6 - atan2({y}, {x}) + pi/2"\nradius = 0.1\ndriven = true\n'
        for n, x, y in (("a", "w", "w"), ("b", "-w", "w"), ("c", "w", "-w"),
                        ("d", "-w", "-w")))
    model = derive(_robot(SLANTED.format(wheels=wheels)))
    assert model.inverse.rank == 2 and "F C" in model.inverse.rule
    values = _values(model, {"lateral_weight": 1.7})
    K = _K(model, values)
    for twist in ([0.3, -0.2, 0.5], [1.0, 0.0, 0.0]):
        np.testing.assert_allclose(_ik(model, values, twist), np.linalg.pinv(K) @ twist,
                                   atol=1e-12)


def test_inverse_rolling_keeps_todays_ik():
    text = preset_path("skid4").read_text().replace('forward = "contact"',
                                                    'forward = "contact"\ninverse = "rolling"')
    rolling = derive(_robot(text))
    assert rolling.inverse.kind == "rolling"
    values = _values(rolling)
    twist = [0.4, 0.1, 0.7]
    J = np.array([[float(e.xreplace(values)) for e in row] for row in rolling.J.tolist()])
    np.testing.assert_allclose(_ik(rolling, values, twist), J @ twist, atol=1e-12)
    assert rolling.ik.value.shape == (4, 1)


def _c_runners(model, tmp_path):
    require_tool("gcc")  # skips without it on a user's machine, fails when CI=true
    return [CRunner(model, tmp_path / precision, precision) for precision in ("double",
                                                                               "float")]


def test_unachievable_twist_is_reported_in_every_target(tmp_path):
    """The nearest achievable twist (numpy.linalg.lstsq) and the report: NumPy and CasADi
    warn, C returns ERR_UNACHIEVABLE with the outputs written; an achievable one is not."""
    model = derive(_robot_file(tmp_path, MISALIGNED.format(inverse="")))
    values = _values(model)
    K = _K(model, values)
    asked = np.array([0.5, 0.2, 0.3])  # vy far off the crab the robot drives
    least, *_ = np.linalg.lstsq(K, asked, rcond=None)
    achievable = K @ np.array([0.3, 0.6])
    numpy_mod, casadi_mod = numpy_module(model), casadi_module(model)
    for twist, expected, reported in ((asked, least, True),
                                      (achievable, np.array([0.3, 0.6]), False)):
        for call in (lambda t: numpy_mod.ik_local(t),
                     lambda t: numpy_mod.ik_local(t, numpy_mod.prepare()),
                     lambda t: casadi_mod.ik_local(t),
                     lambda t: casadi_mod.ik_local_prepared(
                         t, casadi_mod.prepare(casadi_mod.params_vector()))):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                u = np.array(call(twist), dtype=float).ravel()
            np.testing.assert_allclose(u, expected, atol=1e-12)
            names = [w.category.__name__ for w in caught]
            assert names == (["TwistNotAchievableWarning"] if reported else []), names
        spec = next(s for s in function_specs(model) if s.name == "ik_local")
        for runner in _c_runners(model, tmp_path):
            single = runner.name == "c-float"
            for prepared in (False, True):
                status, u = runner.call(spec, [twist], None, prepared=prepared)
                assert status == (CRunner.ERR_UNACHIEVABLE if reported else CRunner.OK)
                np.testing.assert_allclose(u, expected, atol=1e-5 if single else 1e-12)
    assert (K @ least)[0] != pytest.approx(asked[0])  # the least-squares twist, not the asked


def test_fk_of_ik_is_the_twist_through_every_target(tmp_path):
    model = derive(load_robot("skid4"))
    numpy_mod, casadi_mod = numpy_module(model), casadi_module(model)
    specs = {s.name: s for s in function_specs(model)}
    runners = _c_runners(model, tmp_path)
    for twist in ([0.4, 0.0, 0.7], [-0.3, 0.0, -0.2]):
        np.testing.assert_allclose(numpy_mod.fk_local(numpy_mod.ik_local(twist)), twist,
                                   atol=1e-12)
        back = casadi_mod.fk_local(casadi_mod.ik_local(twist))
        np.testing.assert_allclose(np.array(back, dtype=float).ravel(), twist, atol=1e-12)
        for runner in runners:
            single = runner.name == "c-float"
            for prepared in (False, True):
                status, u = runner.call(specs["ik_local"], [twist], None, prepared=prepared)
                assert status == CRunner.OK
                status, got = runner.call(specs["fk_local"], [u], None, prepared=prepared)
                np.testing.assert_allclose(got, twist, atol=1e-5 if single else 1e-12)
