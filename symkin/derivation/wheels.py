"""The rolling and sliding constraint rows of one wheel (Siegwart et al., ch. 3).

With the wheel at (x, y) = l (cos alpha, sin alpha) and its plane at the absolute angle
psi = alpha + beta (+ steering angle) (+ misalignment delta), the table of framework.md reads

    rolling (standard):  [ sin psi, -cos psi, -(x cos psi + y sin psi)] . xi = r phi_dot
    sliding (standard):  [ cos psi,  sin psi,   x sin psi - y cos psi ] . xi = 0
    rolling (Swedish):   [ sin phi, -cos phi, -(x cos phi + y sin phi)] . xi = r phi_dot cos gamma,
                         phi = psi + gamma

since l cos(beta) = x cos psi + y sin psi and l sin(beta) = x sin psi - y cos psi. Working in
(x, y, psi) avoids atan2/sqrt in the rows: for the mecanum wheels alpha cancels exactly.
Misalignment enters as psi0 + delta, expanded with exact sin/cos of the nominal angle.
"""

from __future__ import annotations

import sympy as sp

from symkin.description.expressions import compact_constant
from symkin.description.schema import SteeringInput, Wheel, WheelType

__all__ = ["plane_angle", "sin_cos", "rolling_row", "sliding_row", "contact_components",
           "fold_constants", "virtual_wheel"]


def fold_constants(expr: sp.Expr) -> sp.Expr:
    """Trigonometry of constant angles that SymPy leaves unevaluated (``cos(5 pi/18)``) as
    30-digit floats, so that ``L (cos(5 pi/18) cos(41 pi/18) + sin(5 pi/18)^2)`` reads ``1.0 L``;
    exact values (``sin(pi/3) = sqrt(3)/2``) stay exact."""
    atoms = [f for f in expr.atoms(sp.sin, sp.cos, sp.tan, sp.atan, sp.atan2) if f.is_number]
    return expr.xreplace({f: sp.Float(f.evalf(30), 30) for f in atoms}) if atoms else expr


def plane_angle(wheel: Wheel) -> sp.Expr:
    """Nominal absolute angle psi0 = alpha + beta of the wheel plane (steer 0, delta 0), rad."""
    return wheel.alpha + wheel.beta


def sin_cos(angle0: sp.Expr, shift: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(sin, cos) of angle0 + shift, with the trigonometry of angle0 evaluated exactly."""
    s0, c0 = compact_constant(sp.sin(angle0)), compact_constant(sp.cos(angle0))
    if shift == 0:
        return s0, c0
    return s0 * sp.cos(shift) + c0 * sp.sin(shift), c0 * sp.cos(shift) - s0 * sp.sin(shift)


def _shift(wheel: Wheel, misaligned: bool, steer: sp.Expr | None) -> sp.Expr:
    shift: sp.Expr = sp.Integer(0)
    if wheel.type is WheelType.STEERED:
        shift += wheel.steering if steer is None else steer
    if misaligned:
        shift += wheel.delta
    return shift


def rolling_row(wheel: Wheel, misaligned: bool = True, steer: sp.Expr | None = None
                ) -> sp.Matrix:
    """Row a with a . xi = r phi_dot (the wheel's tangential speed, m/s), shape (1, 3).

    ``steer`` overrides the steering symbol of a steered wheel (e.g. 0 for its nominal frame).
    """
    angle0 = plane_angle(wheel) + wheel.gamma
    s, c = sin_cos(angle0, _shift(wheel, misaligned, steer))
    a, b = s, -c
    if wheel.type is WheelType.SWEDISH and wheel.gamma != 0:
        a, b = sp.expand(a / sp.cos(wheel.gamma)), sp.expand(b / sp.cos(wheel.gamma))
    # -(x cos phi + y sin phi) / cos gamma, written over a and b so CSE shares them
    return sp.Matrix([[a, b, wheel.x * b - wheel.y * a]]).applyfunc(fold_constants)


def sliding_row(wheel: Wheel, misaligned: bool = True, steer: sp.Expr | None = None
                ) -> sp.Matrix:
    """Row b with b . xi = 0 (no side slip) of a fixed or steered standard wheel, shape (1, 3)."""
    if wheel.type not in (WheelType.FIXED, WheelType.STEERED):
        raise ValueError(f"wheel {wheel.name} ({wheel.type.value}) has no sliding constraint")
    s, c = sin_cos(plane_angle(wheel), _shift(wheel, misaligned, steer))
    return sp.Matrix([[c, s, wheel.x * s - wheel.y * c]]).applyfunc(fold_constants)


def virtual_wheel(steering: SteeringInput) -> Wheel:
    """The steered wheel whose angle a declared steering input is: at (x, y), its plane along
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
