"""Common-subexpression elimination of staged matrices, and lowering of function specs.

Lowering is target independent: it turns each step of a FunctionSpec into ordered scalar
assignments (CSE temporaries ``_x<k>`` and the model's named terms, both starting with '_',
which no user name can) plus the step's result entries, and counts operations. Targets then
only print expressions.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from symkin.derivation.staged import Staged
from symkin.printing.spec import Argument, Block, FunctionSpec, Loop, MatVec

__all__ = ["Assignment", "LoweredStep", "LoweredFunction", "lower", "cse_staged", "count_ops",
           "matvec_ops", "divides"]


@lru_cache(maxsize=1 << 16)
def count_ops(expr: sp.Expr) -> int:
    """Operations in one expression (SymPy's count: +, -, *, /, powers and calls each 1);
    memoised (the lowering and the C target count the same expressions)."""
    return int(sp.count_ops(expr))


def matvec_ops(entries: Sequence[sp.Expr], cols: int) -> int:
    """Operations of a matrix (``entries`` row-major, ``cols`` columns) times a vector as the
    targets print it: a product and a sum per nonzero entry, less a sum per row (structural
    zeros are skipped)."""
    rows = [sum(1 for e in entries[i:i + cols] if e != 0) for i in range(0, len(entries), cols)]
    return sum(2 * k - 1 for k in rows if k)


def divides(expr: sp.Expr) -> bool:
    """Whether ``expr`` divides, takes a tangent, a root or a non-integer power of something
    not constant: the operations that can turn finite inputs into an infinity or NaN (what
    the targets test for finiteness)."""
    for node in sp.preorder_traversal(expr):
        if node.is_number:  # a constant such as sqrt(3)/2 is finite
            continue
        if isinstance(node, sp.tan):
            return True
        if node.is_Pow and not (node.exp.is_Integer and node.exp > 0):
            return True
    return False


@dataclass(frozen=True)
class Assignment:
    symbol: sp.Symbol
    expr: sp.Expr


def _toposort(assignments: list[Assignment]) -> list[Assignment]:
    """Stable order in which every symbol is assigned before it is used."""
    defined = {a.symbol for a in assignments}
    pending = list(assignments)
    done: set[sp.Symbol] = set()
    ordered: list[Assignment] = []
    while pending:
        progressed = False
        rest = []
        for a in pending:
            needs = (a.expr.free_symbols & defined) - done
            if needs:
                rest.append(a)
            else:
                ordered.append(a)
                done.add(a.symbol)
                progressed = True
        if not progressed:
            raise AssertionError("cyclic definitions in CSE output")
        pending = rest
    return ordered


def temporary(k: int) -> sp.Symbol:
    """The CSE temporary number ``k``: ``_x<k>``."""
    return sp.Symbol(f"_x{k}", real=True)


def cse_staged(staged: Staged, start: int = 0
               ) -> tuple[list[Assignment], list[sp.Expr], int]:
    """CSE over a staged matrix's terms and entries (row-major), temporaries numbered from
    ``start``; returns the ordered assignments, the reduced entries and the next free number.
    Terms unused by the entries are dropped. Memoised: the same block (J# in fk_local,
    fk_global, dfdq, jacobian_fk; the steered contact IK in ik_local and ik_global) is
    reduced once, its temporaries renumbered."""
    assignments, entries, drawn = _cse_staged(staged)
    if start:
        shift = {temporary(k): temporary(k + start) for k in range(drawn)}
        assignments = tuple(Assignment(shift.get(a.symbol, a.symbol), a.expr.xreplace(shift))
                            for a in assignments)
        entries = tuple(e.xreplace(shift) for e in entries)
    return list(assignments), list(entries), drawn + start


@lru_cache(maxsize=256)
def _cse_staged(staged: Staged) -> tuple[tuple[Assignment, ...], tuple[sp.Expr, ...], int]:
    exprs = [t.expr for t in staged.terms] + list(staged.value)
    drawn = [0]

    def temps() -> Iterator[sp.Symbol]:
        while True:  # counts what sp.cse draws, used or not
            k = drawn[0]
            drawn[0] += 1
            yield temporary(k)

    replacements, reduced = sp.cse(exprs, symbols=temps(), order="canonical")
    n = len(staged.terms)
    assignments = [Assignment(s, e) for s, e in replacements]
    assignments += [Assignment(t.symbol, reduced[i]) for i, t in enumerate(staged.terms)]
    entries = list(reduced[n:])
    # drop definitions nothing uses (a term needed only by other, unused terms)
    needed: set[sp.Symbol] = set().union(*(e.free_symbols for e in entries)) if entries else set()
    kept: list[Assignment] = []
    for a in reversed(_toposort(assignments)):
        if a.symbol in needed:
            kept.append(a)
            needed |= a.expr.free_symbols
    return tuple(reversed(kept)), tuple(entries), drawn[0]


@dataclass(frozen=True)
class LoweredStep:
    kind: str  # "block", "matvec" or "loop"
    assignments: tuple[Assignment, ...]  # a loop: one pass's
    entries: tuple[sp.Expr, ...]  # block: result entries (row-major); loop: the next state
    shape: tuple[int, int]
    bind: tuple[sp.Symbol, ...] | None  # locals the result is bound to (a loop: its state)
    matrix: str | None  # matrix local (block result, or matvec operand)
    vector: tuple[sp.Symbol, ...] = ()  # matvec operand
    ops: int = 0  # operations executed (a loop: every pass)
    count: int = 0  # a loop's passes
    note: str = ""  # what a loop does


@dataclass(frozen=True)
class LoweredFunction:
    spec: FunctionSpec
    steps: tuple[LoweredStep, ...]
    parameters: tuple[sp.Symbol, ...]  # model parameters the body uses, in declared order
    # argument -> (index, symbol) of the components the expressions read (a matrix-vector
    # product of an argument slice reads the slice whole; scalar targets unroll it themselves)
    components: dict[str, tuple[tuple[int, sp.Symbol], ...]]
    ops: int


def lower(spec: FunctionSpec, parameters: tuple[sp.Symbol, ...]) -> LoweredFunction:
    """CSE every step of ``spec`` and collect what the body reads."""
    next_temp = 0
    steps: list[LoweredStep] = []
    used: set[sp.Symbol] = set()
    for step in spec.steps:
        if isinstance(step, Block):
            assignments, entries, next_temp = cse_staged(step.staged, next_temp)
            ops = sum(count_ops(a.expr) for a in assignments) + sum(count_ops(e) for e in entries)
            for expr in [a.expr for a in assignments] + entries:
                used |= expr.free_symbols
            steps.append(LoweredStep("block", tuple(assignments), tuple(entries),
                                     step.staged.shape, step.bind, step.matrix, ops=ops))
        elif isinstance(step, Loop):
            assignments, entries, next_temp = cse_staged(step.body, next_temp)
            for expr in [a.expr for a in assignments] + entries:
                used |= expr.free_symbols
            # what no pass changes (parameters, the arguments) is computed once, before
            variant, passes, invariant = set(step.state), [], []
            for a in assignments:
                if a.expr.free_symbols & variant:
                    variant.add(a.symbol)
                    passes.append(a)
                else:
                    invariant.append(a)
            if invariant:
                steps.append(LoweredStep("block", tuple(invariant), (), (0, 1), (), None,
                                         ops=sum(count_ops(a.expr) for a in invariant)))
            ops = sum(count_ops(a.expr) for a in passes) + sum(count_ops(e) for e in entries)
            steps.append(LoweredStep("loop", tuple(passes), tuple(entries),
                                     step.body.shape, step.state, None, ops=step.count * ops,
                                     count=step.count, note=step.note))
        elif isinstance(step, MatVec):
            matrix = next(s for s in steps if s.matrix == step.matrix)
            rows, n = matrix.shape[0], len(step.vector)
            if not any(argument_slice(a, step.vector) for a in spec.arguments):
                used |= set(step.vector)  # locals; an argument slice can be read whole
            steps.append(LoweredStep("matvec", (), (), (rows, 1), step.bind, step.matrix,
                                     step.vector, ops=matvec_ops(matrix.entries, n)))
        else:  # pragma: no cover - spec construction guarantees the step types
            raise TypeError(step)
    def read(symbols: set[sp.Symbol]) -> dict[str, tuple[tuple[int, sp.Symbol], ...]]:
        return {arg.name: tuple((i, s) for i, s in enumerate(arg.components) if s in symbols)
                for arg in spec.arguments}

    return LoweredFunction(
        spec=spec,
        steps=tuple(steps),
        parameters=tuple(p for p in parameters if p in used),
        components=read(used),
        ops=sum(s.ops for s in steps),
    )


def argument_slice(arg: Argument, vector: tuple[sp.Symbol, ...]) -> tuple[int, int] | None:
    """(start, stop) if ``vector`` is a contiguous run of ``arg``'s components, else None."""
    comps = arg.components
    for start in range(len(comps) - len(vector) + 1):
        if comps[start:start + len(vector)] == vector:
            return start, start + len(vector)
    return None
