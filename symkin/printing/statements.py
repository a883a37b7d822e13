"""Scalar statements of a lowered function: the lowering a target that writes one statement per
value consumes (C), target independent.

From a ``LoweredFunction`` (CSE'd steps): matrix-vector products are unrolled (zero entries
vanish, unit entries need no product), locals bound to a number or another symbol are
substituted (constant propagation), definitions nothing reads are dropped (C warns about unused
locals), and every result that is not a constant is held in a local (a CSE local already, or
``_out<k>``) so that it can be tested before any output is written. The values to test for
finiteness are every result and every value that divides (a division by zero that a later
operation hides, atan of an infinity, is still a singular configuration).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from symkin.printing.cse import LoweredFunction, count_ops, divides

__all__ = ["Statements", "statements"]


@dataclass(frozen=True)
class Statements:
    """One function as scalar statements.

    ``parameters``: the parameters (or prepared values) the body reads, in declared order;
    ``components``: argument name -> (index, symbol) of the components read (the body's, and
    those the caller asked to read); ``definitions``: (local, expression) in order;
    ``outputs``: (output index, value), the value a number or a local; ``finite_checks``: the
    locals to test with isfinite, in order; ``ops``: operations of the definitions.
    """

    parameters: tuple[sp.Symbol, ...]
    components: dict[str, tuple[tuple[int, sp.Symbol], ...]]
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: tuple[tuple[int, sp.Expr], ...]
    finite_checks: tuple[sp.Symbol, ...]
    ops: int


def _definitions(fn: LoweredFunction) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Every step's definitions with the products unrolled, and the result entries."""
    defs: list[tuple[sp.Symbol, sp.Expr]] = []
    results: list[sp.Expr] = []
    matrices: dict[str, sp.Matrix] = {}
    for step in fn.steps:
        defs += [(a.symbol, a.expr) for a in step.assignments]
        if step.kind == "block":
            rows, cols = step.shape
            entries = list(step.entries)
            if step.bind is not None:
                defs += list(zip(step.bind, entries))
            elif step.matrix is not None:
                matrix = sp.zeros(rows, cols)
                for k, e in enumerate(entries):
                    i, j = divmod(k, cols)
                    if e.is_number or e.is_Symbol:
                        matrix[i, j] = e
                    else:
                        local = sp.Symbol(f"_{step.matrix.lower()}_{i}_{j}", real=True)
                        defs.append((local, e))
                        matrix[i, j] = local
                matrices[step.matrix] = matrix
            else:
                results = entries
        else:
            product = list(matrices[step.matrix] * sp.Matrix(step.vector))
            if step.bind is not None:
                defs += list(zip(step.bind, product))
            else:
                results = product
    return defs, results


def statements(fn: LoweredFunction, read: set[sp.Symbol] | frozenset[sp.Symbol] = frozenset(),
               trusted: frozenset[sp.Symbol] = frozenset()) -> Statements:
    """``fn`` as scalar statements; ``read``: argument components to read even if no result
    needs them (steering inputs with a limit, which are tested); ``trusted``: values already
    tested (the prepared values ``prepare`` tested: a result that is one needs no test)."""
    defs, results = _definitions(fn)
    # constant propagation: a local bound to a number or another symbol is substituted
    env: dict[sp.Symbol, sp.Expr] = {}
    propagated: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, expr in defs:
        expr = expr.xreplace(env)
        if expr.is_number or expr.is_Symbol:
            env[sym] = expr
        else:
            propagated.append((sym, expr))
    results = [sp.expand(r.xreplace(env)) if env else r for r in results]
    needed: set[sp.Symbol] = set().union(*(e.free_symbols for e in results))
    kept: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, expr in reversed(propagated):
        if sym in needed:
            kept.append((sym, expr))
            needed |= expr.free_symbols
    kept.reverse()

    components = {arg.name: tuple((i, c) for i, c in enumerate(arg.components)
                                  if c in needed or c in read)
                  for arg in fn.spec.arguments}
    checks = [sym for sym, expr in kept if divides(expr)]
    outputs: list[tuple[int, sp.Expr]] = []
    # a result equal to a local already defined (constant propagation can make one) is that
    # local: no second definition, no second test
    defined = {expr: sym for sym, expr in kept}
    for k, e in enumerate(results):
        if e.is_number:  # a constant entry (0, 1, ...) is finite
            outputs.append((k, e))
            continue
        e = defined.get(e, e)
        if e.is_Symbol:  # a local already
            symbol = e
            if e in trusted:
                outputs.append((k, symbol))
                continue
        else:
            symbol = sp.Symbol(f"_out{k}", real=True)
            kept.append((symbol, e))
            defined[e] = symbol
        outputs.append((k, symbol))
        if symbol not in checks:
            checks.append(symbol)
    return Statements(
        parameters=tuple(s for s in fn.parameters if s in needed),
        components=components,
        definitions=tuple(kept),
        outputs=tuple(outputs),
        finite_checks=tuple(checks),
        ops=sum(count_ops(e) for _, e in kept),
    )
