"""The order in which a sum's terms are printed, computed once per sum.

SymPy's code printers sort the terms of every sum they print (``as_ordered_terms``: most of
the printing time). The same sums are printed by several functions (the direct and the
prepared variants) and by several targets, so the order is memoised per (sum, order), shared
by every printer that mixes in ``OrderedTerms``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

__all__ = ["OrderedTerms", "ordered_terms"]


@lru_cache(maxsize=1 << 16)
def ordered_terms(expr: sp.Expr, order: str | None) -> tuple[sp.Expr, ...]:
    """``expr.as_ordered_terms(order)``, memoised."""
    return tuple(expr.as_ordered_terms(order=order))


class OrderedTerms:
    """Printer mixin: ``_as_ordered_terms`` through ``ordered_terms`` (the orders 'old' and
    'none' as SymPy's printer does them)."""

    def _as_ordered_terms(self, expr: sp.Expr, order: str | None = None) -> list[sp.Expr]:
        order = order or self.order  # type: ignore[attr-defined]
        if order in ("old", "none"):
            return super()._as_ordered_terms(expr, order)  # type: ignore[misc]
        return list(ordered_terms(expr, order))
