"""The physics referee of the misaligned models: signs, and what the kinematic model misses."""

import math

import pytest

from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module


def test_sign_cases_follow_the_wheels_side():
    from symkin.physics.referee import misalignment_cases

    a = math.radians(2)
    cases = misalignment_cases(model_of("mecanum"), a)
    assert cases["toe-in"] == {"delta_front_left": -a, "delta_front_right": a,
                               "delta_rear_left": -a, "delta_rear_right": a}
    assert cases["toe-out"] == {k: -v for k, v in cases["toe-in"].items()}
    assert set(cases["parallel yaw"].values()) == {a}
    ackermann = misalignment_cases(model_of("ackermann"), a)
    assert ackermann["toe-in"]["delta_front"] == 0.0  # on the x axis: no toe


def test_the_kinematic_model_misses_what_the_misalignment_does_physically(numpy_of):
    """Diff drive, 1 m circle, 2 deg: the physics runs differ by sign (toe-in scrubs more than
    toe-out on a circle) and every kinematic prediction, with the misalignment or without,
    is more than 2 cm off the physics path (measured: 3.7 to 10 cm)."""
    require_module("mujoco")
    from symkin.physics.referee import referee

    rows = {r.case: r for r in referee(model_of("diffdrive"), numpy_of("diffdrive"),
                                       circle(), math.radians(2))}
    assert set(rows) == {"toe-in", "toe-out", "parallel yaw"}
    assert abs(rows["toe-in"].physics_vs_ideal - rows["toe-out"].physics_vs_ideal) > 0.005
    for r in rows.values():
        assert r.model_vs_physics > 0.02 and r.nominal_vs_physics > 0.02
        assert r.physics_vs_ideal == pytest.approx(r.nominal_vs_physics, rel=0.05)
