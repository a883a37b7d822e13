"""Targeted simplification of small matrix entries (never a general simplify on large trees)."""

from __future__ import annotations

import sympy as sp

__all__ = ["tidy", "tidy_matrix"]

_SIMPLIFY_LIMIT = 120  # count_ops above which only cheap rational passes are used


def tidy(expr: sp.Expr) -> sp.Expr:
    """A readable form of one entry: rational functions cancelled and factored, small
    trigonometric entries through ``simplify`` (which, e.g., turns sin/cos into tan)."""
    expr = sp.sympify(expr)
    if expr.is_number:
        return sp.nsimplify(expr) if expr.is_Float else sp.radsimp(expr)
    ops = sp.count_ops(expr)
    if expr.has(sp.sin, sp.cos, sp.tan, sp.atan):
        if ops <= _SIMPLIFY_LIMIT and not expr.has(sp.atan):
            simpler = sp.simplify(expr)
            # accept only rewrites over the same angles (sin/cos -> tan), not phase shifts
            # such as cos(t) + sin(t) -> sqrt(2) sin(t + pi/4)
            if _angles(simpler) <= _angles(expr) and not simpler.has(sp.Abs, sp.sign):
                expr = simpler
        return sp.factor_terms(expr)
    expr = sp.cancel(sp.together(expr))
    if ops <= _SIMPLIFY_LIMIT:
        expr = sp.factor(expr)
    return sp.factor_terms(expr)


def _angles(expr: sp.Expr) -> set[sp.Expr]:
    return {f.args[0] for f in expr.atoms(sp.sin, sp.cos, sp.tan)}


def tidy_matrix(matrix: sp.MatrixBase) -> sp.Matrix:
    return sp.Matrix(matrix).applyfunc(tidy)
