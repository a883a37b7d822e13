"""The physics referee of the misaligned models: signs, and what the kinematic model misses."""

import math

import numpy as np

from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module


def test_sign_cases_follow_the_wheels_side():
    from symkin.paper.referee import misalignment_cases

    a = math.radians(2)
    cases = misalignment_cases(model_of("mecanum"), a)
    assert cases["toe-in"] == {"delta_front_left": -a, "delta_front_right": a,
                               "delta_rear_left": -a, "delta_rear_right": a}
    assert cases["toe-out"] == {k: -v for k, v in cases["toe-in"].items()}
    assert set(cases["parallel yaw"].values()) == {a}
    ackermann = misalignment_cases(model_of("ackermann"), a)
    assert ackermann["toe-in"]["delta_front"] == 0.0  # on the x axis: no toe


def test_the_kinematic_model_misses_what_the_misalignment_does_physically(numpy_of):
    """Diff drive, 1 m circle, 2 deg: the physical effects differ by sign (toe-in scrubs,
    parallel yaw drifts) and are several centimetres; the model with the misalignment
    predicts almost none of them (Sigma from the nominal wheels). Mecanum, parallel yaw: the
    Swedish rows carry delta, the model predicts the effect within 20 %."""
    require_module("mujoco")
    from symkin.paper.referee import referee

    rows = {r.case: r for r in referee(model_of("diffdrive"), numpy_of("diffdrive"),
                                       circle(), math.radians(2))}
    assert set(rows) == {"toe-in", "toe-out", "parallel yaw"}
    # opposite signs: toe-in makes the robot lag along the circle, parallel yaw lead
    apart = rows["toe-in"].physics.poses[:, :2] - rows["parallel yaw"].physics.poses[:, :2]
    assert np.sqrt(np.mean(np.sum(apart**2, axis=1))) > 0.04
    for r in rows.values():
        assert r.effect > 0.02 and abs(r.explained) < 0.2
    mecanum = {r.case: r for r in referee(model_of("mecanum"), numpy_of("mecanum"), circle(),
                                          math.radians(2))}
    assert mecanum["parallel yaw"].explained > 0.8
    assert mecanum["toe-in"].explained < 0.5
