"""A steered standard wheel: its plane turns by a steering angle, its own input (a swerve
module, ``steer_input``) or an expression of declared steering inputs (``steer_angle``,
e.g. exact Ackermann geometry); it rolls and does not slip sideways."""

from __future__ import annotations

import sympy as sp

from symkin.wheels.kind import Steering, WheelGeometry, WheelKind, WheelTable, WheelType

__all__ = ["SteeredWheel"]


class SteeredWheel(WheelKind):
    type = WheelType.STEERED
    steers = True

    def steering(self, table: WheelTable) -> Steering:
        if table.has("steer_angle"):
            for key in ("steer_input", "steer_limit"):
                if table.has(key):
                    raise table.fail(key, "a wheel with a steer_angle follows declared "
                                     "steering inputs (their limit is in [steering])")
            coupling = table.steering_expression("steer_angle")
            if not any(coupling.has(s) for s in table.inputs()):
                raise table.fail("steer_angle", "uses no declared steering input "
                                 "([steering.<name>]); give steer_input for a wheel steered "
                                 "on its own")
            return Steering(coupling=coupling)
        steer = sp.Symbol(table.new_name("steer_input", f"steer_{table.name}"), real=True)
        limit = None
        if table.has("steer_limit"):  # a number (the firmware compares with it)
            limit = table.number("steer_limit")
            if not limit.is_positive:
                raise table.fail("steer_limit", "must be a positive angle")
        return Steering(steer=steer, limit=limit)

    def shift(self, wheel: WheelGeometry, misaligned: bool, steer: sp.Expr | None) -> sp.Expr:
        angle = wheel.steering if steer is None else steer
        return angle + super().shift(wheel, misaligned, steer)
