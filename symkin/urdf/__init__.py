"""Import a robot from its URDF or xacro: file -> XML (``source``) -> link tree (``tree``) ->
wheels, steering and castors (``classify``) -> description TOML (``describe``).

``import_description`` returns the description text (what ``symkin import`` writes);
``load_urdf`` the validated Robot (what ``derive``, ``show``, ``check`` and ``simulate`` use
for a URDF argument).
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["ImportOptions", "Imported", "import_description", "load_urdf", "is_urdf",
           "in_urdf_terms", "wheel_joints", "URDF_SUFFIXES"]

URDF_SUFFIXES = (".urdf", ".xacro")


def is_urdf(spec: str | Path) -> bool:
    """Whether a robot argument names a URDF or xacro file (by its suffix)."""
    return Path(spec).suffix.lower() in URDF_SUFFIXES


@dataclass(frozen=True)
class ImportOptions:
    """What the user tells the importer (the command-line options of the same names)."""

    xacro_args: dict[str, str] = field(default_factory=dict)
    package_dirs: dict[str, Path] = field(default_factory=dict)
    swedish: dict[str, str] = field(default_factory=dict)  # joint or "*" -> roller angle
    driven: tuple[str, ...] | None = None
    order: tuple[str, ...] | None = None
    base: str | None = None
    name: str | None = None
    steered: tuple[str, ...] = ()  # vertical joints that steer (a swerve module)
    castors: tuple[str, ...] = ()  # vertical joints that swivel a castor

    def command(self, path: Path) -> str:
        """The ``symkin import`` command line these options are."""
        parts = ["symkin import", path.name]
        parts += [f"--xacro-arg {k}:={v}" for k, v in self.xacro_args.items()]
        parts += [f"--package-dir {k}=DIR" for k in self.package_dirs]
        parts += [f"--swedish {v}" if k == "*" else f"--swedish {k}={v}"
                  for k, v in self.swedish.items()]
        if self.driven is not None:
            parts.append("--driven " + ",".join(self.driven))
        if self.order is not None:
            parts.append("--wheel-order " + ",".join(self.order))
        if self.steered:
            parts.append("--steered " + ",".join(self.steered))
        if self.castors:
            parts.append("--castor " + ",".join(self.castors))
        if self.base is not None:
            parts.append(f"--base {self.base}")
        if self.name is not None:
            parts.append(f"--name {self.name}")
        return " ".join(parts)


@dataclass(frozen=True)
class Imported:
    """What an import produced: the robot's name, its description text and the warnings."""

    name: str
    text: str  # the description TOML
    warnings: tuple[str, ...]
    # the URDF (spin joint, steering joint) of each [[wheels]] table, in order; a castor on a
    # fixed joint has that joint as its spin joint
    joints: tuple[tuple[str | None, str | None], ...] = ()


def import_description(path: Path, options: ImportOptions | None = None) -> Imported:
    """Read ``path`` (URDF or xacro) and describe its wheels as a symkin description."""
    from symkin.description.names import check_identifier
    from symkin.urdf.classify import classify
    from symkin.urdf.describe import describe, robot_name
    from symkin.urdf.source import read_urdf
    from symkin.urdf.tree import parse_tree

    options = options or ImportOptions()
    path = Path(path)
    xml = read_urdf(path, options.xacro_args, options.package_dirs)
    tree = parse_tree(xml, str(path))
    name = options.name or robot_name(tree, path.name.split(".")[0])
    problem = check_identifier(name)
    if problem:
        raise SymkinError(f"{path}: robot name: {problem} (give --name NAME)")
    try:
        classified = classify(tree, base=options.base, swedish=options.swedish,
                              driven=options.driven, order=options.order,
                              steered=options.steered, castors=options.castors)
    except SymkinError as exc:
        raise SymkinError(f"{path}: {exc}") from None
    text = describe(tree, classified, name=name, source=path.name,
                    command=options.command(path))
    return Imported(name, text, tuple(classified.warnings),
                    tuple((w.joint or (w.name if w.steer_joint is None else None),
                           w.steer_joint) for w in classified.wheels))


def load_urdf(path: Path, options: ImportOptions | None = None) -> tuple[Robot, Imported]:
    """The validated Robot of a URDF or xacro file, and the import (its text, warnings)."""
    from symkin.description.loader import parse_robot

    imported = import_description(path, options)
    try:
        robot = parse_robot(tomllib.loads(imported.text), str(path))
    except SymkinError as exc:  # in the file's terms: the URDF joint, not the table
        raise SymkinError(in_urdf_terms(str(exc), imported.joints)) from None
    return dataclasses.replace(robot, imported=imported.text), imported


def in_urdf_terms(message: str, joints: Sequence[tuple[str | None, str | None]]) -> str:
    """A description error about ``wheels[N] (name).field`` said of the wheel's URDF joint
    (``joints``: each imported wheel's (spin joint, steering joint), in order): the steering
    joint for a steering field, else the spin joint."""
    import re

    def joint(match: re.Match) -> str:
        index = int(match.group(1))
        field = match.group(2)[1:] if match.group(2) else ""
        if index >= len(joints) or not any(joints[index]):
            return match.group(0)
        spin, steer = joints[index]
        name = steer if steer and (field.startswith("steer") or not spin) else spin
        return f"joint {name}{' ' + field if field else ''} (wheel {index + 1} as imported)"

    return re.sub(r"wheels\[(\d+)\](?: \([^)]*\))?(\.[a-z_]+)?", joint, message)


def wheel_joints(robot: Robot) -> tuple[tuple[str | None, str | None], ...]:
    """Each wheel's URDF (spin joint, steering joint)."""
    return tuple((w.joint, w.steer_joint) for w in robot.wheels)
