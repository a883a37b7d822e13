"""Symbolic derivation of the unified kinematic model (usable without the CLI)."""

from symkin.derivation.model import (
    POSE,
    POSE_DOT,
    TWIST,
    ForwardSolution,
    KinematicModel,
    derive,
    rotation,
)
from symkin.derivation.staged import Staged, Term
from symkin.derivation.structure import StructuralClass

__all__ = [
    "POSE",
    "POSE_DOT",
    "TWIST",
    "ForwardSolution",
    "KinematicModel",
    "Staged",
    "StructuralClass",
    "Term",
    "derive",
    "rotation",
]
