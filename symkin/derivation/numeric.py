"""Singular values, ranks and null spaces of the small float matrices the derivation checks.

The derivation tests a few constraint matrices numerically (rank of the sliding rows, the
condition of what it inverts, the motions the fixed wheels admit): a handful of rows by at most
three columns. This computes what ``numpy.linalg`` would for them, in mpmath (which SymPy
imports anyway), so that deriving a model does not import NumPy: the singular values are the
square roots of the eigenvalues of the smaller Gram matrix (A^T A or A A^T), formed exactly
from the float entries and diagonalised at ``_DPS`` digits, far beyond float64 rounding, so a
tolerance such as 1e-9 decides as it does on NumPy's singular values.
"""

from __future__ import annotations

import math

import mpmath

__all__ = ["singular_values", "null_space", "rank", "condition", "determinant", "isfinite"]

_DPS = 60  # float64 products are exact at 32 digits; the rest is margin for the eigensolver

Rows = list[list[float]]


def isfinite(rows: Rows) -> bool:
    return all(math.isfinite(x) for row in rows for x in row)


def _eigen(gram: list[list[mpmath.mpf]]) -> tuple[list[mpmath.mpf], list[list[mpmath.mpf]]]:
    """Eigenvalues (descending, negative rounding clipped to 0) and eigenvectors (one list
    per eigenvalue) of a symmetric matrix, at the working precision."""
    n = len(gram)
    values, vectors = mpmath.eigsy(mpmath.matrix(gram))
    order = sorted(range(n), key=lambda i: -values[i])
    return ([max(values[i], mpmath.mpf(0)) for i in order],
            [[vectors[r, i] for r in range(n)] for i in order])


def _gram(rows: Rows, left: bool) -> list[list[mpmath.mpf]]:
    """A A^T (``left``) or A^T A, exactly (at ``_DPS`` digits) from the float entries."""
    m = [[mpmath.mpf(x) for x in row] for row in rows]
    if left:
        return [[mpmath.fsum(a * b for a, b in zip(p, q)) for q in m] for p in m]
    columns = list(zip(*m))
    return [[mpmath.fsum(a * b for a, b in zip(p, q)) for q in columns] for p in columns]


def singular_values(rows: Rows) -> list[float]:
    """The min(m, n) singular values of the m x n matrix ``rows``, descending (finite
    entries)."""
    m, n = len(rows), len(rows[0]) if rows else 0
    if m == 0 or n == 0:
        return []
    with mpmath.workdps(_DPS):
        values, _ = _eigen(_gram(rows, left=m < n))
        return [float(mpmath.sqrt(v)) for v in values]


def null_space(rows: Rows, tol: float) -> list[list[float]]:
    """An orthonormal basis (one list per vector, n entries each) of the right null space of
    ``rows`` (m x n): the right singular vectors of the singular values at most
    ``tol * max(1, largest singular value)`` and those beyond the m rows (what
    ``numpy.linalg.svd`` returns in ``vt`` after the singular values above that tolerance)."""
    n = len(rows[0])
    with mpmath.workdps(_DPS):
        values, vectors = _eigen(_gram(rows, left=False))
        sigma = [mpmath.sqrt(v) for v in values][:min(len(rows), n)]
        cut = tol * max(1.0, float(sigma[0])) if sigma else tol
        kept = sum(1 for s in sigma if float(s) > cut)
        return [[float(x) for x in v] for v in vectors[kept:]]


def rank(rows: Rows, tol: float) -> int:
    """The number of singular values above ``tol`` (``numpy.linalg.matrix_rank(a, tol)``)."""
    return sum(1 for s in singular_values(rows) if s > tol)


def condition(rows: Rows) -> float:
    """Largest over smallest singular value (``numpy.linalg.cond``), inf when singular."""
    s = singular_values(rows)
    return s[0] / s[-1] if s[-1] > 0 else math.inf


def determinant(rows: Rows) -> float:
    """The determinant of a 1x1 or 2x2 matrix."""
    if len(rows) == 1:
        return rows[0][0]
    if len(rows) == 2:
        (a, b), (c, d) = rows
        return a * d - b * c
    raise ValueError(f"determinant() handles 1x1 and 2x2 matrices, got {len(rows)} rows")


def product(a: Rows, b: Rows) -> Rows:
    """The matrix product a b."""
    columns = list(zip(*b))
    return [[math.fsum(x * y for x, y in zip(row, col)) for col in columns] for row in a]
