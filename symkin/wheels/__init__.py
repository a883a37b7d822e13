"""Wheel kinds: one class per wheel type (fixed, steered, castor, Swedish), each carrying the
fields of its ``[[wheels]]`` table and their checks, its rolling and sliding rows, and the
hints (plain data) the targets and the physics read: whether it steers, slides, has rollers,
what a physical model builds for it (``WheelBody``).

A new wheel type is a ``WheelType`` member and one ``WheelKind`` subclass registered in
``KINDS``; the description's loader, its domain checks, the derivation, the targets and the
physics ask the kind (no module outside this package compares a type with a member). The
subclass sets the hints it differs in (``steers``, ``slides``, ``constrains``, ``has_rollers``,
``not_driven``, ``body``) and overrides the fields it reads (``offset``, ``steering``, ...)
and, if its rows differ, ``shift`` or ``rolling_direction``.
This package imports nothing of symkin's layers above it (description, urdf, derivation).
"""

from __future__ import annotations

from symkin.wheels.castor import CastorWheel
from symkin.wheels.fixed import FixedWheel
from symkin.wheels.kind import (
    Steering,
    WheelBody,
    WheelGeometry,
    WheelKind,
    WheelTable,
    WheelType,
    axle_angle,
    sin_cos,
)
from symkin.wheels.steered import SteeredWheel
from symkin.wheels.swedish import ROLLER_MARGIN, SwedishWheel

__all__ = ["KINDS", "kind_of", "WheelType", "WheelBody", "WheelKind", "WheelTable", "WheelGeometry",
           "Steering", "FixedWheel", "SteeredWheel", "CastorWheel", "SwedishWheel",
           "ROLLER_MARGIN", "axle_angle", "sin_cos"]

KINDS: dict[WheelType, WheelKind] = {
    kind.type: kind for kind in (FixedWheel(), SteeredWheel(), CastorWheel(), SwedishWheel())}


def kind_of(wheel_type: WheelType | str) -> WheelKind:
    """The kind of a wheel type (``Wheel.kind`` is the same for a wheel)."""
    return KINDS[WheelType(wheel_type)]
