"""Floats in the simplification passes: masked as symbols while the passes run, and every
constant part over them evaluated once at the end.

Floats (constants folded to 30 digits) are never rationalised: polynomial passes would work
over inexact reals. Each float is masked by a ``FloatMask``, the same symbol for the same float
(so that cached results apply across calls) without a table that grows for the life of the
process: the mask carries its float. At the end each maximal constant part is evaluated in
mpmath, where a sum that cancels to below 10^-28 of its largest term (the resolution of
30-digit floats) is 0 and a value that close to an integer is that integer.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import mpmath
import sympy as sp

__all__ = ["FloatMask", "with_masks", "without_masks", "mask_floats", "float_value", "as_number",
           "evaluated", "rewritten", "DIGITS"]

DIGITS = 30
# a constant with floats that evaluates below this fraction of its largest term is 0 (the
# rounding of 30-digit floats); an exact constant is evaluated to 50 digits against 1e-45
_MP_ZERO = mpmath.mpf("1e-28")
_EXACT_ZERO = sp.Float("1e-45")


class FloatMask(sp.Dummy):
    """A float as an opaque symbol: equal masks for equal floats, named by value and
    precision (so the order of generators never depends on history), ``value`` the float."""

    __slots__ = ("value",)
    value: sp.Float

    def __new__(cls, value: sp.Float) -> FloatMask:
        # the index tells apart floats whose printed value is the same (not their history)
        index = hash((value._mpf_, value._prec))
        obj = super().__new__(cls, f"float_{value._prec}_{sp.sstr(value, full_prec=True)}",
                              dummy_index=index)
        obj.value = value
        return obj

    def __getnewargs_ex__(self) -> tuple[tuple[sp.Float], dict]:
        return (self.value,), {}


# SymPy orders atoms by their class's name (Basic.compare, class_key): a mask sorts exactly
# as the Dummy of the same name would, so masking never changes the order of terms
FloatMask.__name__ = "Dummy"

_mask = lru_cache(maxsize=4096)(FloatMask)  # bounded: a mask made again equals the old one


# with_masks and without_masks are memoised (bounded): the display passes mask and unmask the
# same entries several times (a term, its substituted value, the tidied entry). Both are pure
# functions of the expression, and SymPy's equality is structural (a float's precision
# included), so a cached result is the one the walk would give. Each walk visits a distinct
# subexpression once (the entries are DAGs: a sum shared by several products is one object)
@lru_cache(maxsize=8192)
def with_masks(expr: sp.Expr) -> sp.Expr:
    """``expr`` with every float as its ``FloatMask`` (memoised): what ``expr.xreplace`` of
    its floats gives, in one walk."""
    if isinstance(expr, sp.MatrixBase):
        entries = [with_masks(e) for e in expr]
        if all(new is old for new, old in zip(entries, expr)):
            return expr
        return expr.applyfunc(with_masks)
    return _masked(expr, {})[0]


def _masked(expr: sp.Basic, memo: dict[sp.Basic, tuple[sp.Basic, bool]]
            ) -> tuple[sp.Basic, bool]:
    """``expr._xreplace`` of its floats by their masks (``rewritten``)."""
    return rewritten(expr, lambda e: _mask(e) if e.is_Float else None, memo)


def rewritten(expr: sp.Basic, replace: Callable[[sp.Basic], sp.Basic | None],
              memo: dict[sp.Basic, tuple[sp.Basic, bool]]) -> tuple[sp.Basic, bool]:
    """SymPy's ``expr._xreplace`` with ``replace(node)`` (None: keep the node, rewrite its
    arguments): the new expression and whether a node below was replaced; each distinct
    subexpression once (``memo`` holds the results under ``replace`` so far). A node is
    rebuilt as ``xreplace`` rebuilds it, ``func(*args)``."""
    if expr in memo:
        return memo[expr]
    new = replace(expr)
    if new is not None:
        result = (new, True)
    else:
        args, changed = [], False
        for a in expr.args:
            if isinstance(a, sp.Basic):
                arg, below = rewritten(a, replace, memo)
                args.append(arg)
                changed |= below
            else:
                args.append(a)
        result = (expr.func(*args), True) if changed else (expr, False)
    memo[expr] = result
    return result


def _floats_of(expr: sp.Expr) -> dict[sp.Basic, sp.Basic]:
    return {s: s.value for s in expr.free_symbols if isinstance(s, FloatMask)}


@lru_cache(maxsize=8192)
def without_masks(expr: sp.Expr) -> sp.Expr:
    """``expr`` with its masked floats back; every maximal constant part over them evaluated
    once (``float_value``), so that float sums that cancel are 0, not 1e-31 (memoised)."""
    memo: dict[sp.Basic, tuple[sp.Basic, bool, bool]] = {}
    new, constant, masked = _unmasked(expr, memo)
    if not masked:
        return expr
    return _constant_value(new) if constant else new


def _unmasked(e: sp.Basic, memo: dict[sp.Basic, tuple[sp.Basic, bool, bool]]
              ) -> tuple[sp.Basic, bool, bool]:
    """``e`` with every maximal constant part below it evaluated, whether ``e`` is constant
    (then it is returned as it is, for its parent to evaluate) and whether it has a mask."""
    if e in memo:
        return memo[e]
    if e.is_Atom:
        mask = isinstance(e, FloatMask)
        result = (e, mask or not isinstance(e, sp.Symbol), mask)
    else:
        results = [_unmasked(a, memo) for a in e.args]
        masked = any(m for _, _, m in results)
        if all(constant for _, constant, _ in results):
            result = (e, True, masked)
        else:
            args = [_constant_value(a) if constant and m else a for a, constant, m in results]
            changed = any(a is not b and a != b for a, b in zip(args, e.args))
            result = (e.func(*args) if changed else e, False, masked)
    memo[e] = result
    return result


@lru_cache(maxsize=8192)
def _constant_value(e: sp.Expr) -> sp.Expr:
    """A constant part with masks as a number (``float_value``); with its floats back if it
    does not evaluate to a real number."""
    floats = _floats_of(e)
    value = float_value(e, floats)
    return e.xreplace(floats) if value is None else as_number(value)


def mask_floats(expr: sp.Expr) -> tuple[sp.Expr, dict[sp.Basic, sp.Basic]]:
    """Floats as opaque symbols (polynomial passes would otherwise work over inexact reals);
    the masked expression and the map back."""
    floats = sorted(expr.atoms(sp.Float), key=sp.default_sort_key)
    if not floats:
        return expr, {}
    masks = {f: sp.Dummy(f"float{i}") for i, f in enumerate(floats)}
    return expr.xreplace(masks), {d: f for f, d in masks.items()}

def float_value(expr: sp.Expr, floats: dict[sp.Basic, sp.Basic]) -> mpmath.mpf | None:
    """A constant (its floats possibly masked, ``floats`` maps them back) evaluated bottom up
    in mpmath with a few digits more than ``DIGITS``; a sum that cancels to below
    ``_MP_ZERO`` of its largest term (what 30-digit floats can resolve) is 0, a value that
    close to an integer is that integer. None if it does not evaluate to a real number."""
    with mpmath.workdps(DIGITS + 5):
        return _mp_value(expr, floats)


def _snapped(value: mpmath.mpf, scale: mpmath.mpf) -> mpmath.mpf:
    if abs(value) <= _MP_ZERO * scale:
        return mpmath.mpf(0)
    nearest = mpmath.nint(value)
    return nearest if nearest != 0 and abs(value - nearest) <= _MP_ZERO * scale else value


def _mp_value(expr: sp.Expr, floats: dict[sp.Basic, sp.Basic]) -> mpmath.mpf | None:
    if expr in floats or expr.is_Float:
        value = mpmath.mpf(floats.get(expr, expr)._mpf_)
        return _snapped(value, abs(value))
    if expr.is_Rational:
        return mpmath.mpf(int(expr.p)) / int(expr.q)
    if not expr.free_symbols:
        exact = _exact_value(expr)
        return None if exact is None else mpmath.mpf(exact._mpf_)
    values = [_mp_value(a, floats) for a in expr.args]
    if any(v is None for v in values):
        return None
    if expr.is_Add:
        return _snapped(mpmath.fsum(values), max(abs(v) for v in values))
    if expr.is_Mul:
        return mpmath.fprod(values)
    if expr.is_Pow:
        base, exp = values
        if base < 0 and exp != mpmath.nint(exp):
            return None
        return base**exp if base != 0 or exp > 0 else None
    value = expr.func(*[sp.Float(v, DIGITS + 5) for v in values]).evalf(DIGITS + 5)
    return mpmath.mpf(value._mpf_) if value.is_Float else None


def as_number(value: mpmath.mpf) -> sp.Expr:
    return sp.Integer(int(value)) if value == mpmath.nint(value) else sp.Float(value, DIGITS)


@lru_cache(maxsize=8192)
def _exact_value(expr: sp.Expr) -> sp.Float | None:
    """An exact constant (sqrt(5), pi/3) evaluated to a few digits more than ``DIGITS``."""
    value = expr.evalf(DIGITS + 5)
    return value if value.is_Float else None


def evaluated(expr: sp.Expr, exact: bool) -> sp.Expr:
    """A constant as one 30-digit float (0 or an integer when it cancels to rounding level,
    see ``float_value``); ``expr`` itself if it does not evaluate to a real number. An exact
    constant is evaluated to 50 digits and is 0 only below ``_EXACT_ZERO`` of its terms."""
    if exact:
        value = expr.evalf(50)
        if not value.is_Float:
            return expr
        scale = max(abs(t.evalf(50)) for t in sp.Add.make_args(expr))
        return sp.Integer(0) if abs(value) <= _EXACT_ZERO * scale else sp.Float(value, DIGITS)
    value = float_value(expr, {})
    return expr if value is None else as_number(value)
