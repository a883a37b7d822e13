"""A Swedish (omni, mecanum) wheel: a fixed wheel whose rollers, at angle gamma to the wheel
plane, let it slip along their axes; it has no sliding constraint, and its rolling row is
divided by cos gamma."""

from __future__ import annotations

import math

import sympy as sp

from symkin.wheels.kind import WheelBody, WheelGeometry, WheelKind, WheelType

__all__ = ["SwedishWheel", "ROLLER_MARGIN"]

# rollers at least this far (rad) from the wheel axis: the roller factor 1/cos(gamma) is at
# most 1/sin(ROLLER_MARGIN), about 1000
ROLLER_MARGIN = 1e-3


class SwedishWheel(WheelKind):
    type = WheelType.SWEDISH
    slides = False
    has_rollers = True
    body = WheelBody.ROLLERS

    def own_values(self, wheel: WheelGeometry) -> tuple[tuple[str, sp.Expr, str], ...]:
        return (("gamma", wheel.gamma, "angle"),)

    def value_problem(self, key: str, value: float) -> str | None:
        if abs(math.cos(value)) < math.sin(ROLLER_MARGIN):
            return (f"{math.degrees(value):g} deg: the rollers are (numerically) parallel to "
                    "the wheel axis, so the wheel gives no traction (keep |gamma| at most "
                    f"{90 - math.degrees(ROLLER_MARGIN):.2f} deg)")
        return None

    def rolling_direction(self, wheel: WheelGeometry, a: sp.Expr, b: sp.Expr
                          ) -> tuple[sp.Expr, sp.Expr]:
        if wheel.gamma != 0:
            return sp.expand(a / sp.cos(wheel.gamma)), sp.expand(b / sp.cos(wheel.gamma))
        return a, b
