"""MuJoCo runs recorded as calibration logs: wheel angles, poses, steering."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module


@pytest.fixture(autouse=True)
def _mujoco():
    require_module("mujoco")


def test_a_straight_run_logs_wheel_angles_of_distance_over_radius():
    from symkin.calibration.recorder import record_log

    model = model_of("diffdrive")
    log = record_log(model, lambda t: np.array([0.5, 0.5]), 0.01, None, None, "straight",
                     duration=2.0)
    assert log.wheels.kind == "angle" and log.wheels.names == ("spin_left", "spin_right")
    assert log.wheels.values.shape == (201, 2) and log.pose.pose.shape == (201, 3)
    assert log.steering is None
    turned = log.wheels.values[-1] - log.wheels.values[0]
    distance = float(np.hypot(*(log.pose.pose[-1, :2] - log.pose.pose[0, :2])))
    assert turned == pytest.approx([distance / 0.1] * 2, rel=0.02)


def test_a_car_logs_its_steering_inputs(numpy_of):
    from symkin.calibration.recorder import record_log

    model, module = model_of("ackermann"), numpy_of("ackermann")
    log = record_log(model, circle(2.0, 20.0), 0.01, None, None, "circle", module=module)
    assert log.steering is not None and log.steering.names == ("steer",)
    assert log.steering.values[100:, 0] == pytest.approx(math.atan(0.6 / 2.0), rel=1e-6)
    assert log.duration == pytest.approx(20.0)
    assert float(log.pose.pose[-1, 2]) == pytest.approx(2 * math.pi, abs=0.1)
