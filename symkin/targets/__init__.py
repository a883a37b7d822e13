"""Code-generation targets: each turns a KinematicModel into [(file name, text)] pairs.

One folder per target (``symkin/targets/<name>/``: the ``Target``, its printer, its runner for
``symkin check``); the contract and the registry are ``symkin.targets.base``, how to add a
target is ``symkin/targets/README.md``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from symkin.errors import SymkinError
from symkin.targets.base import (
    Target,
    TargetNotApplicable,
    check_names,
    entry,
    get,
    names,
    register,
)

if TYPE_CHECKING:
    from symkin.derivation.model import KinematicModel
    from symkin.description.schema import Robot

__all__ = ["TARGETS", "EmitOptions", "TargetNotApplicable", "Target", "render_targets",
           "parse_targets", "means_all", "inapplicable", "register", "emit_help", "check_help",
           "CHECK_DEFAULT"]


@dataclass(frozen=True)
class EmitOptions:
    """Every target's options by name, as ``derive`` takes them; each target takes the fields
    its ``Options`` has (``Target.options``)."""

    precision: str = "double"  # default real type of the C header
    ros_distro: str = "jazzy"  # the ROS 2 parameter names (ros2)


class _Targets(Mapping[str, Target]):
    """name -> Target, in the registry's order; a target's module is imported when it is
    looked up, not when it is listed."""

    def __getitem__(self, name: str) -> Target:
        if name not in names():
            raise KeyError(name)
        return get(name)

    def __iter__(self) -> Iterator[str]:
        return iter(names())

    def __len__(self) -> int:
        return len(names())

    def __contains__(self, name: object) -> bool:
        return name in names()


TARGETS: Mapping[str, Target] = _Targets()


def means_all(text: str) -> bool:
    """``--emit all``: every target that applies to the robot (not a list that names them)."""
    return [t.strip() for t in text.split(",")] == ["all"]


def inapplicable(robot: Robot, target: str) -> str | None:
    """Why ``target`` cannot describe ``robot`` (one line), or None if it can (ros2: a robot
    no ROS 2 controller drives). Decided from the description alone, before any derivation."""
    return get(target).applies(robot)


def parse_targets(text: str) -> list[str]:
    """``"numpy,latex"`` or ``"all"`` -> target names, in the order given."""
    given = [t.strip() for t in text.split(",")]
    if means_all(text):
        given = names()
    elif "all" in given:
        raise SymkinError(f"--emit {text!r}: 'all' stands alone (it means every target)")
    for name in given:
        entry(name)  # an unknown name: SymkinError naming the available ones
    return list(dict.fromkeys(given))


def render_targets(model: KinematicModel, targets: list[str],
                   options: EmitOptions | None = None) -> list[tuple[str, str]]:
    """The files of ``targets`` for ``model``, in that order (the lowering shared)."""
    from symkin.printing.lowered import lowered

    options = options or EmitOptions()
    shared = lowered(model)
    files: list[tuple[str, str]] = []
    for name in targets:
        target = get(name)
        files += target.files(shared, target.options(options))
    return files


CHECK_DEFAULT_NOTE = ("C is compiled with the system compiler, skipped with a notice if "
                      "there is none; MJCF needs MuJoCo")


def emit_help() -> str:
    """The help of ``derive --emit``: the registered targets (no target module imported)."""
    return (f"comma-separated targets ({','.join(names())}) or 'all' (default: every target "
            "that applies to the robot)")


def check_default() -> str:
    """The default of ``check --targets``: every target with a runner, in check's order."""
    return ",".join(check_names())


CHECK_DEFAULT = check_default()  # the built-in ones (check_default() follows registrations)


def check_help() -> str:
    """The help of ``check --targets``."""
    return (f"comma-separated targets to check (default {check_default()}; "
            f"{CHECK_DEFAULT_NOTE})")
