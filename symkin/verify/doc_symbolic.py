"""Symbolic equality of a document's equation where it is cheap: both sides exact matrices
(written out, or the model's J, C_1, Sigma, B), every entry's difference small enough to
expand (``SYMBOLIC_OPS`` operations, ``SYMBOLIC_TERMS`` terms once multiplied out, exponents
up to 8) and 0 once expanded. Anything else is left to the numeric check at the samples."""

from __future__ import annotations

import sympy as sp

from symkin.verify.doc_model import OUTPUTS, RobotState, model_quantity
from symkin.verify.doc_options import Conventions
from symkin.verify.latex_math import Item

__all__ = ["SYMBOLIC_OPS", "SYMBOLIC_TERMS", "expanded_terms", "is_small",
           "symbolically_equal", "exact_matrix"]

SYMBOLIC_OPS = 300  # a difference is expanded symbolically only below this many operations
SYMBOLIC_TERMS = 2000  # ... and this many terms once multiplied out


def expanded_terms(expr: sp.Basic) -> int:
    """An upper bound of the terms ``expand`` makes of ``expr`` (a product of sums multiplies
    out, a power of a sum is a product of it)."""
    if isinstance(expr, sp.Add):
        return sum(expanded_terms(a) for a in expr.args)
    if isinstance(expr, sp.Mul):
        out = 1
        for a in expr.args:
            out *= expanded_terms(a)
            if out > SYMBOLIC_TERMS:
                return out
        return out
    if isinstance(expr, sp.Pow) and expr.args[1].is_Integer and expr.args[1] > 0:
        return expanded_terms(expr.args[0]) ** min(int(expr.args[1]), 64)
    if expr.args and max(expanded_terms(a) for a in expr.args) > SYMBOLIC_TERMS:
        return SYMBOLIC_TERMS + 1  # a function of a large argument
    return 1


def is_small(expr: sp.Basic) -> bool:
    """Cheap to expand: small exponents, few operations, few terms once multiplied out."""
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Pow):
            exponent = node.args[1]
            if not (exponent.is_Rational and abs(exponent) <= 8):
                return False
    return sp.count_ops(expr) <= SYMBOLIC_OPS and expanded_terms(expr) <= SYMBOLIC_TERMS


def symbolically_equal(state: RobotState, kind: str, sides: list, options: list,
                       conventions: Conventions) -> bool:
    """Both sides as exact matrices when they are small and bind nothing (matrix equations of
    J, Sigma, C_1, B and entries of them, in the document's ``conventions``), and every
    entry's expanded difference is 0."""
    if kind in OUTPUTS or kind in ("coupling", "effective_track"):
        return False
    subs: dict[sp.Symbol, sp.Expr] = {}
    for symbols, expr in options:
        for s in symbols:
            subs[s] = expr
    definitions = {}
    for d in state.definitions:
        definitions[d.symbol] = d.expr.xreplace(definitions)
    matrices = []
    for _, items in sides:
        m = exact_matrix(state, items, conventions)
        if m is None:
            return False
        matrices.append(m.xreplace(definitions).xreplace(subs))
    first = matrices[0]
    for m in matrices[1:]:
        if m.shape != first.shape:
            return False
        for a, b in zip(first, m):
            difference = sp.Add(a, -b)
            if not is_small(difference):
                return False
            with sp.evaluate(True):
                if sp.expand(difference.doit()) != 0:
                    return False
    return True


def exact_matrix(state: RobotState, items: list[Item], conventions: Conventions
                 ) -> sp.Matrix | None:
    """The product of ``items`` as one SymPy matrix, if it is exact (matrices written out and
    the model's J, C_1, Sigma, B as the conventions read them); else None."""
    maps = None if conventions.identity else \
        conventions.maps(len(state.model.inputs), lambda e: e, sp.Matrix)
    out = None
    scale = sp.Integer(1)
    for item in items:
        if item.kind == "scalar":
            scale = scale * item.value
            continue
        if item.post:
            return None
        if item.kind == "matrix":
            m = sp.Matrix([[e for e, _ in row] for row in item.value])
        elif item.kind == "named" and item.value in ("J", "C1", "Sigma", "B"):
            m = sp.Matrix(model_quantity(state.model, item.value))
            if maps is not None:
                m = conventions.transform(item.value, m, maps)
        else:
            return None
        if out is None:
            out = m
        elif out.cols == m.rows:
            out = out * m
        else:
            return None
    if out is None:
        out = sp.Matrix([[1]])
    return out * scale
