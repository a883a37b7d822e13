"""Matrices computed through named intermediate terms.

Large closed forms (the misaligned pseudo-inverse) are never expanded into one tree: the
derivation keeps them as an ordered list of definitions ``t_k = rhs_k`` and a matrix over
those terms. This is what makes derivation fast (no general ``simplify`` on huge trees), gives
code generation its structure (CSE starts from good intermediates) and lets LaTeX print a
misaligned form as a few readable named terms.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import mpmath
import sympy as sp

from symkin.derivation.evaluate import evaluate_exprs

__all__ = ["Term", "Staged", "TermNamer", "Iterated"]


@dataclass(frozen=True)
class Term:
    """One named intermediate ``symbol = expr``. Symbol names start with '_' (never a user name)."""

    symbol: sp.Symbol
    expr: sp.Expr
    latex: str


class TermNamer:
    """Hands out term symbols with a given stem: ``_g00``, ``_det``; LaTeX names alongside."""

    def __init__(self) -> None:
        self._used: set[str] = set()

    def __call__(self, name: str, latex: str, expr: sp.Expr) -> Term:
        return Term(self.symbol(name), sp.sympify(expr), latex)

    def symbol(self, name: str) -> sp.Symbol:
        """A fresh symbol ``_name`` (``_name_2``, ... when taken): a term's, or a local that
        no term defines (the state of an ``Iterated``)."""
        base, n = f"_{name}", 1
        symbol_name = base
        while symbol_name in self._used:
            n += 1
            symbol_name = f"{base}_{n}"
        self._used.add(symbol_name)
        return sp.Symbol(symbol_name, real=True)


def _diff(matrix: sp.MatrixBase, var: sp.Symbol) -> sp.ImmutableMatrix:
    """d matrix / d var entry by entry: what ``sp.diff`` of a matrix returns, without its
    array-derivative machinery (which imports sympy.tensor on first use)."""
    return sp.ImmutableMatrix(*matrix.shape, [e.diff(var) for e in matrix])


@dataclass(frozen=True)
class Staged:
    """``value`` (a Matrix) expressed over ``terms`` (each may use the earlier ones)."""

    terms: tuple[Term, ...]
    value: sp.ImmutableMatrix
    _expanded: dict = field(default_factory=dict, compare=False, repr=False)
    # the value as a product of matrices over the same terms (value == factors[0] *
    # factors[1] * ...), where the derivation formed it so: the printing may evaluate a
    # product with a vector right to left (J# u = (J^T J)^-1 (J^T u)); () if not known
    factors: tuple[sp.ImmutableMatrix, ...] = field(default=(), compare=False, repr=False)

    @staticmethod
    def of(value: sp.MatrixBase | Sequence, terms: Iterable[Term] = ()) -> Staged:
        return Staged(tuple(terms), sp.ImmutableMatrix(value))

    @property
    def shape(self) -> tuple[int, int]:
        return self.value.shape

    def term_map(self) -> dict[sp.Symbol, sp.Expr]:
        return {t.symbol: t.expr for t in self.terms}

    def expanded(self) -> sp.ImmutableMatrix:
        """The value with every term substituted (can be large for misaligned models)."""
        if "value" not in self._expanded:
            resolved: dict[sp.Symbol, sp.Expr] = {}
            for t in self.terms:
                resolved[t.symbol] = t.expr.xreplace(resolved)
            self._expanded["value"] = self.value.xreplace(resolved)
        return self._expanded["value"]

    def subs(self, mapping: Mapping[sp.Basic, sp.Basic]) -> Staged:
        """Substitute symbols in every term and in the value (terms equal to 0 or a number are
        folded away so nominal forms stay small)."""
        folded: dict[sp.Basic, sp.Basic] = dict(mapping)
        terms: list[Term] = []
        for t in self.terms:
            expr = t.expr.xreplace(folded)
            if expr.is_number or expr.is_Symbol:
                folded[t.symbol] = expr
            else:
                terms.append(Term(t.symbol, expr, t.latex))
        return Staged(tuple(terms), sp.ImmutableMatrix(self.value.xreplace(folded)),
                      factors=tuple(f.xreplace(folded) for f in self.factors))

    def evaluate(self, values: Mapping[sp.Symbol, object], digits: int = 30) -> sp.Matrix:
        """Numerical value at ``values`` (symbol -> number) with ``digits`` significant digits
        (fixed-precision DAG evaluation: derivation.evaluate). An entry that is not real there
        is NaN."""
        steps = [(t.symbol, t.expr) for t in self.terms] + [(None, e) for e in self.value]
        out = evaluate_exprs(steps, values, digits)[len(self.terms):]
        entries = [sp.Float(v, digits) if isinstance(v, mpmath.mpf)
                   else sp.Float(v.real, digits) if v.imag == 0 else sp.nan for v in out]
        return sp.Matrix(*self.value.shape, entries)

    def then(self, value: sp.MatrixBase, extra: Iterable[Term] = ()) -> Staged:
        """A new value over these terms (plus ``extra`` terms defined after them)."""
        return Staged(self.terms + tuple(extra), sp.ImmutableMatrix(value))

    def product(self, *factors: sp.MatrixBase) -> Staged:
        """The product of ``factors`` over these terms, the factors kept (``factors``)."""
        kept = tuple(sp.ImmutableMatrix(f) for f in factors)
        value = kept[0]
        for f in kept[1:]:
            value = value * f
        return Staged(self.terms, sp.ImmutableMatrix(value), factors=kept)

    def jacobian(self, variables: Sequence[sp.Symbol], namer: TermNamer) -> Staged:
        r""":math:`\partial\,\mathrm{value} / \partial\,\mathrm{variables}` for a column-vector
        ``value``, by forward-mode differentiation through the terms (terms that do not depend
        on a variable stay opaque)."""
        if self.value.shape[1] != 1:
            raise ValueError("jacobian() needs a column vector")
        # what each term depends on, through the terms it uses: terms that do not depend on a
        # variable are skipped (a 40-wheel robot's dfdu: 40 inputs, none in the J# terms)
        depends: dict[sp.Symbol, set[sp.Symbol]] = {}
        for t in self.terms:
            symbols = t.expr.free_symbols
            depends[t.symbol] = set(symbols).union(
                *(depends[s] for s in symbols if s in depends))
        new_terms: list[Term] = []
        columns: list[sp.Matrix] = []
        for var in variables:
            derivs: dict[sp.Symbol, sp.Expr] = {}
            for t in self.terms:
                if var not in depends[t.symbol]:
                    continue
                d = sp.diff(t.expr, var)
                for s, ds in derivs.items():
                    if s in t.expr.free_symbols:
                        d += sp.diff(t.expr, s) * ds
                if d != 0:
                    if d.is_number or d.is_Symbol:
                        derivs[t.symbol] = d
                    else:
                        term = namer(f"d{t.symbol.name[1:]}_d{var.name}",
                                     r"\partial_{%s} %s" % (sp.latex(var), t.latex), d)
                        new_terms.append(term)
                        derivs[t.symbol] = term.symbol
            col = _diff(self.value, var)
            for s, ds in derivs.items():
                col += _diff(self.value, s) * ds
            columns.append(col)
        return self.then(sp.Matrix.hstack(*columns), new_terms)


@dataclass(frozen=True)
class Iterated:
    """A column computed by a fixed iteration: ``before`` (its value: the start of ``state``),
    ``count`` repetitions of ``body`` (its value: the next ``state``; its terms read the
    state, the arguments and the parameters), then ``after`` (over the final state). The
    targets print the repetitions as a loop (``note``: what they do, for its comment);
    ``unrolled`` is the same computation as one ``Staged``."""

    before: Staged
    state: tuple[sp.Symbol, ...]
    body: Staged
    count: int
    after: Staged
    note: str

    def unrolled(self, namer: TermNamer) -> Staged:
        """The repetitions one after the other (repetition k's terms renamed ``_<name>_k``,
        LaTeX ``<latex>^{(k)}``), then ``after``."""
        terms = list(self.before.terms)
        current = list(self.before.value)
        for k in range(1, self.count + 1):
            mapping: dict[sp.Basic, sp.Basic] = dict(zip(self.state, current))
            for t in self.body.terms:
                renamed = namer(f"{t.symbol.name[1:]}_{k}", f"{{{t.latex}}}^{{({k})}}",
                                t.expr.xreplace(mapping))
                mapping[t.symbol] = renamed.symbol
                terms.append(renamed)
            current = [e.xreplace(mapping) for e in self.body.value]
        final = dict(zip(self.state, current))
        terms += [Term(t.symbol, t.expr.xreplace(final), t.latex) for t in self.after.terms]
        return Staged(tuple(terms), sp.ImmutableMatrix(self.after.value.xreplace(final)))
