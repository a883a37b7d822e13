"""The contact inverse's open-loop commands in MuJoCo (issue 23): skid4 and the misaligned
differential drive on the study's circle (dt = 0.01 s), started at the crab heading."""

import math

import pytest

from symkin.derivation import derive
from symkin.description.loader import load_robot
from symkin.runtime import numpy_module
from symkin.sim import study
from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module

TABLE6 = {"delta_left": math.radians(5.0), "delta_right": math.radians(2.0)}


@pytest.fixture(autouse=True)
def _mujoco():
    require_module("mujoco")


def _simulator():
    from symkin.physics import engine

    return engine.Simulator


def test_skid4_follows_the_circle_in_mujoco_within_15cm(numpy_of):
    """2.37 m with the rolling IK; 0.127 m with the contact inverse (v_R - v_L = chi T omega)."""
    model, module = model_of("skid4"), numpy_of("skid4")
    run = study.run_trajectory_in(_simulator(), model, module, circle(), 0.01, start="moving")
    assert float(run.metrics()["rmse"]) < 0.15


def test_the_misaligned_diffdrive_follows_the_circle_in_mujoco_within_40mm():
    """0.117 m with the rolling IK (Table 6's cos delta row; the issue quoted 0.110 m);
    22.3 mm with the contact inverse at the crab heading (3.2 deg), started at it."""
    model = derive(study.model_robot(load_robot("diffdrive"), "contact"))
    module = numpy_module(model, None)
    run = study.run_trajectory_in(_simulator(), model, module, circle(), 0.01, TABLE6,
                                  start="moving")
    assert float(run.metrics()["rmse"]) < 0.04
    assert run.poses[0, 2] == pytest.approx(-math.radians(3.2018), abs=1e-5)
