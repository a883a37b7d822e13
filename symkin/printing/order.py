"""The evaluation order of a matrix-vector product, chosen by operation count.

``J# u`` (fk_local, fk_global, df/dq) can be evaluated two ways:

* form the matrix, then multiply: every entry of ``J#`` per call (what a Jacobian needs, and
  what the parameter stage prepares: ``fk_local_prepared`` is 21 operations on a mecanum
  robot);
* right to left along the product the derivation formed (``Staged.factors``): ``J# u =
  (J^T J)^-1 (J^T u) = adj(G) (J^T u) / det``, a scalar common to a factor's entries (the
  inverse determinant) applied once to the result, and ``J#`` never formed.

``product_steps`` gives the steps of both and keeps for the direct functions the one with
fewer operations after CSE; the parameter stage (printing.prepare) takes for the prepared
variants the order whose prepared form costs less (the matrix on a tie). The same choice
reaches NumPy, C and CasADi, which print the same steps.
"""

from __future__ import annotations

import sympy as sp

from symkin.derivation.staged import Staged
from symkin.printing.cse import count_ops, cse_staged, matvec_ops
from symkin.printing.spec import Block, MatVec

__all__ = ["product_steps", "right_to_left"]


def _common_factor(matrix: sp.ImmutableMatrix) -> tuple[sp.Expr, sp.ImmutableMatrix]:
    """(c, M / c) for the largest product c of symbolic factors every nonzero entry of
    ``matrix`` has (1/det of an adjugate over its determinant), else (1, matrix)."""
    common: list[sp.Expr] | None = None
    for entry in matrix:
        if entry == 0:
            continue
        factors = [f for f in sp.Mul.make_args(entry) if not f.is_number]
        common = factors if common is None else [f for f in common if f in factors]
        if not common:
            return sp.Integer(1), matrix
    if not common:
        return sp.Integer(1), matrix
    scale = sp.Mul(*common)
    rest = [sp.Mul(*[f for f in sp.Mul.make_args(e) if f not in common]) if e != 0 else e
            for e in matrix]
    return scale, sp.ImmutableMatrix(*matrix.shape, rest)


def right_to_left(staged: Staged, vector: tuple[sp.Symbol, ...]) -> Staged | None:
    """``staged.value * vector`` over the staged terms, evaluated right to left along
    ``staged.factors``; None where the derivation kept no factors."""
    if not staged.factors:
        return None
    column = sp.Matrix(vector)
    scale = sp.Integer(1)
    for factor in reversed(staged.factors):
        common, rest = _common_factor(factor)
        column = sp.Matrix(rest) * column
        scale = scale * common
    return staged.then(column.applyfunc(lambda e: sp.Mul(scale, e)))


def _ops(staged: Staged) -> int:
    assignments, entries, _ = cse_staged(staged)
    return sum(count_ops(a.expr) for a in assignments) + sum(count_ops(e) for e in entries)


def product_steps(staged: Staged, matrix: str, vector: tuple[sp.Symbol, ...],
                  bind: tuple[sp.Symbol, ...] | None = None,
                  chained: Staged | None = None) -> tuple[tuple, tuple]:
    """(direct steps, steps with the matrix formed) of ``staged.value * vector`` (bound to
    ``bind``, or the output): the second forms the matrix ``matrix`` and multiplies; the
    direct one evaluates right to left (``chained``, from ``right_to_left``) where that costs
    fewer operations after CSE."""
    formed = (Block(staged, matrix=matrix), MatVec(matrix, vector, bind))
    if chained is None:
        return formed, formed
    if _ops(chained) < _ops(staged) + matvec_ops(list(staged.value), staged.shape[1]):
        return (Block(chained, bind=bind),), formed
    return formed, formed
