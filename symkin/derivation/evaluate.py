"""High-precision numerical evaluation of model expressions, at a fixed working precision.

SymPy's ``evalf`` walks an expression as a tree (a subexpression shared by many entries is
evaluated once per occurrence) and raises the precision adaptively wherever terms cancel,
re-evaluating whole subtrees; on the expanded entries of a five-wheel misaligned pseudo-inverse
that took minutes. This evaluator walks the expression as a DAG with one value per distinct
node, in mpmath at a fixed working precision well above the digits asked for (``GUARD``
extra digits absorb the cancellation of conditioning up to 1e20). It is the reference
``symkin check`` compares every target with: it shares nothing with the printers.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

import mpmath
import sympy as sp

if TYPE_CHECKING:
    import numpy as np

__all__ = ["evaluate_exprs", "numeric_matrix", "numeric_rows", "GUARD", "FloatProgram"]

GUARD = 30  # extra decimal digits of working precision


def _heaviside(x, h0=None):
    if x > 0:
        return mpmath.mpf(1)
    if x < 0:
        return mpmath.mpf(0)
    return mpmath.mpf("0.5") if h0 is None else h0


_FUNCTIONS = {
    sp.sin: mpmath.sin,
    sp.cos: mpmath.cos,
    sp.tan: mpmath.tan,
    sp.atan: mpmath.atan,
    sp.atan2: mpmath.atan2,
    sp.exp: mpmath.exp,
    sp.log: mpmath.log,
    sp.Abs: abs,
    sp.sign: mpmath.sign,
    sp.Heaviside: _heaviside,
}


class _Evaluator:
    def __init__(self, env: Mapping[sp.Basic, object]) -> None:
        self.values: dict[sp.Basic, object] = {k: mpmath.mpf(v) if not isinstance(v, sp.Basic)
                                               else self._number(v) for k, v in env.items()}

    @staticmethod
    def _number(node: sp.Basic):
        if node.is_Integer:
            return mpmath.mpf(int(node))
        if node.is_Rational:
            return mpmath.mpf(int(node.p)) / int(node.q)
        if node.is_Float:
            return mpmath.make_mpf(node._mpf_)
        value = node.evalf(mpmath.mp.dps)  # pi, E, ... at the working precision
        if value.is_real and value.is_Float:
            return mpmath.make_mpf(value._mpf_)
        return mpmath.mpmathify(complex(value))

    def __call__(self, expr: sp.Basic):
        # iterative post-order walk: deep trees must not hit Python's recursion limit
        values = self.values
        stack = [(expr, False)]
        while stack:
            node, ready = stack.pop()
            if node in values:
                continue
            if node.is_Number or node.is_NumberSymbol:
                values[node] = self._number(node)
                continue
            if isinstance(node, sp.logic.boolalg.BooleanAtom):
                values[node] = bool(node)
                continue
            if node.is_Symbol:
                raise KeyError(f"no value for {node}")
            if not ready:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if a not in values)
                continue
            args = [values[a] for a in node.args]
            try:
                values[node] = self._apply(node, args)
            except ZeroDivisionError:  # a singular point: no number, as evalf's zoo
                values[node] = mpmath.nan
        return values[expr]

    @staticmethod
    def _apply(node: sp.Basic, args: list):
        if node.is_Add:
            return mpmath.fsum(args)
        if node.is_Mul:
            return mpmath.fprod(args)
        if node.is_Pow:
            return mpmath.power(*args)
        if node.func in _FUNCTIONS:
            return _FUNCTIONS[node.func](*args)
        if node.is_Relational:
            return _RELATIONS[type(node)](*args)
        if isinstance(node, sp.Piecewise):
            # args alternate (value, condition) in SymPy's ExprCondPair nodes
            for value, condition in args:
                if condition:
                    return value
            return mpmath.nan
        if isinstance(node, sp.core.containers.Tuple) or type(node).__name__ == "ExprCondPair":
            return tuple(args)
        # anything else: SymPy at the working precision, on numeric arguments
        numeric = node.func(*(sp.Float(a, mpmath.mp.dps) for a in args))
        return _Evaluator._number(numeric.evalf(mpmath.mp.dps))


_RELATIONS = {
    sp.StrictLessThan: lambda a, b: a < b,
    sp.LessThan: lambda a, b: a <= b,
    sp.StrictGreaterThan: lambda a, b: a > b,
    sp.GreaterThan: lambda a, b: a >= b,
    sp.Equality: lambda a, b: a == b,
    sp.Unequality: lambda a, b: a != b,
}


def evaluate_exprs(steps: Iterable[tuple[sp.Symbol | None, sp.Basic]],
                   env: Mapping[sp.Basic, object], digits: int) -> list:
    """Evaluate ``steps`` in order, each ``(symbol, expr)``: a step whose symbol is not None
    defines that symbol for the later ones. ``env`` maps symbols to numbers. Returns the value
    of every step as an mpmath number at ``digits + GUARD`` working digits (a real ``mpf``, or
    an ``mpc`` where the model leaves the reals, e.g. the square root of a negative number).
    """
    with mpmath.workdps(digits + GUARD):
        evaluator = _Evaluator(env)
        out = []
        for symbol, expr in steps:
            value = evaluator(sp.sympify(expr))
            if symbol is not None:
                evaluator.values[symbol] = value
            out.append(value)
        return out


def _floats(matrix: sp.MatrixBase, values: Mapping[sp.Basic, object], digits: int
            ) -> list[float]:
    out = evaluate_exprs([(None, e) for e in matrix], values, digits)
    return [float(v) if isinstance(v, mpmath.mpf) else float(v.real) if v.imag == 0
            else math.nan for v in out]


def numeric_matrix(matrix: sp.MatrixBase, values: Mapping[sp.Basic, object],
                   digits: int = 20) -> np.ndarray:
    """``matrix`` at ``values`` as a float64 array of the same shape, evaluated with
    ``digits`` significant digits; an entry that is not real there is NaN."""
    import numpy as np  # not at import: deriving a model does not need NumPy

    return np.array(_floats(matrix, values, digits), dtype=float).reshape(matrix.shape)


def numeric_rows(matrix: sp.MatrixBase, values: Mapping[sp.Basic, object],
                 digits: int = 20) -> list[list[float]]:
    """``numeric_matrix`` as a list of rows of floats (for derivation.numeric)."""
    flat = _floats(matrix, values, digits)
    cols = matrix.shape[1]
    return [flat[i:i + cols] for i in range(0, len(flat), cols)]


_FLOAT_FUNCTIONS = {sp.sin: math.sin, sp.cos: math.cos, sp.tan: math.tan,
                    sp.atan: math.atan, sp.atan2: math.atan2, sp.exp: math.exp,
                    sp.log: math.log, sp.Abs: abs}


class FloatProgram:
    """``expr`` as a list of float64 operations over its distinct nodes (post-order), for an
    expression evaluated at many points where float64 is enough (a steering servo's angle at
    every physics tick): about a tenth of the mpmath walk's time, and no code generated from
    the expression. ``FloatProgram.of`` gives None for an expression with a node it does not
    know (Add, Mul, Pow, numbers, ``inputs`` and the functions of ``_FLOAT_FUNCTIONS``)."""

    def __init__(self, ops: list[tuple], size: int) -> None:
        self._ops, self._size = ops, size

    @staticmethod
    def of(expr: sp.Basic, inputs: list[sp.Symbol]) -> FloatProgram | None:
        slot: dict[sp.Basic, int] = {}
        ops: list[tuple] = []
        stack = [(sp.sympify(expr), False)]
        while stack:
            node, ready = stack.pop()
            if node in slot:
                continue
            if node in inputs:
                op: tuple = ("input", inputs.index(node))
            elif node.is_Number or node.is_NumberSymbol:
                try:
                    value = complex(node.evalf(20))
                except (TypeError, ValueError):  # zoo, an infinity without a direction
                    return None
                if value.imag:
                    return None
                op = ("const", value.real)
            elif not ready:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if a not in slot)
                continue
            elif node.is_Add or node.is_Mul or node.is_Pow or node.func in _FLOAT_FUNCTIONS:
                kind = "add" if node.is_Add else "mul" if node.is_Mul else "pow" \
                    if node.is_Pow else _FLOAT_FUNCTIONS[node.func]
                op = (kind, tuple(slot[a] for a in node.args))
            else:
                return None
            slot[node] = len(ops)
            ops.append(op)
        return FloatProgram(ops, len(ops))

    def __call__(self, values: tuple[float, ...]) -> float:
        """The value at ``values`` (the inputs' order); NaN where it is not a real number."""
        regs = [0.0] * self._size
        try:
            for k, (kind, arg) in enumerate(self._ops):
                if kind == "input":
                    regs[k] = values[arg]
                elif kind == "const":
                    regs[k] = arg
                elif kind == "add":
                    regs[k] = math.fsum(regs[a] for a in arg)
                elif kind == "mul":
                    regs[k] = math.prod(regs[a] for a in arg)
                elif kind == "pow":
                    regs[k] = regs[arg[0]] ** regs[arg[1]]
                else:
                    regs[k] = kind(*(regs[a] for a in arg))
                if isinstance(regs[k], complex):
                    return math.nan
        except (ZeroDivisionError, ValueError, OverflowError):
            return math.nan
        return float(regs[-1])
