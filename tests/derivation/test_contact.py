"""The contact-consistent forward model and coupled steering (issue 10), against closed forms
derived by hand and against the ideal model where the constraints are consistent."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
import sympy as sp

from symkin.derivation.contact import effective_track
from symkin.derivation.model import derive
from symkin.description.loader import (
    list_presets,
    load_robot,
    parse_robot,
    preset_path,
    with_forward,
)
from symkin.errors import SymkinError


def _values(model, overrides=None):
    values = {p.symbol: float(p.value) for p in model.robot.parameters}
    for name, v in (overrides or {}).items():
        values[model.robot.parameter(name).symbol] = v
    return values


def _eval(staged, values) -> np.ndarray:
    return np.array(staged.evaluate(values, 30).tolist(), dtype=float).ravel()


def fk(model, u, overrides=None) -> np.ndarray:
    values = _values(model, overrides)
    values.update(dict(zip(model.inputs, u)))
    return _eval(model.fk, values)


def ik(model, twist, overrides=None) -> np.ndarray:
    values = _values(model, overrides)
    values.update(dict(zip(model.twist, twist)))
    return _eval(model.ik, values)


def _robot(name: str, **robot_fields):
    data = tomllib.loads(preset_path(name).read_text())
    data["robot"].update(robot_fields)
    return parse_robot(data, f"test {name}")


# ---------------------------------------------------------------- skid-steer

def test_skid4_turns_left_at_the_mean_speed():
    model = derive(load_robot("skid4"))
    # wheel order: front_left, rear_left, front_right, rear_right
    vx, vy, omega = fk(model, [0.5, 0.5, 1.0, 1.0])
    assert vx == pytest.approx(0.75, abs=1e-15)
    assert vy == pytest.approx(0.0, abs=1e-15)
    assert omega > 0
    L, T = 0.512, 0.555  # the preset's wheelbase and track
    chi = 1 + L**2 / T**2  # lateral_weight = 1
    assert omega == pytest.approx(0.5 / (chi * T), rel=1e-14)


def test_skid4_equal_sides_drive_straight():
    model = derive(load_robot("skid4"))
    assert np.allclose(fk(model, [0.8, 0.8, 0.8, 0.8]), [0.8, 0, 0], atol=1e-15)


def test_skid4_turns_less_as_the_lateral_weight_grows():
    model = derive(load_robot("skid4"))
    omegas = [fk(model, [0.5, 0.5, 1.0, 1.0], {"lateral_weight": w})[2]
              for w in (1e-6, 0.25, 1.0, 4.0)]
    assert all(a > b > 0 for a, b in zip(omegas, omegas[1:]))
    # as w -> 0 the sliding rows stop counting: a differential drive of track T
    assert omegas[0] == pytest.approx(0.5 / 0.555, rel=1e-5)


@pytest.mark.parametrize("name, factor", [("skid4", sp.Integer(1)),
                                          ("skid6", sp.Rational(2, 3))])
def test_effective_track_closed_form(name, factor):
    robot = load_robot(name)
    L, T, w = (robot.parameter(n).symbol for n in ("L", "T", "lateral_weight"))
    track, chi = effective_track(robot)
    assert sp.simplify(track - T) == 0
    assert sp.simplify(chi - (1 + factor * w * L**2 / T**2)) == 0
    # and the model's omega agrees with it at another geometry and weight
    model = derive(robot)
    n = len(robot.wheels) // 2
    over = {"L": 0.7, "T": 0.5, "lateral_weight": 1.7}
    left = [w_.y.xreplace({T: 0.5}).is_positive for w_ in robot.wheels]
    u = [0.2 if is_left else 0.9 for is_left in left]
    chi_value = float(chi.xreplace({L: 0.7, T: 0.5, w: 1.7}))
    assert n == sum(left)
    assert fk(model, u, over)[2] == pytest.approx(0.7 / (chi_value * 0.5), rel=1e-13)


def test_effective_track_is_only_stated_for_skid_steer():
    for name in list_presets():
        robot = load_robot(name)
        assert (effective_track(robot) is not None) == name.startswith("skid")


def test_skid4_ideal_model_cannot_turn():
    model = derive(with_forward(load_robot("skid4"), "least-squares"))
    assert fk(model, [0.5, 0.5, 1.0, 1.0])[2] == 0
    assert any("forward = 'contact'" in w for w in model.warnings())
    assert not derive(load_robot("skid4")).warnings()


# ---------------------------------------------------------------- misaligned axle

def _diffdrive_contact():
    return derive(with_forward(load_robot("diffdrive"), "contact"))


def test_misaligned_diffdrive_closed_form_at_unit_weight():
    """With w = 1 each wheel's rolling and sliding rows sum to a misalignment-free Gram
    matrix, so xi = [(cos dL vL + cos dR vR)/2, (sin dL vL + sin dR vR)/2,
    (cos dR vR - cos dL vL)/L] (derived by hand)."""
    model = _diffdrive_contact()
    L = 0.40
    for dl, dr, vl, vr in [(0.03, -0.05, 0.7, 1.1), (-0.1, -0.1, 1.0, 1.0), (0.2, 0.05, -0.3, 0.4)]:
        got = fk(model, [vl, vr], {"delta_left": dl, "delta_right": dr})
        expected = [(math.cos(dl) * vl + math.cos(dr) * vr) / 2,
                    (math.sin(dl) * vl + math.sin(dr) * vr) / 2,
                    (math.cos(dr) * vr - math.cos(dl) * vl) / L]
        assert got == pytest.approx(expected, rel=1e-13, abs=1e-15)


def test_misaligned_diffdrive_any_weight_is_the_weighted_least_squares():
    """Against a hand-written weighted least squares over the four contact residuals."""
    model = _diffdrive_contact()
    L, w = 0.40, 3.0
    dl, dr, vl, vr = 0.04, 0.09, 0.6, 0.9
    h, s = L / 2, math.sqrt(w)
    rows = np.array([
        [math.cos(dl), math.sin(dl), -h * math.cos(dl)],  # rolling, left at (0, h)
        [math.cos(dr), math.sin(dr), h * math.cos(dr)],  # rolling, right at (0, -h)
        # sliding rows, scaled by sqrt(w) (the weight of their squared residuals)
        [-math.sin(dl) * s, math.cos(dl) * s, h * math.sin(dl) * s],
        [-math.sin(dr) * s, math.cos(dr) * s, -h * math.sin(dr) * s],
    ])
    expected = np.linalg.lstsq(rows, [vl, vr, 0, 0], rcond=None)[0]
    got = fk(model, [vl, vr], {"delta_left": dl, "delta_right": dr, "lateral_weight": w})
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_toe_in_toe_out_and_parallel_yaw_differ():
    model = _diffdrive_contact()
    d = math.radians(2)
    u = [0.8, 1.0]  # a left turn
    toe_in = fk(model, u, {"delta_left": -d, "delta_right": d})
    toe_out = fk(model, u, {"delta_left": d, "delta_right": -d})
    parallel = fk(model, u, {"delta_left": d, "delta_right": d})
    assert toe_in[1] == pytest.approx(-toe_out[1], rel=1e-12)  # the drift changes sign
    assert abs(toe_in[1]) > 1e-4
    assert parallel[1] == pytest.approx(math.sin(d) * 0.9, rel=1e-12)  # the body drifts
    # straight driving: a symmetric toe scrubs (slower, no drift), parallel yaw drifts
    straight_in = fk(model, [1.0, 1.0], {"delta_left": -d, "delta_right": d})
    assert straight_in == pytest.approx([math.cos(d), 0, 0], abs=1e-15)
    # the ideal model ignores the fixed wheels' misalignment in Sigma: no drift at all
    ideal = derive(load_robot("diffdrive"))
    assert fk(ideal, u, {"delta_left": d, "delta_right": d})[1] == 0


# ---------------------------------------------------------------- consistent robots

CONSISTENT = ["ackermann", "diffdrive", "mecanum", "omni3", "omni4", "swerve4", "tricycle",
              "car4"]


@pytest.mark.parametrize("name", CONSISTENT)
def test_contact_is_the_ideal_model_where_the_constraints_hold(name):
    """At delta = 0, on motions the ideal model produces (which satisfy every constraint),
    the contact model returns the same twist; robots without sliding constraints (omni,
    mecanum) get the identical J#."""
    robot = load_robot(name)
    ideal = derive(robot)
    contact = derive(with_forward(robot, "contact"))
    rng = np.random.default_rng(3)
    for _ in range(4):
        speeds = rng.uniform(-1, 1, len(ideal.speeds))
        steering = rng.uniform(-0.4, 0.4, len(ideal.steers))
        twist = fk(ideal, np.r_[speeds, steering])
        u = ik(ideal, twist)  # the inputs that produce it without slip
        for w in (1.0, 0.3, 5.0):
            assert fk(contact, u, {"lateral_weight": w} if contact.contact else None) == \
                pytest.approx(twist, rel=1e-12, abs=1e-14)
    if not contact.contact:
        assert contact.jsharp == ideal.jsharp


def test_swerve_contact_at_unit_weight_is_the_stacked_least_squares():
    robot = load_robot("swerve4")
    ideal = derive(robot)
    contact = derive(with_forward(robot, "contact"))
    rng = np.random.default_rng(5)
    u = np.r_[rng.uniform(-1, 1, 4), rng.uniform(-0.5, 0.5, 4)]  # inconsistent steering
    over = {"delta_front_left": 0.03, "delta_rear_right": -0.02}
    assert fk(contact, u, over) == pytest.approx(fk(ideal, u, over), rel=1e-12)


# ---------------------------------------------------------------- coupled steering

def test_car4_front_wheels_satisfy_exact_ackermann():
    model = derive(load_robot("car4"))
    W, T = 0.60, 0.40
    names = [w.name for w in model.robot.steered]
    for radius in (2.0, 1.2, -1.5):  # left and right turns, rear-axle centre
        v = 0.8
        twist = [v, 0.0, v / radius]
        u = ik(model, twist)
        steer = u[-1]
        assert steer == pytest.approx(math.atan(W / radius), rel=1e-13)
        values = _values(model)
        values[model.steers[0]] = steer
        angles = dict(zip(names, (float(w.steering.xreplace(values)) for w in
                                  model.robot.steered)))
        inner, outer = (angles["front_left"], angles["front_right"]) if radius > 0 else \
            (angles["front_right"], angles["front_left"])
        assert abs(inner) > abs(outer)
        assert 1 / math.tan(abs(outer)) - 1 / math.tan(abs(inner)) == \
            pytest.approx(T / W, rel=1e-12)
        # the rear wheels roll at the speeds of their contact points
        assert u[:2] == pytest.approx([v * (1 - T / 2 / radius), v * (1 + T / 2 / radius)],
                                      rel=1e-13)
        assert fk(model, u) == pytest.approx(twist, rel=1e-13, abs=1e-15)


def test_car4_is_the_bicycle_of_the_paper():
    """Its FK at delta = 0 is the ackermann preset's (same W): omega = v tan(steer) / W."""
    car, bike = derive(load_robot("car4")), derive(load_robot("ackermann"))
    for steer in (-0.4, 0.1, 0.5):
        u = [0.7, 0.9, steer]
        assert fk(car, u) == pytest.approx(fk(bike, u), rel=1e-13, abs=1e-15)


PARALLEL = """
[robot]
name = "pcar"
{forward}
[parameters.W]
value = 0.6
unit = "m"
[parameters.T]
value = 0.4
unit = "m"
[steering.steer]
x = "W"
y = 0
[[wheels]]
name = "rl"
type = "fixed"
x = 0
y = "T/2"
beta = 0
radius = 0.1
driven = true
[[wheels]]
name = "rr"
type = "fixed"
x = 0
y = "-T/2"
beta = "pi"
radius = 0.1
driven = true
[[wheels]]
name = "fl"
type = "steered"
x = "W"
y = "T/2"
beta = "pi/2 - atan2(T, 2*W)"
radius = 0.1
driven = false
steer_angle = "steer"
[[wheels]]
name = "fr"
type = "steered"
x = "W"
y = "-T/2"
beta = "pi/2 - atan2(-T, 2*W)"
radius = 0.1
driven = false
steer_angle = "steer"
"""


def test_parallel_steering_needs_the_contact_model():
    with pytest.raises(SymkinError, match=r"wheels\[2\] \(fl\)\.steer_angle: .*parallel "
                       r"steering.*forward = 'contact'"):
        derive(parse_robot(tomllib.loads(PARALLEL.format(forward="")), "pcar.toml"))
    model = derive(parse_robot(tomllib.loads(PARALLEL.format(forward='forward = "contact"')),
                               "pcar.toml"))
    # straight ahead every constraint holds: exact
    assert fk(model, [1.0, 1.0, 0.0]) == pytest.approx([1.0, 0, 0], abs=1e-15)
    # turning, the front wheels scrub: the body turns less than the bicycle would, and slips
    vx, vy, omega = fk(model, [1.0, 1.0, 0.3])
    assert 0 < omega < math.tan(0.3) / 0.6
    assert vy != 0


@pytest.mark.parametrize("name", ["skid4", "skid6", "car4"])
def test_new_presets_structure(name):
    model = derive(load_robot(name))
    assert model.structure.campion_type == {"skid4": (1, 0), "skid6": (1, 0),
                                            "car4": (1, 1)}[name]
    assert [s.name for s in model.steers] == (["steer"] if name == "car4" else [])
