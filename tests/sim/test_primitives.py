"""Motion primitives derived from the model, for robots without a paper table: the motions
they name, against closed forms of the robots' geometry."""

import math

import numpy as np
import pytest

from symkin import SymkinError, derive, load_robot
from symkin.description import preset_path
from symkin.sim import study
from symkin.sim.primitives import PRIMITIVES, derived_primitives, primitives_for
from symkin.verify.check import numpy_target
from tests.conftest import model_of

T = 10.0  # s, the primitives' duration
SPEED, TURN = 0.5, 0.5  # m/s, rad/s (symkin.sim.primitives.SPEED, TURN_RATE)

OFFSET_AXLE = """
[robot]
name = "offset_diff"
title = "Differential drive, body origin ahead of the axle"

[parameters.r]
value = 0.1
unit = "m"

[parameters.L]
value = 0.4
unit = "m"

[parameters.d]
value = 0.1
unit = "m"
{wheels}
"""

WHEEL = """
[[wheels]]
name = "{name}"
type = "fixed"
x = "{x}"
y = "{y}"
beta = "pi/2 - atan2({y}, {x})"
radius = "r"
driven = true
"""


def _robot(tmp_path, name, text):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    model = derive(load_robot(str(path)))
    return model, numpy_target(model, None)


def _run(module, prim, integrator="exact"):
    return study.run_primitive(module, prim, 0.01, T, integrator)


def _by_name(table):
    return {p.name: p for p in table}


def test_presets_of_the_paper_keep_their_tables(numpy_of):
    for name in PRIMITIVES:
        assert primitives_for(model_of(name), numpy_of(name)) is PRIMITIVES[name]


def test_holonomic_robot_gets_unit_motions_along_x_y_and_rotation(numpy_of):
    mod = numpy_of("omni4")
    table = primitives_for(model_of("omni4"), mod)
    assert [(p.label, p.name) for p in table] == [
        ("a", "forward"), ("b", "backward"), ("c", "left"), ("d", "right"),
        ("e", "rotate_ccw"), ("f", "rotate_cw")]
    ends = {"forward": [5, 0, 0], "backward": [-5, 0, 0], "left": [0, 5, 0],
            "right": [0, -5, 0], "rotate_ccw": [0, 0, 5], "rotate_cw": [0, 0, -5]}
    for prim in table:
        assert np.allclose(_run(mod, prim, "euler").poses[-1], ends[prim.name], atol=1e-12)
    # rotation: every wheel at omega * L = 0.5 rad/s * 0.2 m tangentially
    assert np.allclose(study.primitive_inputs(mod, _by_name(table)["rotate_ccw"]), 0.1)


def test_swerve_strafes_with_wheels_at_90_deg_and_arcs_at_30_deg(numpy_of):
    model, mod = model_of("swerve4"), numpy_of("swerve4")
    table = _by_name(primitives_for(model, mod))
    assert list(table) == ["forward", "backward", "left", "right", "rotate_ccw", "rotate_cw",
                           "left_30deg", "right_30deg"]
    u = study.primitive_inputs(mod, table["left"])
    assert np.allclose(u, [0.5] * 4 + [math.pi / 2] * 4)
    assert np.allclose(_run(mod, table["left"]).poses[-1], [0, 5, 0], atol=1e-12)
    # the front-left module (L, W) = (0.25, 0.25) turns most: tan 30 = kappa L / (1 - kappa W)
    radius = 0.25 / math.tan(math.radians(30)) + 0.25
    for name, side in (("left_30deg", 1), ("right_30deg", -1)):
        steer = study.primitive_inputs(mod, table[name])[4:]
        assert np.max(np.abs(steer)) == pytest.approx(math.radians(30), abs=1e-12)
        poses = _run(mod, table[name]).poses
        distance = np.linalg.norm(poses[:, :2] - [0, side * radius], axis=1)
        assert np.allclose(distance, radius, atol=1e-9), name


def test_tricycle_goes_straight_and_arcs_but_cannot_turn_in_place(numpy_of):
    model, mod = model_of("tricycle"), numpy_of("tricycle")
    table = _by_name(primitives_for(model, mod))
    # turning in place needs the front wheel at 90 deg, beyond its 80 deg limit
    assert list(table) == ["forward", "backward", "left_30deg", "right_30deg"]
    assert np.allclose(_run(mod, table["backward"]).poses[-1], [-5, 0, 0], atol=1e-12)
    radius = 0.5 / math.tan(math.radians(30))  # wheelbase W / tan(steer)
    for name, side in (("left_30deg", 1), ("right_30deg", -1)):
        u = study.primitive_inputs(mod, table[name])
        assert u[1] == pytest.approx(side * math.radians(30), abs=1e-12)
        assert u[0] == pytest.approx(SPEED / math.cos(math.radians(30)), abs=1e-12)
        poses = _run(mod, table[name]).poses
        assert np.allclose(np.linalg.norm(poses[:, :2] - [0, side * radius], axis=1), radius,
                           atol=1e-9)
        assert poses[-1, 2] == pytest.approx(side * SPEED / radius * T, abs=1e-9)


def test_a_car_described_in_a_file_arcs_at_half_its_steering_limit(tmp_path):
    text = preset_path("ackermann").read_text()  # the preset's geometry, as a user's file
    model, mod = _robot(tmp_path, "ackermann", text)
    table = _by_name(primitives_for(model, mod))
    assert list(table) == ["forward", "backward", "left_20deg", "right_20deg"]  # limit 40 deg
    radius = 0.6 / math.tan(math.radians(20))
    u = study.primitive_inputs(mod, table["right_20deg"])
    assert u[2] == pytest.approx(-math.radians(20), abs=1e-12)
    # the rear wheels at (0, +-L/2) run at v (1 -+ (L/2) / R)
    assert u[:2] == pytest.approx([SPEED * (1 + 0.2 / radius), SPEED * (1 - 0.2 / radius)],
                                  abs=1e-12)


def test_rotation_is_about_the_axle_when_the_origin_is_off_it(tmp_path):
    wheels = "".join(WHEEL.format(name=n, x="-d", y=y) for n, y in (("left", "L/2"),
                                                                  ("right", "-L/2")))
    model, mod = _robot(tmp_path, "offset", OFFSET_AXLE.format(wheels=wheels))
    table = _by_name(derived_primitives(model, mod))
    assert list(table) == ["forward", "backward", "rotate_ccw", "rotate_cw"]
    assert "about (-0.1, 0) m" in table["rotate_ccw"].description
    assert np.allclose(study.primitive_inputs(mod, table["rotate_ccw"]), [-0.1, 0.1])
    # the origin circles the axle's midpoint c = (-0.1, 0): p = c + R(theta) (-c)
    theta = TURN * T
    end = _run(mod, table["rotate_ccw"]).poses[-1]
    assert np.allclose(end, [-0.1 + 0.1 * math.cos(theta), 0.1 * math.sin(theta), theta],
                       atol=1e-9)


def test_fixed_wheels_on_two_axles_only_go_straight(tmp_path):
    wheels = "".join(WHEEL.format(name=n, x=x, y=y) for n, x, y in (
        ("fl", "d", "L/2"), ("fr", "d", "-L/2"), ("rl", "-d", "L/2"), ("rr", "-d", "-L/2")))
    model, mod = _robot(tmp_path, "skid", OFFSET_AXLE.format(wheels=wheels))
    assert model.structure.campion_type == (1, 0)
    table = derived_primitives(model, mod)
    assert [(p.name, p.twist) for p in table] == [("forward", (0.5, 0.0, 0.0)),
                                                  ("backward", (-0.5, 0.0, 0.0))]


def test_an_unknown_primitive_lists_the_robots_own(numpy_of):
    with pytest.raises(SymkinError, match=r"^unknown primitive 'jump' for tricycle \(available: "
                                          r"forward, backward, left_30deg, right_30deg\)$"):
        study.primitive(model_of("tricycle"), numpy_of("tricycle"), "jump")
    prim = study.primitive(model_of("tricycle"), numpy_of("tricycle"), "c")  # by letter
    assert prim.name == "left_30deg"
