"""The models the report derives beyond the four presets' own: a robot under another
forward rule, with its generated NumPy module."""

from __future__ import annotations

from types import ModuleType

from symkin.derivation import derive
from symkin.derivation.model import KinematicModel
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
