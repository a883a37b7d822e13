"""A castor: a wheel that swivels freely about a vertical axis at offset d from its contact.

In this framework it constrains nothing (its swivel angle follows whatever the body does), so
it has no rolling or sliding row and cannot be driven.
"""

from __future__ import annotations

import sympy as sp

from symkin.wheels.kind import WheelBody, WheelGeometry, WheelKind, WheelTable, WheelType

__all__ = ["CastorWheel"]


class CastorWheel(WheelKind):
    type = WheelType.CASTOR
    slides = False
    constrains = False
    not_driven = "a castor wheel cannot be driven in this framework"
    body = WheelBody.BALL  # its swivel and spin are free: physically, a frictionless ball

    def offset(self, table: WheelTable) -> sp.Expr:
        """:math:`d` (m), required."""
        return table.expression("offset")

    def own_values(self, wheel: WheelGeometry) -> tuple[tuple[str, sp.Expr, str], ...]:
        return (("offset", wheel.offset, "length"),)
