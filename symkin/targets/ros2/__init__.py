"""The ROS 2 target: ``<robot>_ros2_controllers.yaml``, the parameters of the ros2_controllers
controller that drives the robot. Which controller, and its values, is decided here in Python
(``controllers``, ``steering``, ``values``); the file's layout is its template's
(``templates/ros2``, filled by ``file``)."""

from __future__ import annotations

from dataclasses import dataclass

from symkin.targets.base import Files, Target, TargetNotApplicable
from symkin.targets.ros2.controllers import controller_for
from symkin.targets.ros2.file import render
from symkin.targets.ros2.values import DISTRIBUTION, DISTROS, Controller, Line, _number

__all__ = ["TARGET", "Ros2Target", "Ros2Options", "render", "controller_for", "Controller",
           "Line", "DISTRIBUTION", "DISTROS", "_number"]


@dataclass(frozen=True)
class Ros2Options:
    ros_distro: str = "jazzy"  # the parameter names of this ROS 2 distribution (DISTROS)


class Ros2Target(Target):
    name = "ros2"
    summary = "the parameters of the ros2_controllers controller that drives the robot"
    Options = Ros2Options

    def files(self, lowered, options: Ros2Options) -> Files:
        return render(lowered.model, options.ros_distro)

    def applies(self, robot) -> str | None:
        try:
            controller_for(robot)
        except TargetNotApplicable as exc:
            return str(exc)
        return None


TARGET = Ros2Target()
