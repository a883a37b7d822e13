"""The ``[physics]`` and ``[wheels.physics]`` tables of a description: physical quantities
(SI units, numbers or expressions over the parameters) and the Swedish wheels' contact model.
"""

from __future__ import annotations

import math
from typing import Any

import sympy as sp

from symkin.description.domain import numeric
from symkin.description.fields import Context
from symkin.description.schema import SwedishContact

__all__ = ["parse_robot_physics", "parse_wheel_physics", "ROBOT_PHYSICS_KEYS",
           "WHEEL_PHYSICS_KEYS"]

WHEEL_PHYSICS_KEYS = {"mass", "width", "rollers", "roller_radius", "inertia"}
ROBOT_PHYSICS_KEYS = {"mass", "inertia_z", "com_height", "friction", "footprint_length",
                      "footprint_width", "timestep", "servo_gain", "steer_gain", "armature",
                      "torque_limit"}

_NON_NEGATIVE = {"com_height"}  # physical quantities that may be zero; the others are positive
_WHOLE = {"rollers"}  # counts
# bounds beyond positivity, (low, high) inclusive: a simulator step the 0.01 s control tick
# can hold, and a roller count MuJoCo builds in reasonable time
_BOUNDS = {"timestep": (1e-5, 0.01), "rollers": (2, 64), "friction": (1e-3, 10.0)}


def _parse_numbers(
    ctx: Context, raw: Any, where: str, names: dict[str, sp.Expr], allowed: set[str]
) -> dict[str, sp.Expr]:
    """A table of physical quantities (SI units): positive numbers (or expressions over the
    parameters, positive at their nominal values); ``com_height`` may be 0; counts are whole."""
    table = ctx.table(raw, where)
    ctx.keys(table, allowed, where)
    out = {}
    for key, raw_value in table.items():
        value = ctx.expression(raw_value, f"{where}.{key}", names)
        number = numeric(value, ctx.nominal)
        assert isinstance(number, float)  # ctx.expression checked it
        if key in _WHOLE and not (number == int(number) and number >= 2):
            raise ctx.fail(f"{where}.{key}", f"must be a whole number of at least 2, got "
                           f"{number:g}")
        if key in _NON_NEGATIVE and not number >= 0:
            raise ctx.fail(f"{where}.{key}", f"must not be negative, got {number:g}")
        if key not in _NON_NEGATIVE and not number > 0:
            raise ctx.fail(f"{where}.{key}", f"must be positive, got {number:g}")
        low, high = _BOUNDS.get(key, (-math.inf, math.inf))
        if not low <= number <= high:
            raise ctx.fail(f"{where}.{key}", f"must be between {low:g} and {high:g}, got "
                           f"{number:g}")
        out[key] = value
    return out


def parse_robot_physics(ctx: Context, raw: Any, names: dict[str, sp.Expr]
                        ) -> tuple[dict[str, sp.Expr], SwedishContact]:
    """The ``[physics]`` table: its quantities, and ``swedish_contact`` (text: "rollers",
    the default, or "ideal")."""
    table = dict(ctx.table(raw, "physics"))
    ctx.keys(table, ROBOT_PHYSICS_KEYS | {"swedish_contact"}, "physics")
    contact = SwedishContact.ROLLERS
    if "swedish_contact" in table:
        contact = ctx.choice(ctx.text(table, "swedish_contact", "physics"), SwedishContact,
                             "physics.swedish_contact", "Swedish wheel contact")
        del table["swedish_contact"]
    return _parse_numbers(ctx, table, "physics", names, ROBOT_PHYSICS_KEYS), contact


def parse_wheel_physics(ctx: Context, raw: Any, where: str, names: dict[str, sp.Expr]
                        ) -> dict[str, sp.Expr]:
    """A wheel's ``physics`` table (``where`` names it in errors)."""
    return _parse_numbers(ctx, raw, where, names, WHEEL_PHYSICS_KEYS)
