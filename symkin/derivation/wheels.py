"""The constraint rows of one wheel, as its kind writes them (``symkin.wheels``), and the
wheels the derivation adds: a declared steering input's virtual wheel.

Rows are (1, 3) matrices over the body twist xi = [vx, vy, omega]: rolling a . xi = r phi_dot
(m/s), sliding b . xi = 0.
"""

from __future__ import annotations

import sympy as sp

from symkin.description.schema import SteeringInput, Wheel, WheelType
from symkin.wheels import axle_angle  # physics.layout reads it here (re-export)

__all__ = ["axle_angle", "rolling_row", "sliding_row", "contact_components", "virtual_wheel"]


def rolling_row(wheel: Wheel, misaligned: bool = True, steer: sp.Expr | None = None
                ) -> sp.Matrix:
    """Row a with a . xi = r phi_dot (the wheel's tangential speed, m/s), shape (1, 3).

    ``steer`` overrides the steering symbol of a steered wheel (e.g. 0 for its nominal frame).
    """
    return wheel.kind.rolling_row(wheel, misaligned, steer)


def sliding_row(wheel: Wheel, misaligned: bool = True, steer: sp.Expr | None = None
                ) -> sp.Matrix:
    """Row b with b . xi = 0 (no side slip) of a wheel that has one, shape (1, 3); ValueError
    for a wheel without (castor, Swedish)."""
    return wheel.kind.sliding_row(wheel, misaligned, steer)


def virtual_wheel(steering: SteeringInput) -> Wheel:
    """The steered wheel whose angle a declared steering input is: at (x, y), rolling along
    the body x axis at angle 0, no misalignment, not driven (it exists only in the model)."""
    return Wheel(
        name=steering.name, type=WheelType.STEERED, label=steering.latex, x=steering.x,
        y=steering.y, alpha=sp.Integer(0), l=sp.sqrt(steering.x**2 + steering.y**2),
        beta=sp.pi / 2, radius=sp.Integer(1), gamma=sp.Integer(0), offset=sp.Integer(0),
        driven=False, delta=sp.Integer(0), steer=steering.symbol, steer_limit=steering.limit,
        position_form="cartesian")


def contact_components(wheel: Wheel, twist: sp.Matrix) -> tuple[sp.Expr, sp.Expr]:
    """Contact-point velocity of a steered wheel in its own frame at steering angle 0
    (misalignment included): (along the rolling direction, along the axle), m/s.

    The steering angle that satisfies the sliding constraint is atan(v_perp / v_par) and the
    wheel's rolling speed is then v_par cos(steer) + v_perp sin(steer).
    """
    v_par = (rolling_row(wheel, steer=sp.Integer(0)) * twist)[0]
    v_perp = (sliding_row(wheel, steer=sp.Integer(0)) * twist)[0]
    return sp.expand(v_par), sp.expand(v_perp)
