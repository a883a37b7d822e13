"""Sizes of an expression that bound the simplification passes (symkin.derivation.simplify),
and the choice between candidate forms.

An entry is measured first (tree nodes, terms after expansion, distinct angles, generators,
bits of its rational coefficients) and only passes whose cost those measures bound run on it;
``LIMITS`` holds the bounds. Candidates are compared by operation count, then tree size, then
SymPy's canonical order, so the result depends only on the entry.
"""

from __future__ import annotations

from collections.abc import Callable

import sympy as sp

from symkin.derivation.floats import FloatMask

__all__ = ["LIMITS", "TRIG", "node_count", "expanded_terms", "atoms_of", "bits", "generators",
           "angles_of", "operations", "cheapest"]

LIMITS = {
    "nodes": 600,  # tree nodes of an entry above which it is left as it is
    "terms": 150,  # terms of an expanded numerator or denominator
    "angles": 6,  # distinct arguments of sin/cos/tan for the trigonometric passes
    "trig_nodes": 200,  # tree nodes for the trigonometric passes
    "cancel_nodes": 80,  # tree nodes of an entry with a sum in a denominator for cancel
    "generators": 32,  # symbols, function calls, radicals and floats for cancel
    "bits": 512,  # bits of the largest rational coefficient for cancel
    "factor_generators": 4,  # factor() only on polynomials this small ...
    "factor_degree": 4,
    "factor_terms": 10,
    "factor_bits": 32,
    "group_terms": 40,  # terms of an entry for the alternative groupings (per angle, linear)
    "inline_ops": 4,  # a nominal term this short is substituted into the following ones
    "number_nodes": 3000,  # a constant subexpression is expanded up to this size ...
    "number_terms": 1000,  # ... and this many terms
    "number_ops": 24,  # an exact constant still longer than this is shown as a 30-digit float
}
TRIG = (sp.sin, sp.cos, sp.tan)


def node_count(expr: sp.Basic, limit: int) -> int:
    """Nodes of ``expr``'s tree; counting stops above ``limit`` (cheap on huge trees)."""
    count, stack = 0, [expr]
    while stack:
        count += 1
        if count > limit:
            return count
        stack.extend(stack.pop().args)
    return count


def expanded_terms(expr: sp.Basic, limit: int) -> int:
    """An upper bound of the number of terms of ``expr`` expanded (numerators and
    denominators alike), capped just above ``limit``."""
    if expr.is_Add:
        return min(limit + 1, sum(expanded_terms(a, limit) for a in expr.args))
    if expr.is_Mul:
        total = 1
        for a in expr.args:
            total = min(limit + 1, total * expanded_terms(a, limit))
        return total
    if expr.is_Pow and expr.exp.is_Integer:
        base, n = expanded_terms(expr.base, limit), abs(int(expr.exp))
        if base == 1:
            return 1
        size = limit + 1 if n > 64 or base**n > limit else base**n
        # a denominator is expanded on its own: one factor of each numerator term
        return size if expr.exp > 0 or size > limit else 1
    return 1


def atoms_of(expr: sp.Basic, *types: type) -> set[sp.Basic]:
    """``expr.atoms(*types)``, the subexpressions of those types, in one walk that visits each
    distinct subexpression once (SymPy's walks the tree, a generator per level)."""
    found: set[sp.Basic] = set()
    seen: set[sp.Basic] = set()
    stack = [expr]
    while stack:
        e = stack.pop()
        if e in seen:
            continue
        seen.add(e)
        if isinstance(e, types):
            found.add(e)
        stack.extend(e.args)
    return found


def bits(expr: sp.Basic) -> int:
    return max((max(int(r.p).bit_length(), int(r.q).bit_length())
                for r in atoms_of(expr, sp.Rational)), default=0)


def generators(expr: sp.Basic) -> int:
    radicals = {p for p in atoms_of(expr, sp.Pow) if not p.exp.is_Integer}
    return len(atoms_of(expr, sp.Symbol, sp.Function, sp.Float)) + len(radicals)


def angles_of(expr: sp.Basic) -> set[sp.Expr]:
    return {f.args[0] for f in atoms_of(expr, *TRIG)}


def operations(expr: sp.Basic) -> int:
    """Arithmetic operations and function calls of ``expr`` as printed (SymPy's ``count_ops``
    is much slower): a sum or product of n arguments counts n - 1, a power, a call, a fraction
    or a negative number one; a constant part with floats counts nothing (it prints as one
    number)."""
    return _operations(expr)[0]


def _operations(expr: sp.Basic) -> tuple[int, str]:
    """(operations, kind): kind "float" (a constant with floats), "exact" or "variable"."""
    if expr.is_Atom:
        if expr.is_Float or isinstance(expr, FloatMask):
            return 0, "float"
        if expr.is_Rational:
            return int(expr.q != 1) + int(expr.p < 0), "exact"
        return 0, "variable" if isinstance(expr, sp.Symbol) else "exact"
    parts = [_operations(a) for a in expr.args]
    kinds = {kind for _, kind in parts}
    if kinds == {"float"} or kinds == {"float", "exact"}:
        return 0, "float"
    own = len(expr.args) - 1 if expr.is_Add or expr.is_Mul else 1
    return own + sum(n for n, _ in parts), "exact" if kinds == {"exact"} else "variable"


def cheapest(candidates: list[sp.Expr], angles: set[sp.Expr] | None = None,
          measure: Callable[[sp.Basic], int] = operations) -> sp.Expr:
    """The cheapest candidate (over ``angles`` only, if given; the first candidate is the
    original): fewest operations, then fewest tree nodes, then SymPy's canonical order."""
    unique = list(dict.fromkeys(candidates))
    allowed = [c for c in unique
               if angles is None or c is unique[0] or angles_of(c) <= angles]
    if len(allowed) == 1:
        return allowed[0]
    ops = [measure(c) for c in allowed]
    fewest = [c for c, n in zip(allowed, ops) if n == min(ops)]
    if len(fewest) == 1:
        return fewest[0]
    return min(fewest, key=lambda c: (node_count(c, 10**6), sp.default_sort_key(c)))

