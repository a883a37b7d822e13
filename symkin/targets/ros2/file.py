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


def _header(model: KinematicModel, c: Controller) -> tuple[list[str], list[str]]:
    """The preamble's comment paragraphs after the provenance, wrapped: those before the
    template's controller_manager snippet and those after it."""
    robot = model.robot
    added = ", the release that added it" if c.added else ""
    before = [
        f"Controller: {c.plugin}, chosen by the robot's structure: {c.why}.",
        f"Parameter names, units and joint order as in {c.source} of ros2_controllers "
        f"(github.com/{REPOSITORY}, branch jazzy): ROS 2 {DISTRIBUTION}, ros2_controllers "
        f"{c.since} or later{added}.",
    ]
    if c.humble:
        before.append(c.humble)
    before.append("Register the controller in controller_manager's parameters:")
    after = []
    if robot.calibration:
        given = ", ".join(f"{k} = " + (_deg(float(v)) if robot.parameter(k).unit == "rad"
                                        else f"{_g(float(v))} {robot.parameter(k).unit}")
                          for k, v in robot.calibration.items())
        after.append(f"Calibration applied: {given}. Calibrated from {robot.calibrated_from}.")
    after += c.notes
    # the paragraphs after the snippet each start with a blank comment line
    return _wrap(before), [line for text in after for line in ["", *_wrap([text])]]


def render(model: KinematicModel) -> list[tuple[str, str]]:
    """[(file name, text)] of the controller's parameters; TargetNotApplicable if no
    controller of ros2_controllers drives the robot."""
    controller = controller_for(model.robot)
    info = provenance(model)
    before, after = _header(model, controller)
    return [render_template(
        "ros2", "ROBOT_ros2_controllers.yaml.jinja", model.robot.name,
        info=info, title=model.robot.title, robot=model.robot.name, source=info["source"],
        distribution=DISTRIBUTION, controller=controller, before=before, after=after,
    )]
