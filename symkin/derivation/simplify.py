"""Targeted simplification of small matrix entries (never a general simplify on large trees)."""

from __future__ import annotations

import sympy as sp

__all__ = ["tidy", "tidy_matrix", "fewer_ops"]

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


def fewer_ops(expr: sp.Expr, limit: int = 40) -> sp.Expr:
    """``trigsimp`` of a small trigonometric entry when it saves operations (for code, not
    for display): cos(s) + sin(s) tan(s) -> 1/cos(s). Large entries are left alone."""
    ops = sp.count_ops(expr)
    if ops > limit or not expr.has(sp.sin, sp.cos, sp.tan):
        return expr
    # trigsimp misses identities in compound angles (s + delta): simplify over stand-ins
    angles = sorted(_angles(expr), key=sp.default_sort_key)
    stand_ins = {a: sp.Dummy(f"a{i}", real=True) for i, a in enumerate(angles)}
    simpler = sp.trigsimp(expr.xreplace(stand_ins)).xreplace(
        {d: a for a, d in stand_ins.items()})
    # a phase shift (cos d - sqrt(3) sin d -> 2 cos(d + pi/3)) saves operations locally but
    # breaks the sharing of sin d, cos d between entries: only keep rewrites over the same angles
    if _angles(simpler) <= set(angles) and sp.count_ops(simpler) < ops:
        return simpler
    return expr
