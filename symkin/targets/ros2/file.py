"""The ROS 2 file: the preamble's paragraphs (wrapped here, prose) and the template that lays
the YAML out (``templates/ros2``)."""

from __future__ import annotations

import textwrap

from symkin.derivation.model import KinematicModel
from symkin.targets.render import provenance, render_template
from symkin.targets.ros2.controllers import controller_for
from symkin.targets.ros2.values import DISTRIBUTION, REPOSITORY, WIDTH, Controller, _deg, _g

__all__ = ["render"]


def _wrap(paragraphs: list[str]) -> list[str]:
    """Comment paragraphs wrapped to the file's width, a blank line between two."""
    lines: list[str] = []
    for i, text in enumerate(paragraphs):
        if i:
            lines.append("")
        lines += textwrap.wrap(text, WIDTH - 2, break_long_words=False, break_on_hyphens=False)
    return lines


def _header(model: KinematicModel, c: Controller, distro: str) -> tuple[list[str], list[str]]:
    """The preamble's comment paragraphs after the provenance, wrapped: those before the
    controller_manager block and those after the controller's."""
    robot = model.robot
    added = ", the release that added it" if c.added else ""
    before = [f"Controller: {c.plugin}, chosen by the robot's structure: {c.why}."]
    if distro == "jazzy":
        before.append(f"Parameter names, units and joint order as in {c.source} of "
                      f"ros2_controllers (github.com/{REPOSITORY}, branch jazzy): ROS 2 "
                      f"{DISTRIBUTION}, ros2_controllers {c.since} or later{added}.")
        if c.humble:
            before.append(c.humble + " Or give --ros-distro humble.")
    elif c.humble_verified:
        before.append(f"Parameter names for ROS 2 Humble (--ros-distro humble): {c.source} "
                      f"of ros2_controllers (github.com/{REPOSITORY}) with Humble's names; "
                      "Jazzy's are the default of symkin derive.")
    else:
        before.append(f"ROS 2 Humble (--ros-distro humble): {c.name}'s names as in Jazzy "
                      f"({c.source}); symkin has not read a Humble parameter file of it, so "
                      "check that your Humble ros2_controllers has the controller.")
    before.append("The controller_manager block registers the controller (its type); merge "
                  "it with your controller_manager parameters (update_rate, ...).")
    after = []
    if robot.calibration:
        given = ", ".join(f"{k} = " + (_deg(float(v)) if robot.parameter(k).unit == "rad"
                                        else f"{_g(float(v))} {robot.parameter(k).unit}")
                          for k, v in robot.calibration.items())
        after.append(f"Calibration applied: {given}. Calibrated from {robot.calibrated_from}.")
    after += c.notes
    # the paragraphs after the snippet each start with a blank comment line
    return _wrap(before), [line for text in after for line in ["", *_wrap([text])]]


def render(model: KinematicModel, distro: str = "jazzy") -> list[tuple[str, str]]:
    """[(file name, text)] of the controller's parameters for ROS 2 ``distro`` (``DISTROS``);
    TargetNotApplicable if no controller of ros2_controllers drives the robot."""
    controller = controller_for(model.robot)
    info = provenance(model)
    before, after = _header(model, controller, distro)
    return [render_template(
        "ros2", "ROBOT_ros2_controllers.yaml.jinja", model.robot.name,
        info=info, title=model.robot.title, robot=model.robot.name, source=info["source"],
        distribution=distro.capitalize(), controller=controller, before=before, after=after,
        lines=controller.for_distro(distro),
        flag="" if distro == "jazzy" else f" --ros-distro {distro}",
    )]
