"""Where a robot's model is defined: the checks every set of parameter values must pass.

One implementation, used wherever parameter values come from: the description's nominal
values (at load time), ``--set NAME=VALUE`` options, ``[calibration]`` values, and the random
samples of ``symkin check`` (which draws only inside this domain). A description or an option
whose values fail here is refused with a line naming the field; values that pass give a model
whose every wheel has a finite, real geometry of sane size.

Limits (SI units): lengths within ``LENGTH_LIMIT`` m, radii at least ``MIN_RADIUS`` m, angles
within ``ANGLE_LIMIT`` rad (±720°), misalignments below 90°, steering limits in (0°, 180°], and
Swedish rollers at least ``symkin.wheels.ROLLER_MARGIN`` rad away from the wheel axis (the
roller factor 1/cos(gamma) is at most 1/sin(ROLLER_MARGIN), about 1000): each wheel kind
checks its own fields (``WheelKind.own_values``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import sympy as sp

from symkin.description.expressions import MAX_MAGNITUDE
from symkin.description.schema import Parameter, Robot, Wheel

__all__ = ["domain_problems", "numeric", "LENGTH_LIMIT", "MIN_RADIUS", "ANGLE_LIMIT",
           "parameter_problem"]

LENGTH_LIMIT = 1e4
MIN_RADIUS = 1e-6
ANGLE_LIMIT = 4 * math.pi
ORIGIN_TOLERANCE = 1e-9  # m: a Cartesian wheel this close to the origin has no direction


def numeric(expr: sp.Expr, values: Mapping[sp.Symbol, object]) -> float | str:
    """The value of ``expr`` at ``values`` as a float, or what is wrong with it (a message)."""
    value = sp.sympify(expr).xreplace(values)
    if value.free_symbols:
        return "depends on " + ", ".join(sorted(s.name for s in value.free_symbols))
    if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        return "is undefined or infinite"
    re_part, im_part = value.evalf(20).as_real_imag()
    if not (re_part.is_Number and im_part.is_Number):
        return "cannot be evaluated"
    if im_part != 0 and abs(float(im_part)) > 1e-15 * max(1.0, abs(float(re_part))):
        return "is not real (the square root of a negative number?)"
    number = float(re_part)
    if not math.isfinite(number) or abs(number) > MAX_MAGNITUDE:
        return "is too large"
    return number


def _length(value: float, what: str = "a length") -> str | None:
    if abs(value) > LENGTH_LIMIT:
        return f"{value:g} m is not {what} a wheeled robot has (at most {LENGTH_LIMIT:g} m)"
    return None


def _angle(value: float) -> str | None:
    if abs(value) > ANGLE_LIMIT:
        return f"{value:g} rad is beyond ±720° (write angles within ±2 pi)"
    return None


def parameter_problem(p: Parameter, value: float) -> str | None:
    """What is wrong with ``value`` for parameter ``p`` (its own rules, not the wheels')."""
    if p.misalignment_of is not None and not abs(value) < math.pi / 2:
        return f"{math.degrees(value):g} deg: a misalignment must be below 90 deg"
    if p.symbol.is_positive and not value > 0:
        return f"must be positive, got {value:g}" + (f" {p.unit}" if p.unit else "")
    if p.unit == "m":
        return _length(value)
    if p.unit == "rad":
        return _angle(value)
    return None


def _wheel_problems(w: Wheel, where: str, values: Mapping[sp.Symbol, object]
                    ) -> list[tuple[str, str]]:
    problems: list[tuple[str, str]] = []

    def value_of(key: str, expr: sp.Expr) -> float | None:
        v = numeric(expr, values)
        if isinstance(v, str):
            problems.append((f"{where}.{key}", v))
            return None
        return v

    if w.position_form == "cartesian":
        x, y = value_of("x", w.x), value_of("y", w.y)
        for key, v in (("x", x), ("y", y)):
            if v is not None and _length(v):
                problems.append((f"{where}.{key}", _length(v)))
        exact_origin = w.x == 0 and w.y == 0
        if x is not None and y is not None and not exact_origin and math.hypot(x, y) < \
                ORIGIN_TOLERANCE:
            problems.append((f"{where}.x", "the wheel is at the origin, where beta (measured "
                             "from the line to the wheel) is undefined: write x = 0 and y = 0 "
                             "(beta is then the absolute angle of the axle), or give "
                             "alpha and l"))
    else:
        length, alpha = value_of("l", w.l), value_of("alpha", w.alpha)
        if length is not None:
            if length < 0:
                problems.append((f"{where}.l", f"must not be negative, got {length:g} m "
                                 "(turn alpha by pi instead)"))
            elif _length(length):
                problems.append((f"{where}.l", _length(length)))
        if alpha is not None and _angle(alpha):
            problems.append((f"{where}.alpha", _angle(alpha)))
    beta = value_of("beta", w.beta)
    if beta is not None and _angle(beta):
        problems.append((f"{where}.beta", _angle(beta)))
    radius = value_of("radius", w.radius)
    if radius is not None:
        if not radius >= MIN_RADIUS:
            problems.append((f"{where}.radius", f"must be positive (at least {MIN_RADIUS:g} m), "
                             f"got {radius:g} m"))
        elif _length(radius, "a radius"):
            problems.append((f"{where}.radius", _length(radius, "a radius")))
    checks = {"angle": _angle, "length": _length}
    for key, expr, quantity in w.kind.own_values(w):
        v = value_of(key, expr)
        problem = None if v is None else checks[quantity](v) or w.kind.value_problem(key, v)
        if problem:
            problems.append((f"{where}.{key}", problem))
    if w.steer_limit is not None:
        limit = value_of("steer_limit", w.steer_limit)
        if limit is not None and not 0 < limit <= math.pi:
            problems.append((f"{where}.steer_limit", f"{math.degrees(limit):g} deg: must be an "
                             "angle in (0, 180] deg"))
    return problems


def domain_problems(robot: Robot, values: Mapping[sp.Symbol, object] | None = None
                    ) -> list[tuple[str, str]]:
    """(field, what is wrong) for each check ``values`` fail (symbol -> number; default: the
    nominal values with misalignments), in the description's order."""
    values = robot.nominal(misaligned=True) if values is None else values
    problems: list[tuple[str, str]] = []
    for p in robot.parameters:
        v = numeric(p.value if p.symbol not in values else values[p.symbol], {})
        where = f"parameters.{p.name}" if p.misalignment_of is None else \
            f"wheels ({p.misalignment_of}).delta"
        if isinstance(v, str):
            problems.append((where, v))
            continue
        problem = parameter_problem(p, v)
        if problem:
            problems.append((where, problem))
    if problems:  # the wheels' checks would only repeat them
        return problems
    numbers = {s: sp.Float(v, 30) if not isinstance(v, sp.Basic) else v
               for s, v in values.items()}
    for index, w in enumerate(robot.wheels):
        problems += _wheel_problems(w, f"wheels[{index}] ({w.name})", numbers)
    return problems
