"""Scalar statements of a lowered function: the lowering a target that writes one statement per
value consumes (C), target independent.

From a ``LoweredFunction`` (CSE'd steps): matrix-vector products are unrolled (zero entries
vanish, unit entries need no product), locals bound to a number or another symbol are
substituted (constant propagation), definitions nothing reads are dropped (C warns about unused
locals), and every result that is not a constant is held in a local (a CSE local already, or
``_out<k>``) so that it can be tested before any output is written. The values to test for
finiteness are every result and every value that divides (a division by zero that a later
operation hides, atan of an infinity, is still a singular configuration). A fixed loop
(``printing.spec.Loop``) stays one item, ``LoopStatements``: its pass propagated and pruned on
its own, its dividing values tested in every pass, and the state it reassigns never
propagated as a constant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp

from symkin.printing.cse import LoweredFunction, count_ops, divides

__all__ = ["Statements", "LoopStatements", "statements"]


@dataclass(frozen=True)
class LoopStatements:
    """A fixed loop among the definitions: ``count`` passes of ``definitions`` (scoped to one
    pass; ``finite_checks`` the ones that divide, tested in every pass), then each ``state``
    local (defined before the loop, and reassigned: not a constant) takes its ``next`` value
    (a local of the pass)."""

    count: int
    note: str
    state: tuple[sp.Symbol, ...]
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]
    next: tuple[sp.Symbol, ...]
    finite_checks: tuple[sp.Symbol, ...]
    ops: int  # one pass's


@dataclass(frozen=True)
class Statements:
    """One function as scalar statements.

    ``parameters``: the parameters (or prepared values) the body reads, in declared order;
    ``components``: argument name -> (index, symbol) of the components read (the body's, and
    those the caller asked to read); ``definitions``: (local, expression) in order, or a
    ``LoopStatements``; ``state``: the locals a loop reassigns; ``outputs``: (output index,
    value), the value a number or a local; ``finite_checks``: the locals to test with isfinite,
    in order; ``ops``: operations executed (a loop's every pass).
    """

    parameters: tuple[sp.Symbol, ...]
    components: dict[str, tuple[tuple[int, sp.Symbol], ...]]
    definitions: tuple[tuple[sp.Symbol, sp.Expr] | LoopStatements, ...]
    outputs: tuple[tuple[int, sp.Expr], ...]
    finite_checks: tuple[sp.Symbol, ...]
    ops: int
    state: frozenset[sp.Symbol] = frozenset()


Definition = tuple[sp.Symbol, sp.Expr]


class _Pass(NamedTuple):
    """A loop as the lowering gives it, before propagation and pruning."""

    count: int
    note: str
    state: tuple[sp.Symbol, ...]
    definitions: list[Definition]
    entries: list[sp.Expr]


def _definitions(fn: LoweredFunction) -> tuple[list, list[sp.Expr]]:
    """Every step's definitions with the products unrolled (a loop as one item: its count,
    note, state, one pass's definitions and the next state), and the result entries."""
    defs: list = []
    results: list[sp.Expr] = []
    matrices: dict[str, sp.Matrix] = {}
    for step in fn.steps:
        if step.kind == "loop":
            defs.append(_Pass(step.count, step.note, tuple(step.bind or ()),
                              [(a.symbol, a.expr) for a in step.assignments],
                              list(step.entries)))
            continue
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


def _propagate(defs: list[Definition], env: dict[sp.Symbol, sp.Expr],
               mutable: frozenset[sp.Symbol]) -> list[Definition]:
    """Constant propagation: a local bound to a number or another symbol is substituted (into
    ``env``), unless it is ``mutable`` (a loop's state); the definitions that stay."""
    kept = []
    for sym, expr in defs:
        expr = expr.xreplace(env)
        if (expr.is_number or expr.is_Symbol) and sym not in mutable:
            env[sym] = expr
        else:
            kept.append((sym, expr))
    return kept


def _live(defs: list[Definition], needed: set[sp.Symbol]) -> list[Definition]:
    """The definitions ``needed`` reads, directly or through others (``needed`` grows)."""
    kept: list[Definition] = []
    for sym, expr in reversed(defs):
        if sym in needed:
            kept.append((sym, expr))
            needed |= expr.free_symbols
    kept.reverse()
    return kept


def _loop(item: _Pass, env: dict[sp.Symbol, sp.Expr], mutable: frozenset[sp.Symbol]
          ) -> LoopStatements:
    """A loop's statements: its pass propagated and pruned, every next value a local."""
    inner = dict(env)
    body = _propagate(item.definitions, inner, mutable)
    following = []
    for i, e in enumerate(item.entries):
        e = e.xreplace(inner)
        if not e.is_Symbol or e in mutable:  # reassigning the state reads only the pass's
            local = sp.Symbol(f"_next{i}", real=True)
            body.append((local, e))
            e = local
        following.append(e)
    body = _live(body, set(following))
    return LoopStatements(item.count, item.note, item.state, tuple(body), tuple(following),
                          tuple(sym for sym, expr in body if divides(expr)),
                          sum(count_ops(e) for _, e in body))


def statements(fn: LoweredFunction, read: set[sp.Symbol] | frozenset[sp.Symbol] = frozenset(),
               trusted: frozenset[sp.Symbol] = frozenset()) -> Statements:
    """``fn`` as scalar statements; ``read``: argument components to read even if no result
    needs them (steering inputs with a limit, which are tested); ``trusted``: values already
    tested (the prepared values ``prepare`` tested: a result that is one needs no test)."""
    defs, results = _definitions(fn)
    mutable = frozenset(s for d in defs if isinstance(d, _Pass) for s in d.state)
    env: dict[sp.Symbol, sp.Expr] = {}
    propagated: list = []
    for d in defs:
        if isinstance(d, _Pass):
            propagated.append(_loop(d, env, mutable))
        else:
            propagated += _propagate([d], env, mutable)
    results = [sp.expand(r.xreplace(env)) if env else r for r in results]
    needed: set[sp.Symbol] = set().union(*(e.free_symbols for e in results))
    kept: list = []
    for item in reversed(propagated):
        if isinstance(item, LoopStatements):
            if needed & set(item.state):
                kept.append(item)
                needed |= set(item.state).union(*(e.free_symbols for _, e in item.definitions))
        elif item[0] in needed:
            kept.append(item)
            needed |= item[1].free_symbols
    kept.reverse()

    components = {arg.name: tuple((i, c) for i, c in enumerate(arg.components)
                                  if c in needed or c in read)
                  for arg in fn.spec.arguments}
    flat = [d for d in kept if not isinstance(d, LoopStatements)]
    checks = [sym for sym, expr in flat if divides(expr)]
    outputs: list[tuple[int, sp.Expr]] = []
    # a result equal to a local already defined (constant propagation can make one) is that
    # local: no second definition, no second test
    defined = {expr: sym for sym, expr in flat if sym not in mutable}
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
    ops = sum(d.count * d.ops if isinstance(d, LoopStatements) else count_ops(d[1])
              for d in kept)
    return Statements(
        parameters=tuple(s for s in fn.parameters if s in needed),
        components=components,
        definitions=tuple(kept),
        outputs=tuple(outputs),
        finite_checks=tuple(checks),
        ops=ops,
        state=mutable,
    )
