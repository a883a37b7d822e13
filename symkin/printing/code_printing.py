"""Two passes of SymPy's code printers done once or skipped, for speed; the output is the same.

* The order of a sum's terms: SymPy's printers sort the terms of every sum they print
  (``as_ordered_terms``: most of the printing time). The same sums are printed by several
  functions (the direct and the prepared variants), by several targets and, in the LaTeX
  documents, as parts of several entries, so the order is memoised per (sum, order) in a
  bounded cache (``TermOrder``, mixed into the LaTeX printer too).
* The real-part pass: ``CodePrinter.doprint`` first rewrites every ``re(...)`` of the
  expression (``Basic.replace``, a walk that rebuilds the tree: a fifth of the printing time).
  symkin's expressions have no ``re``; one without any is printed as it is.

Every code printer of symkin mixes in ``CodePrinting``; the LaTeX printer ``TermOrder``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

__all__ = ["CodePrinting", "TermOrder", "ordered_terms"]


@lru_cache(maxsize=1 << 16)
def ordered_terms(expr: sp.Expr, order: str | None) -> tuple[sp.Expr, ...]:
    """``expr.as_ordered_terms(order)``, memoised."""
    return tuple(expr.as_ordered_terms(order=order))


class TermOrder:
    """Printer mixin: ``_as_ordered_terms`` through ``ordered_terms`` (the orders 'old' and
    'none' as SymPy's printer does them)."""

    def _as_ordered_terms(self, expr: sp.Expr, order: str | None = None) -> list[sp.Expr]:
        order = order or self.order  # type: ignore[attr-defined]
        if order in ("old", "none"):
            return super()._as_ordered_terms(expr, order)  # type: ignore[misc]
        return list(ordered_terms(expr, order))


class CodePrinting(TermOrder):
    """Code printer mixin: ``TermOrder``, and the real-part pass only where ``re`` occurs."""

    def _handle_UnevaluatedExpr(self, expr: sp.Basic) -> sp.Basic:  # noqa: N802 (SymPy's)
        if isinstance(expr, sp.Basic) and not expr.has(sp.re):
            return expr
        return super()._handle_UnevaluatedExpr(expr)  # type: ignore[misc]
