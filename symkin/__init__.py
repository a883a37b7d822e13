"""symkin: symbolic kinematics of wheeled mobile robots.

Pipeline (one sub-package per stage)::

    description/  TOML robot description -> Robot (validated, symbolic values)
    urdf/         URDF/xacro -> description (symkin import)
    load          a preset, .toml, .urdf or .xacro -> Robot (above both)
    wheels/       one class per wheel kind: its fields, checks and constraint rows
    derivation/   Robot -> KinematicModel (J, C1, Sigma, J#, global forms, Jacobians, class)
    printing/     KinematicModel -> function specs -> CSE -> target-language strings
    targets/      strings -> Jinja2 templates (templates/<target>/) -> (filename, text) pairs

The public names below are imported on first use: ``import symkin`` imports no SymPy, so that
the ``symkin`` command (``symkin._startup``) decides how its imports run, and a program that
imports symkin keeps its own settings.
"""

from __future__ import annotations

import importlib

from symkin.errors import SymkinError

__version__ = "0.1.0"

# public name -> the module that defines it
_LAZY = {
    "KinematicModel": "symkin.derivation",
    "derive": "symkin.derivation",
    "Robot": "symkin.description",
    "list_presets": "symkin.description",
    "load_robot": "symkin.load",
}

__all__ = [
    "KinematicModel",
    "Robot",
    "SymkinError",
    "derive",
    "list_presets",
    "load_robot",
    "__version__",
]


def __getattr__(name: str) -> object:
    if name not in _LAZY:
        raise AttributeError(f"module 'symkin' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value  # the next look-up is an ordinary attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
