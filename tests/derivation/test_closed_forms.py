"""The presets reproduce the paper's closed forms exactly at delta = 0."""

import pytest
import sympy as sp

from symkin.derivation import POSE, TWIST
from tests.conftest import model_of

vx, vy, omega = TWIST
theta = POSE[2]


def params(model):
    return {p.name: p.symbol for p in model.robot.parameters}


def zero(model):
    return {d: 0 for d in model.robot.misalignments}


def same(a, b):
    return sp.simplify(sp.Matrix(a) - sp.Matrix(b)) == sp.zeros(*sp.Matrix(a).shape)


def test_diffdrive_eq42():
    m = model_of("diffdrive")
    L = params(m)["L"]
    vl, vr = m.speeds
    assert same(m.nominal("J"), [[1, 0, -L / 2], [1, 0, L / 2]])
    assert same(m.nominal("jsharp"), [[sp.S.Half, sp.S.Half], [0, 0], [-1 / L, 1 / L]])
    f = m.nominal("fk_global")
    assert same(f, [(vl + vr) / 2 * sp.cos(theta), (vl + vr) / 2 * sp.sin(theta), (vr - vl) / L])
    assert m.forward.kind == "constrained"
    assert m.structure.campion_type == (2, 0) and not m.structure.holonomic


def test_diffdrive_misaligned_rolling_rows_match_framework():
    m = model_of("diffdrive")
    L = params(m)["L"]
    dl, dr = m.robot.misalignments
    expected = [[sp.cos(dl), sp.sin(dl), -L / 2 * sp.cos(dl)],
                [sp.cos(dr), sp.sin(dr), L / 2 * sp.cos(dr)]]
    assert same(m.J, expected)


def test_ackermann_eq60_bicycle():
    m = model_of("ackermann")
    p = params(m)
    W = p["W"]
    (steer,) = m.steers
    vl, vr = m.speeds
    assert m.inputs == (vl, vr, steer)
    fk = m.nominal("fk")
    assert same(fk, [(vl + vr) / 2, 0, (vl + vr) * sp.tan(steer) / (2 * W)])
    # the steering angle from the sliding constraint: omega = x_dot tan(delta) / W
    # forward and reverse (folded into (-pi/2, pi/2]: a car reverses, it does not turn round)
    ik = m.nominal("ik")
    for speed in (1.3, -0.7):
        values = {vx: speed, vy: 0, omega: 0.4, W: sp.Rational(3, 5)}
        expected = sp.atan(W * omega / vx).xreplace(values)
        assert abs(float(ik[2].xreplace(values) - expected)) < 1e-15
    assert m.forward.kind == "constrained" and "paper" in m.forward.rule
    assert m.structure.campion_type == (1, 1)


def test_ackermann_least_squares_agrees_with_mean_on_consistent_rear_speeds(tmp_path):
    from symkin import derive, load_robot
    from symkin.description import preset_path

    text = preset_path("ackermann").read_text().replace('forward = "mean"', "")
    path = tmp_path / "ackermann_ls.toml"
    path.write_text(text)
    ls = derive(load_robot(path))
    mean = model_of("ackermann")
    assert ls.forward.rule != mean.forward.rule
    L, W = params(mean)["L"], params(mean)["W"]
    (steer,) = mean.steers
    vl, vr = mean.speeds
    # consistent rear speeds for a turn of the bicycle: v_{L,R} = v (1 -+ L tan(steer) / (2W))
    v = sp.Symbol("v", real=True)
    consistent = {vl: v * (1 - L * sp.tan(steer) / (2 * W)),
                  vr: v * (1 + L * sp.tan(steer) / (2 * W))}
    a = ls.nominal("fk").xreplace(consistent)
    b = mean.nominal("fk").xreplace(consistent)
    assert same(a, b)
    # ...and differ when the rear wheels disagree
    values = {vl: 1.0, vr: 0.2, steer: 0.3, L: 0.4, W: 0.6}
    assert abs(float((ls.nominal("fk")[0] - mean.nominal("fk")[0]).xreplace(values))) > 1e-3


def test_omni3_eq78():
    m = model_of("omni3")
    L = params(m)["L"]
    s3 = sp.sqrt(3)
    assert same(m.nominal("J"), [[0, 1, L], [-s3 / 2, -sp.S.Half, L], [s3 / 2, -sp.S.Half, L]])
    expected = sp.Matrix([[0, -s3, s3], [2, -1, -1], [1 / L, 1 / L, 1 / L]]) / 3
    assert same(m.nominal("jsharp"), expected)
    assert m.forward.kind == "inverse"
    assert m.structure.campion_type == (3, 0) and m.structure.holonomic


def test_mecanum_eq93():
    m = model_of("mecanum")
    p = params(m)
    k = p["L"] + p["W"]
    J = sp.Matrix([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]])
    assert same(m.nominal("J"), J)
    expected = sp.Matrix([[1, 1, 1, 1], [-1, 1, 1, -1], [-1 / k, 1 / k, -1 / k, 1 / k]]) / 4
    assert same(m.nominal("jsharp"), expected)
    assert m.forward.kind == "pseudo-inverse"
    assert m.structure.campion_type == (3, 0)


@pytest.mark.parametrize(("name", "kind", "campion"), [
    ("omni4", "pseudo-inverse", (3, 0)),
    ("swerve4", "stacked", (1, 2)),
    ("tricycle", "constrained", (1, 1)),
])
def test_general_engine_presets(name, kind, campion):
    m = model_of(name)
    assert m.forward.kind == kind
    assert m.structure.campion_type == campion


def test_swerve_forward_is_the_module_least_squares():
    """J# = (B^T B)^-1 J^T with constant B^T B: WPILib's pinv of the 2N x 3 module matrix."""
    m = model_of("swerve4")
    p = params(m)
    L, W = p["L"], p["W"]
    jsharp = m.nominal("jsharp")
    for i, s in enumerate(m.steers):
        sign_x = 1 if i < 2 else -1
        sign_y = 1 if i % 2 == 0 else -1
        x, y = sign_x * L, sign_y * W
        assert sp.simplify(jsharp[0, i] - sp.cos(s) / 4) == 0
        assert sp.simplify(jsharp[1, i] - sp.sin(s) / 4) == 0
        expected = (x * sp.sin(s) - y * sp.cos(s)) / (4 * (L**2 + W**2))
        assert sp.simplify(jsharp[2, i] - expected) == 0


@pytest.mark.parametrize("name", ["diffdrive", "omni3", "mecanum", "omni4"])
def test_inverse_identities_hold_with_misalignment(name):
    """J# J Sigma = Sigma (and J J# = I when J Sigma is square), in 30-digit arithmetic."""
    m = model_of(name)
    values = {p.symbol: sp.Float(p.value, 30) for p in m.robot.parameters
              if p.misalignment_of is None}
    values.update({d: sp.Rational(i + 1, 100) * (-1) ** i
                   for i, d in enumerate(m.robot.misalignments)})
    J = m.J.xreplace(values).evalf(30)
    Js = m.jsharp.evaluate(values)
    sigma = m.sigma
    assert max(abs(e) for e in (Js * J * sigma - sigma)) < 1e-25
    if J.rows == sigma.cols:
        assert max(abs(e) for e in (J * Js - sp.eye(J.rows))) < 1e-25


@pytest.mark.parametrize("name", ["diffdrive", "ackermann", "omni3", "mecanum", "omni4",
                                  "swerve4", "tricycle"])
def test_misaligned_model_reduces_to_nominal_and_keeps_every_delta(name):
    m = model_of(name)
    deltas = set(m.robot.misalignments)
    staged = m.jsharp
    expanded = staged.expanded()
    used = set().union(*(t.expr.free_symbols for t in staged.terms)) | expanded.free_symbols
    driven_deltas = {w.delta for w in m.robot.driven} | {w.delta for w in m.robot.steered}
    assert driven_deltas <= used | m.J.free_symbols | m.ik.value.free_symbols
    values = {p.symbol: sp.Float(p.value, 30) for p in m.robot.parameters}
    values.update({s: sp.Rational(3, 10) for s in m.steers})
    nominal = m.nominal("jsharp").xreplace(values).evalf(30)
    misaligned_at_zero = staged.evaluate({**values, **{d: 0 for d in deltas}})
    assert max(abs(e) for e in (nominal - misaligned_at_zero)) < 1e-25


def test_angular_wheel_speeds_divide_rows_by_radius():
    tangential, angular = model_of("mecanum"), model_of("mecanum", "angular")
    r = tangential.robot.parameter("r").symbol
    assert same(angular.J, tangential.J / r)
    assert same(angular.nominal("jsharp"), tangential.nominal("jsharp") * r)
    assert [s.name for s in angular.speeds] == [
        "phidot_front_left", "phidot_front_right", "phidot_rear_left", "phidot_rear_right"]
    assert angular.input_units == ("rad/s",) * 4


def test_steering_angle_of_misaligned_front_wheel_compensates_the_offset():
    m = model_of("ackermann")
    W = m.robot.parameter("W").symbol
    delta = m.robot.parameter("delta_front").symbol
    steer_ik = m.ik.expanded()[2]
    values = {vx: 1.3, vy: 0, omega: 0.4, W: 0.6, delta: 0.05}
    for d in m.robot.misalignments:
        values.setdefault(d, 0)
    # the wheel's actual angle steer + delta satisfies the bicycle relation
    actual = float(steer_ik.xreplace(values)) + 0.05
    assert actual == pytest.approx(float(sp.atan(0.6 * 0.4 / 1.3)), abs=1e-14)
