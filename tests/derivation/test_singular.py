"""Steering limits at a pole of the forward kinematics (issue 22, point 2): an Ackermann
bicycle's yaw rate v tan(steer) / W has none at 90 deg, where tan(pi/2) is a finite 1.6e16 in
double. A limit that reaches a pole, or a missing limit where the model has one, is refused in
one line naming the field; a removable singularity (the tricycle's driven steered wheel) and a
swerve module are not singular and stay accepted; at the angles left, every target computes
the closed form."""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest
import sympy as sp

from symkin import SymkinError, derive, load_robot
from symkin.cli import main
from symkin.derivation.singular import require_regular_steering, steering_poles
from symkin.derivation.staged import Staged
from symkin.description import preset_path
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import render_targets
from tests.conftest import require_module, require_tool

LIMIT = 'steer_limit = "40deg"'


def variant(tmp_path, preset: str, old: str | None, new: str = "", name: str = "variant"):
    text = preset_path(preset).read_text()
    if old is not None:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


WHY = ("the forward kinematics is singular at {at} deg (the body twist the wheel speeds give "
       "grows without bound as the angle nears it: in floating point a huge finite number "
       "there, which no check in the generated code can tell from a result)")


@pytest.mark.parametrize(("preset", "old", "new", "message"), [
    ("ackermann", LIMIT, 'steer_limit = "90deg"',
     "wheels[2] (front).steer_limit: 90 deg: {why}; the limit must be below 90 deg"),
    ("ackermann", LIMIT, 'steer_limit = "120deg"',
     "wheels[2] (front).steer_limit: 120 deg: {why}; the limit must be below 90 deg"),
    ("ackermann", LIMIT + "\n", "",
     "wheels[2] (front).steer_limit: missing: {why}; declare a limit below 90 deg"),
    ("car4", 'limit = "35deg"', 'limit = "90deg"',
     "steering.steer.limit: 90 deg: {why}; the limit must be below 90 deg"),
])
def test_a_limit_at_a_pole_is_refused_in_one_line_and_nothing_is_written(
        tmp_path, capsys, preset, old, new, message):
    path = variant(tmp_path, preset, old, new)
    out = tmp_path / "out"
    assert main(["derive", str(path), "--emit", "all", "--out", str(out), "-q"]) == 2
    captured = capsys.readouterr()
    expected = message.format(why=WHY.format(at="+-90"))
    assert (captured.out, captured.err) == ("", f"symkin: error: {path}: {expected}\n")
    assert not out.exists()


def test_the_pole_is_the_derived_models_not_a_presets(tmp_path, capsys):
    """A front wheel misaligned by 5 deg reaches its pole at 85 deg (and -95, outside the
    limit): an 88 deg limit is refused there, an 84 deg one accepted."""
    misaligned = LIMIT.replace("40deg", "88deg") + '\ndelta = "5deg"'
    path = variant(tmp_path, "ackermann", LIMIT, misaligned)
    assert main(["derive", str(path), "--emit", "c", "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err == (f"symkin: error: {path}: wheels[2] (front).steer_limit: 88 deg: "
                   f"{WHY.format(at='85')}; the limit must be below 85 deg\n")
    robot = load_robot(variant(tmp_path, "ackermann", LIMIT, misaligned.replace("88", "84")))
    model = derive(robot)  # accepted
    unlimited = load_robot(variant(tmp_path, "ackermann", LIMIT, 'delta = "5deg"', "free"))
    (poles,) = steering_poles(unlimited, model.jsharp).values()
    assert poles == pytest.approx([math.radians(85), math.radians(-95)], abs=1e-12)


@pytest.mark.parametrize(("preset", "old", "new"), [
    ("ackermann", LIMIT, 'steer_limit = "89.9deg"'),
    ("tricycle", 'steer_limit = "80deg"', 'steer_limit = "90deg"'),  # cos(s) tan(s): removable
    ("tricycle", 'steer_limit = "80deg"\n', ""),
    ("swerve4", 'driven = true\n', 'driven = true\nsteer_limit = "90deg"\n'),
])
def test_angles_without_a_pole_stay_accepted(tmp_path, preset, old, new):
    robot = load_robot(variant(tmp_path, preset, old, new))
    assert steering_poles(robot, derive(robot).jsharp) == {}


def test_the_poles_of_an_unlimited_bicycle_are_plus_minus_90_deg(tmp_path):
    """steering_poles on the preset's J# (which its limit does not change) without the
    limit: both poles, the positive first; require_regular_steering names the missing limit."""
    model = derive(load_robot("ackermann"))
    robot = load_robot(variant(tmp_path, "ackermann", LIMIT + "\n", ""))
    (poles,) = steering_poles(robot, model.jsharp).values()
    assert poles == pytest.approx([math.pi / 2, -math.pi / 2], abs=1e-12)
    with pytest.raises(SymkinError, match=r"wheels\[2\] \(front\)\.steer_limit: missing: "):
        require_regular_steering(robot, model.jsharp)


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """The C library (double), NumPy and CasADi modules of an Ackermann car limited to 89 deg
    and of the tricycle limited to 90 deg."""
    require_tool("gcc")
    from tests.targets.c_harness import CLibrary

    out = {}
    for preset, old, new in (("ackermann", LIMIT, 'steer_limit = "89deg"'),
                             ("tricycle", 'steer_limit = "80deg"', 'steer_limit = "90deg"')):
        folder = tmp_path_factory.mktemp(preset)
        model = derive(load_robot(variant(folder, preset, old, new, preset)))
        paths = {p.name: p for p in write_files(folder, render_targets(model, ["numpy",
                                                                              "casadi"]))}
        out[preset] = (CLibrary(model, folder / "c"), load_module(paths[f"{preset}_numpy.py"]),
                       paths[f"{preset}_casadi.py"])
    return out


def _fk_local_everywhere(generated, preset, u):
    """fk_local(u) from C (status, value), NumPy (value, warnings) and CasADi (value)."""
    lib, numpy_module, casadi_path = generated[preset]
    c = lib.call("fk_local", np.array(u))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        numpy_value = np.asarray(numpy_module.fk_local(np.array(u)))
    require_module("casadi")
    casadi_value = np.array(load_module(casadi_path).fk_local(u)).ravel()
    return c, (numpy_value, [w.category.__name__ for w in caught]), casadi_value


def test_at_the_largest_accepted_angle_every_target_gives_the_closed_form(generated):
    """Ackermann at 89 deg: omega = v tan(89 deg) / W = 95.49 rad/s for v = 1 m/s, W = 0.6 m."""
    angle = math.radians(89)
    expected = [1.0, 0.0, math.tan(angle) / 0.6]
    (status, c), (numpy_value, caught), casadi_value = _fk_local_everywhere(
        generated, "ackermann", [1.0, 1.0, angle])
    assert status == 0 and caught == []
    for value in (c, numpy_value, casadi_value):
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)
    # 90 deg, the pole: beyond the limit, refused by C and flagged by NumPy
    (status, _), (_, caught), _ = _fk_local_everywhere(generated, "ackermann",
                                                       [1.0, 1.0, math.pi / 2])
    assert status == generated["ackermann"][0].ERR_STEER_LIMIT
    assert caught == ["SteeringLimitWarning"]


def test_a_removable_singularity_at_90_deg_is_exact_in_every_target(generated):
    """Tricycle (driven front wheel at x = W = 0.5 m) at exactly 90 deg: vx = v cos(90 deg)
    = 0, omega = v sin(90 deg) / W = 2 rad/s for v = 1 m/s; J# holds cos(s) tan(s)."""
    (status, c), (numpy_value, caught), casadi_value = _fk_local_everywhere(
        generated, "tricycle", [1.0, math.pi / 2])
    assert status == 0 and caught == []
    for value in (c, numpy_value, casadi_value):
        assert value == pytest.approx([0.0, 0.0, 2.0], abs=1e-12)


@pytest.mark.parametrize(("entry", "poles"), [
    (lambda s: sp.tan(s), [math.pi / 2, -math.pi / 2]),
    (lambda s: 1 / sp.cos(s) ** 2, [math.pi / 2, -math.pi / 2]),
    # a divisor that touches 0 without a sign change, between grid points
    (lambda s: 1 / (1 - sp.cos(s - sp.Rational(30001, 100000))), [0.30001]),
    (lambda s: 1 / (s - sp.Rational(30001, 100000)), [0.30001]),  # between grid points
    (lambda s: 1 / (sp.sin(s) - sp.Rational(1, 2)) ** 2, [math.pi / 6, 5 * math.pi / 6]),
    (lambda s: sp.sin(s) / s, []),  # removable
    (lambda s: sp.cos(s) * sp.tan(s), []),  # removable
    (lambda s: 1 / (2 + sp.cos(s)), []),  # a divisor without a zero
])
def test_poles_of_a_given_j_sharp(tmp_path, entry, poles):
    """steering_poles on a J# given in closed form (the unlimited bicycle's steering input,
    +-180 deg): every pole, removable singularities left out."""
    robot = load_robot(variant(tmp_path, "ackermann", LIMIT + "\n", ""))
    (s,) = robot.steer_inputs
    found = steering_poles(robot, Staged.of(sp.Matrix([[entry(s), 1]])))
    assert sorted(found.get(s, [])) == pytest.approx(sorted(poles), abs=1e-12)


# -- the search's fallbacks, directly (the robot fuzz reached them only with its long run) ----

def test_a_divisor_double_cannot_evaluate_is_evaluated_in_mpmath():
    """The grid evaluates the divisors in double; a square root of a negative (ValueError) or a
    division by zero (ZeroDivisionError) sends the whole point to mpmath, where what is not
    real is NaN and the rest keep their values."""
    from symkin.derivation.singular import _floats

    s = sp.Symbol("s", real=True)
    exprs = [sp.sqrt(s), 1 / s, sp.cos(s)]
    fast = sp.lambdify(s, exprs, "math")
    below = _floats(exprs, s, -1.0, fast)
    assert math.isnan(below[0]) and below[1:] == [-1.0, pytest.approx(math.cos(1.0), abs=1e-15)]
    at_zero = _floats(exprs, s, 0.0, fast)
    assert at_zero[0] == 0.0 and math.isnan(at_zero[1]) and at_zero[2] == 1.0
    assert _floats(exprs, s, 4.0, fast) == [2.0, 0.25, pytest.approx(math.cos(4.0), abs=1e-15)]


def test_a_bracket_with_a_zero_at_an_end_returns_that_end():
    from symkin.derivation.singular import _bisect

    assert _bisect(lambda x: x, 0, 1) == 0
    assert _bisect(lambda x: x - 1, 0, 1) == 1
    assert _bisect(lambda x: x * x + 1, -1, 1) is None  # no sign change: no zero claimed
    with mpmath.workdps(30):  # as the search runs it
        root = _bisect(lambda x: x * x - 2, 0, 2)
        assert abs(root - mpmath.sqrt(2)) < mpmath.mpf(10) ** -25
