"""MJCF target: ``<robot>.xml``, the robot as a MuJoCo model at its nominal parameters
(misalignments included, mounted physically), for the physics simulation and for users'
own tools. Needs no MuJoCo to write (``symkin.physics.mjcf``); ``symkin check`` loads it."""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.physics.mjcf import mjcf_xml

__all__ = ["render"]


def render(model: KinematicModel) -> list[tuple[str, str]]:
    """[(file name, text)] of the MJCF model."""
    return [(f"{model.robot.name}.xml", mjcf_xml(model))]
