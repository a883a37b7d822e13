"""``sympy.expand`` of the sums of products the display passes expand, without its hint machinery.

``sp.expand`` walks the tree once per hint (power_base, power_exp, log, multinomial, mul) and
then repeats mul and multinomial until nothing changes: on the entries of a 40-wheel omni (a
40-term sum times sin(theta), plus the same times cos(theta)) that is most of the time of a
tidy pass. Where every leaf of the sum-and-product tree is one on which each of those hints
does nothing, expanding is only distributing products over sums, and the result is the
canonical sum of the distributed products: ``Add(*[Mul(*factors) ...])`` builds that same
canonical form directly.

A leaf qualifies (``_inert``) when it is a symbol (a masked float too), an exact number
(an integer, a rational, pi), sin/cos/tan of a symbol, a symbol (or such a call) to an integer
power, or a positive rational to a rational power (sqrt(5)). Anything else (a float, whose
products depend on the order of rounding; a power of a sum; a sum in a denominator; a
function of a sum) sends the whole expression to ``sp.expand``. tests/derivation/test_expansion.py
compares both on every expansion of the presets' and the stress robots' LaTeX displays.
"""

from __future__ import annotations

import sympy as sp

from symkin.derivation.measure import TRIG

__all__ = ["expand"]


def _inert(leaf: sp.Basic) -> bool:
    """A leaf that every ``sp.expand`` hint leaves as it is (see the module docstring)."""
    if leaf.is_Symbol or leaf.is_Rational or leaf.is_NumberSymbol:
        return True
    if isinstance(leaf, TRIG):
        return leaf.args[0].is_Symbol
    if leaf.is_Pow:
        base, exp = leaf.args
        if exp.is_Integer:
            return base.is_Symbol or (isinstance(base, TRIG) and base.args[0].is_Symbol)
        return base.is_Rational and base.is_positive and exp.is_Rational
    return False


def _distributed(expr: sp.Expr) -> list[tuple[sp.Expr, ...]] | None:
    """The terms of ``expr`` distributed, each as its factors; None if a leaf is not inert."""
    if expr.is_Add:
        terms: list[tuple[sp.Expr, ...]] = []
        for a in expr.args:
            part = _distributed(a)
            if part is None:
                return None
            terms += part
        return terms
    if expr.is_Mul:
        products: list[tuple[sp.Expr, ...]] = [()]
        for a in expr.args:
            part = _distributed(a)
            if part is None:
                return None
            products = [p + q for p in products for q in part]
        return products
    return [(expr,)] if _inert(expr) else None


def expand(expr: sp.Expr) -> sp.Expr:
    """``sp.expand(expr)``: by distributing products over sums when every leaf is inert,
    else by ``sp.expand`` itself. The caller bounds the size of the expansion."""
    terms = _distributed(expr)
    if terms is None:
        return sp.expand(expr)
    return sp.Add(*[sp.Mul(*factors) for factors in terms])
