"""Structured inverses of small matrices (1x1 to 3x3) through named terms.

Inverting J^T J symbolically with SymPy's ``inv`` and simplifying took 296 s on the misaligned
mecanum; the explicit adjugate over named entries, cofactors and determinant takes
milliseconds and CSEs to fewer operations than SymForce's output.
"""

from __future__ import annotations

import mpmath
import sympy as sp

from symkin.derivation.evaluate import GUARD, evaluate_exprs
from symkin.derivation.measure import node_count
from symkin.derivation.staged import Staged, Term, TermNamer

__all__ = ["entry_terms", "gram", "inverse"]

# Gram entries are expanded to find sin^2 + cos^2 = 1 for at most this many rows, each entry of
# at most this many tree nodes (expanding products of large entries is unbounded)
_PYTHAGORAS_ROWS = 12
_PYTHAGORAS_NODES = 60


def _is_simple(expr: sp.Expr) -> bool:
    return expr.is_number or expr.is_Symbol


def _pythagoras(expr: sp.Expr) -> sp.Expr:
    """Replace sin(a)^2 by 1 - cos(a)^2 (a cheap, targeted trigsimp): it makes the Gram
    matrix of swerve modules constant."""
    squares = {sp.sin(f.args[0]) ** 2: 1 - sp.cos(f.args[0]) ** 2 for f in expr.atoms(sp.sin)}
    return sp.expand(expr.xreplace(squares)) if squares else expr


_CIRCLE_DIGITS = 30


def _circle_values(entries: list[sp.Expr]) -> list[list] | None:
    """The values of ``entries`` at two points that differ only in the values of their sines
    and cosines: every sin(u), cos(u) taken as an independent point on the unit circle, every
    other symbol at a fixed value its assumptions allow. None when that does not model what
    expansion does to them (a sine inside anything but sums, products and integer powers, an
    argument that expansion would rewrite, a symbol that is not a plain real)."""
    trig = set().union(*(e.atoms(sp.sin, sp.cos) for e in entries))
    arguments = sorted({f.args[0] for f in trig}, key=sp.default_sort_key)
    if not arguments or any(sp.expand(u) != u for u in arguments):
        return None

    def polynomial(e: sp.Expr) -> bool:  # sines and cosines only as polynomial variables
        if isinstance(e, (sp.sin, sp.cos)) or not e.has(sp.sin, sp.cos):
            return True
        if e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer):
            return all(polynomial(a) for a in e.args)
        return False

    if not all(polynomial(e) for e in entries):
        return None
    symbols = sorted(set().union(*(e.free_symbols for e in entries)), key=sp.default_sort_key)
    fixed: dict[sp.Basic, object] = {}
    for k, x in enumerate(symbols):
        if not x.is_real or any(getattr(x, f"is_{a}") is not None
                                for a in ("integer", "rational", "algebraic")):
            return None
        magnitude = sp.Rational(5 + 3 * k % 7, 8)  # in (1/2, 3/2), distinct
        fixed[x] = -magnitude if (x.is_negative or x.is_nonpositive) else magnitude
    out = []
    for shift in (3, 19):
        env = dict(fixed)
        with mpmath.workdps(_CIRCLE_DIGITS + GUARD):
            for k, u in enumerate(arguments):
                angle = mpmath.mpf(shift + 7 * k) / 10
                env[sp.sin(u)], env[sp.cos(u)] = mpmath.sin(angle), mpmath.cos(angle)
        out.append(evaluate_exprs([(None, e) for e in entries], env, _CIRCLE_DIGITS))
    return out


def _trigonometry_stays(a: sp.Matrix, weights: list[sp.Expr], i: int, j: int) -> bool:
    """Whether sin or cos certainly remain in ``_pythagoras(expand(sum_r w_r a_ri a_rj))``,
    decided without expanding: that expansion is a polynomial in the sines and cosines with
    sin^2 written 1 - cos^2, which is the sum's value wherever every sine and cosine is on
    the unit circle; a value that changes when only they move there is a polynomial that keeps
    some of them. False when the test does not apply or cannot tell (then one expands)."""
    rows = range(a.shape[0])
    entries = [a[r, c] for r in rows for c in (i, j)] + list(weights)
    points = _circle_values(entries)
    if points is None:
        return False
    n = 2 * len(rows)
    with mpmath.workdps(_CIRCLE_DIGITS):
        sums, scale = [], mpmath.mpf(1)
        for values in points:
            if any(not mpmath.isfinite(v) for v in values):
                return False
            products = [values[n + r] * values[2 * r] * values[2 * r + 1] for r in rows]
            scale = max([scale] + [abs(p) for p in products])
            sums.append(mpmath.fsum(products))
        # far above the rounding of the evaluation (_CIRCLE_DIGITS + GUARD digits)
        return abs(sums[0] - sums[1]) > mpmath.mpf(10) ** -20 * scale


def entry_terms(a: sp.Matrix, namer: TermNamer, stem: str, latex: str) -> Staged:
    """``a`` over one named term per non-trivial entry (``A_{ij}`` in LaTeX): products of
    entries then print as short, readable definitions."""
    terms: list[Term] = []
    out = sp.Matrix(a)
    for i in range(a.rows):
        for j in range(a.cols):
            if not _is_simple(a[i, j]):
                t = namer(f"{stem}{i}{j}", "%s_{%d%d}" % (latex, i + 1, j + 1), a[i, j])
                terms.append(t)
                out[i, j] = t.symbol
    return Staged.of(out, terms)


def gram(a_staged: Staged, namer: TermNamer, stem: str = "g", latex: str = "G",
         weights: list[sp.Expr] | None = None) -> Staged:
    """A^T W A for a staged A of shape (n, k) and the diagonal weights W (default 1), as a
    symmetric matrix over named entries."""
    a_sym = a_staged.value
    a = a_sym.xreplace(a_staged.term_map())
    k = a.shape[1]
    w = [sp.Integer(1)] * a.shape[0] if weights is None else list(weights)
    terms: list[Term] = list(a_staged.terms)
    g = sp.zeros(k, k)
    for i in range(k):
        for j in range(i, k):
            rows = range(a.shape[0])
            # the sum of products over the entry terms (CSE shares them: 189 operations for
            # the misaligned mecanum J# instead of 222 expanded), unless expanding removes the
            # trigonometry (swerve modules: sin^2 + cos^2 = 1, a constant Gram matrix); the
            # expansion is tried for a few rows only (for many it costs seconds)
            # rows of one weight summed first: one product by each weight
            expr = sum((weight * sum((a_sym[r, i] * a_sym[r, j] for r in rows if w[r] == weight),
                                     sp.Integer(0)) for weight in dict.fromkeys(w)),
                       sp.Integer(0))
            small = all(node_count(a[r, c], _PYTHAGORAS_NODES) <= _PYTHAGORAS_NODES
                        for r in rows for c in (i, j))
            if a.shape[0] <= _PYTHAGORAS_ROWS and small and \
                    not _trigonometry_stays(a, w, i, j):
                expanded = _pythagoras(sp.expand(sum((w[r] * a[r, i] * a[r, j] for r in rows),
                                                     sp.Integer(0))))
                if not expanded.has(sp.sin, sp.cos):
                    expr = expanded
            if _is_simple(expr):
                g[i, j] = g[j, i] = expr
            else:
                t = namer(f"{stem}{i}{j}", "%s_{%d%d}" % (latex, i + 1, j + 1), expr)
                terms.append(t)
                g[i, j] = g[j, i] = t.symbol
    return Staged.of(g, terms)


def inverse(m: Staged, namer: TermNamer, stem: str = "") -> Staged:
    """m^-1 for a square staged matrix of size <= 3, through cofactor and determinant terms."""
    a = m.value
    n = a.shape[0]
    if a.shape != (n, n) or n > 3:
        raise ValueError(f"inverse() handles square matrices up to 3x3, got {a.shape}")
    terms: list[Term] = []
    if n == 1:
        entry = a[0, 0]
        definition = m.term_map().get(entry)
        if definition is not None and definition.is_Pow and definition.exp == -1:
            return m.then(sp.Matrix([[definition.base]]))  # 1/(1/c) = c: no division
        return m.then(sp.Matrix([[1 / entry]]))
    if n == 2:
        cof = sp.Matrix([[a[1, 1], -a[1, 0]], [-a[0, 1], a[0, 0]]])
    else:
        cof = sp.zeros(3, 3)
        symmetric = a == a.T
        for i in range(3):
            for j in range(3):
                if symmetric and j < i:
                    cof[i, j] = cof[j, i]
                    continue
                rows = [r for r in range(3) if r != i]
                cols = [c for c in range(3) if c != j]
                minor = a[rows[0], cols[0]] * a[rows[1], cols[1]] - \
                    a[rows[0], cols[1]] * a[rows[1], cols[0]]
                expr = sp.expand((-1) ** (i + j) * minor)
                if _is_simple(expr):
                    cof[i, j] = expr
                else:
                    t = namer(f"{stem}c{i}{j}", r"C_{%d%d}" % (i + 1, j + 1), expr)
                    terms.append(t)
                    cof[i, j] = t.symbol
    det_expr = sp.expand(sum((a[0, j] * cof[0, j] for j in range(n)), sp.Integer(0)))
    if det_expr == 0:
        raise ZeroDivisionError("singular matrix")
    if _is_simple(det_expr):
        inv_det = 1 / det_expr
    else:
        det = namer(f"{stem}det", r"\Delta", det_expr)
        terms.append(det)
        inv_det = 1 / det.symbol
    return m.then(cof.T * inv_det, terms)
