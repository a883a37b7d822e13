"""When an exact constant stays exact: the one rule the description's expressions and the
wheels' constraint rows share (SymPy would otherwise carry nested radicals through every
later step)."""

from __future__ import annotations

import sympy as sp

__all__ = ["compact_constant", "fold_constants", "MAX_EXACT_NODES"]

MAX_EXACT_NODES = 16  # exact constants larger than this (as a tree) become floats


def compact_constant(value: sp.Expr) -> sp.Expr:
    """A constant as a 30-digit float when its exact form is large: SymPy writes ``cos(219
    deg)`` as nested radicals of 80 operations, which every later step would carry (and
    expand); ``sqrt(3)/2`` and ``sqrt(2)/4 + sqrt(6)/4`` stay exact."""
    if not value.is_number or value.is_Rational or value.is_Float:
        return value
    nodes = 0
    for _ in sp.preorder_traversal(value):
        nodes += 1
        if nodes > MAX_EXACT_NODES:
            return sp.Float(value.evalf(30), 30)
    return value


def fold_constants(expr: sp.Expr) -> sp.Expr:
    """Trigonometry of constant angles that SymPy leaves unevaluated (``cos(5 pi/18)``) as
    30-digit floats, so that ``L (cos(5 pi/18) cos(41 pi/18) + sin(5 pi/18)^2)`` reads ``1.0 L``;
    exact values (``sin(pi/3) = sqrt(3)/2``) stay exact."""
    atoms = [f for f in expr.atoms(sp.sin, sp.cos, sp.tan, sp.atan, sp.atan2) if f.is_number]
    return expr.xreplace({f: sp.Float(f.evalf(30), 30) for f in atoms}) if atoms else expr
