"""A standard wheel on a fixed axle: it rolls and does not slip sideways."""

from __future__ import annotations

from symkin.wheels.kind import WheelKind, WheelType

__all__ = ["FixedWheel"]


class FixedWheel(WheelKind):
    """The defaults of ``WheelKind``: no roller, no offset, no steering."""

    type = WheelType.FIXED
