"""The MJCF target against the model: one number for how far the compiled model's wheel rows
are from the derivation's (the read-back itself is ``symkin.targets.mjcf.readback``)."""

from __future__ import annotations

import math
from pathlib import Path

from symkin.derivation.model import KinematicModel
from symkin.targets.mjcf.readback import mjcf_problems, mjcf_rows, model_rows
from symkin.verify.reference import relative_error

__all__ = ["mjcf_geometry_error"]


def mjcf_geometry_error(model: KinematicModel, path: Path) -> float:
    """Relative error between the MJCF model's wheel rows and the model's; infinite when
    anything else of ``mjcf_problems`` is wrong."""
    if mjcf_problems(model, path):
        return math.inf
    return relative_error(mjcf_rows(model, path), model_rows(model))
