"""A robot argument -> Robot: a preset name, a ``.toml`` description, or a ``.urdf``/``.xacro``
file (imported).

This dispatch sits above both readers: ``symkin.description`` reads presets and TOML and
knows nothing of URDF; ``symkin.urdf`` imports a URDF into a description and reads it with
``symkin.description``.
"""

from __future__ import annotations

from pathlib import Path

from symkin.description.loader import list_presets
from symkin.description.loader import load_robot as load_description
from symkin.description.schema import Robot
from symkin.errors import SymkinError
from symkin.urdf import ImportOptions, is_urdf, load_urdf

__all__ = ["load_robot", "is_urdf_robot"]


def is_urdf_robot(spec: str | Path) -> bool:
    """Whether the robot argument ``spec`` is a URDF or xacro file (by its suffix), not a
    preset's name."""
    return is_urdf(spec) and not (isinstance(spec, str) and spec in list_presets())


def load_robot(spec: str | Path, options: ImportOptions | None = None) -> Robot:
    """Load a preset by name, a description file by path, or a URDF/xacro file (imported with
    ``options``, default: the importer's defaults; ``symkin.urdf.load_urdf`` also returns the
    import's text and warnings).

    Raises SymkinError (one line) for an unknown robot, an invalid description or URDF, or
    import options given for a robot that is not a URDF or xacro file.
    """
    if is_urdf_robot(spec):
        return load_urdf(Path(spec), options)[0]
    if options is not None:
        raise SymkinError(f"import options apply to a URDF or xacro robot, not {str(spec)!r}")
    return load_description(spec)
