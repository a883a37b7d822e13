"""The ROS 2 target: ``<robot>_ros2_controllers.yaml``, the parameters of the ros2_controllers
controller that drives the robot (``controllers``: which one, from the robot's structure, and
its values); the layout of the file is its template's."""

from __future__ import annotations

from symkin.targets.base import Files, Target, TargetNotApplicable
from symkin.targets.ros2.controllers import (
    DISTRIBUTION,
    Controller,
    Line,
    _number,
    controller_for,
    render,
)

__all__ = ["TARGET", "Ros2Target", "render", "controller_for", "Controller", "Line",
           "DISTRIBUTION", "_number"]


class Ros2Target(Target):
    name = "ros2"
    summary = "the parameters of the ros2_controllers controller that drives the robot"

    def files(self, lowered, options) -> Files:
        return render(lowered.model)

    def applies(self, robot) -> str | None:
        try:
            controller_for(robot)
        except TargetNotApplicable as exc:
            return str(exc)
        return None


TARGET = Ros2Target()
