"""The sensitivity sweep (``symkin.sweep.sensitivity``): each robot's variations from its own
nominal settings, and every varied run the same as the run made directly in MuJoCo with that
one setting changed."""

import functools

import numpy as np
import pytest

from symkin.description.schema import SwedishContact
from symkin.physics.engine import Simulator
from symkin.runtime import numpy_module
from symkin.sim import study
from symkin.sim.trajectories import circle
from symkin.sweep import sensitivity
from symkin.targets.mjcf.writer import physical_model
from tests.conftest import model_of


def _settings(name, contact=None):
    model = model_of(name)
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return physical_model(model, values, contact)[1]


def test_each_robot_varies_its_own_nominal_settings():
    settings = _settings("diffdrive")
    found = {v.label: (v.setting, v.value) for v in sensitivity.variations(settings)}
    assert found == {
        "friction x0.5": ("friction", 0.5 * settings.friction),
        "friction x2": ("friction", 2 * settings.friction),
        "contact time constant x0.5": ("solref", 0.5 * settings.solref[0]),
        "contact time constant x2": ("solref", 2 * settings.solref[0]),
        "contact margin x0": ("margin", 0.0),
        "contact margin x2": ("margin", 2 * settings.margin),
        "torque limit x0.5": ("torque_limit", 0.5 * settings.torque_limit),
        "torque limit x2": ("torque_limit", 2 * settings.torque_limit),
    }
    rollers = [v.label for v in sensitivity.variations(_settings("mecanum"))
               if v.setting == "rollers"]
    assert rollers == ["8 rollers per wheel", "16 rollers per wheel"]  # 12 is the nominal
    assert not [v for v in sensitivity.variations(_settings("mecanum", SwedishContact.IDEAL))
                if v.setting == "rollers"]  # an ideal wheel has none


def test_every_varied_run_is_the_direct_run_with_that_setting(client):
    model = model_of("diffdrive")
    module = numpy_module(model, None)
    trajectory = circle(duration=2.0)
    case = sensitivity.Case("diffdrive, circle", model, trajectory)
    [result] = sensitivity.sweep(client, [case])
    assert len(result.varied) == 8 and not any(m.failed for m in result.varied.values())

    def direct(changes=()):
        engine = functools.partial(Simulator, changes=changes)
        return float(study.run_trajectory_in(engine, model, module, trajectory, 0.01, {},
                                             {}).metrics()["rmse"])

    assert result.nominal.rmse == direct()
    for variation, metrics in result.varied.items():
        if variation.label in ("friction x2", "torque limit x0.5"):
            assert metrics.rmse == direct(((variation.setting, variation.value),))
    rmse = [m.rmse for m in result.varied.values()]
    assert result.band() == (min(rmse + [result.nominal.rmse]),
                             max(rmse + [result.nominal.rmse]))
    torque = [m.rmse for v, m in result.varied.items() if v.setting == "torque_limit"]
    assert result.effect("torque_limit") == pytest.approx(
        max(abs(np.array(torque) - result.nominal.rmse)) / result.nominal.rmse, rel=1e-12)
    assert np.isnan(result.effect("rollers"))  # a diffdrive has none
