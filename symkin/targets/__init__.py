"""Code-generation targets: each turns a KinematicModel into [(file name, text)] pairs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from symkin.derivation.model import KinematicModel
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["TARGETS", "EmitOptions", "TargetNotApplicable", "render_targets", "parse_targets",
           "means_all", "inapplicable"]


class TargetNotApplicable(SymkinError):
    """A target that cannot describe this robot (no ROS 2 controller drives it): the message
    says why, in one line. ``--emit all`` skips such a target with a notice."""


@dataclass(frozen=True)
class EmitOptions:
    precision: str = "double"  # default real type of the C header


def _numpy(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import numpy

    return numpy.render(model)


def _latex(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import latex

    return latex.render(model)


def _markdown(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import markdown

    return markdown.render(model)


def _c(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import c

    return c.render(model, precision=options.precision)


def _casadi(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import casadi

    return casadi.render(model)


def _mjcf(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import mjcf

    return mjcf.render(model)


def _ros2(model: KinematicModel, options: EmitOptions) -> list[tuple[str, str]]:
    from symkin.targets import ros2

    return ros2.render(model)


TARGETS: dict[str, Callable[[KinematicModel, EmitOptions], list[tuple[str, str]]]] = {
    "numpy": _numpy,
    "latex": _latex,
    "markdown": _markdown,
    "c": _c,
    "casadi": _casadi,
    "mjcf": _mjcf,
    "ros2": _ros2,
}


def means_all(text: str) -> bool:
    """``--emit all``: every target that applies to the robot (not a list that names them)."""
    return [t.strip() for t in text.split(",")] == ["all"]


def _ros2_applies(robot: Robot) -> str | None:
    from symkin.targets import ros2

    try:
        ros2.controller_for(robot)
    except TargetNotApplicable as exc:
        return str(exc)
    return None


# the targets that describe only some robots: target -> why not this one (None: it does)
APPLIES: dict[str, Callable[[Robot], str | None]] = {"ros2": _ros2_applies}


def inapplicable(robot: Robot, target: str) -> str | None:
    """Why ``target`` cannot describe ``robot`` (one line), or None if it can (ros2: a robot
    no ROS 2 controller drives). Decided from the description alone, before any derivation."""
    check = APPLIES.get(target)
    return None if check is None else check(robot)


def parse_targets(text: str) -> list[str]:
    """``"numpy,latex"`` or ``"all"`` -> target names, in the order given."""
    names = [t.strip() for t in text.split(",")]
    if means_all(text):
        names = list(TARGETS)
    elif "all" in names:
        raise SymkinError(f"--emit {text!r}: 'all' stands alone (it means every target)")
    for name in names:
        if name not in TARGETS:
            raise SymkinError(
                f"unknown target {name!r} (available: {', '.join(TARGETS)}, or all)"
            )
    return list(dict.fromkeys(names))


def render_targets(model: KinematicModel, targets: list[str],
                   options: EmitOptions | None = None) -> list[tuple[str, str]]:
    files: list[tuple[str, str]] = []
    for name in targets:
        files += TARGETS[name](model, options or EmitOptions())
    return files
