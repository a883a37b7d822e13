"""The models the report derives beyond the four presets' own: a robot under another
forward rule, with its generated NumPy module."""

from __future__ import annotations

import dataclasses
from types import ModuleType

from symkin.derivation import derive
from symkin.derivation.model import KinematicModel
from symkin.description import load_robot
from symkin.description.loader import with_forward
from symkin.description.schema import Robot
from symkin.runtime import numpy_module as numpy_target
from symkin.sim import study


def derived(robot: Robot, rule: str | None = None) -> tuple[KinematicModel, ModuleType]:
    """A robot's model (under forward ``rule``, default its own) and its generated NumPy
    module, for the referee's extra models."""
    model = derive(robot if rule is None else with_forward(robot, rule))
    return model, numpy_target(model, None)


def variant(model: KinematicModel, which: str | None, ik: str | None = None
            ) -> KinematicModel:
    """The model of the same robot under ``which`` with the inverse ``ik``
    (study.model_robot): ``model`` itself when the rules stay."""
    robot = study.model_robot(model.robot, which, ik)
    return model if robot is model.robot else derive(robot, wheel_speed=model.wheel_speed)


def paper_car(bicycle: Robot, name: str = "car4") -> Robot:
    """The preset ``name`` (a four-wheel car) as the paper's Ackermann robot: its steering
    limit and mass those of the ``bicycle`` description (the paper's robot, whose geometry it
    shares), everything else its own."""
    car = load_robot(name)
    [limit] = [v for v in bicycle.steer_limits.values()]
    steering = tuple(dataclasses.replace(s, limit=limit) for s in car.steering)
    physics = {**car.physics, **{k: v for k, v in bicycle.physics.items() if k == "mass"}}
    return dataclasses.replace(car, steering=steering, physics=physics)
