"""The lowered functions of a model, with each step's expressions printed for one target.

Shared by every target that prints statements step by step (NumPy, CasADi): the target gives
its expression printer and how it spells an argument slice and a vector of locals; its
templates lay the printed steps out as statements.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction, argument_slice
from symkin.printing.lowered import lowered

__all__ = ["PrintedStep", "lowered_functions", "print_steps", "read_names"]


@dataclass(frozen=True)
class PrintedStep:
    kind: str  # "block", "matvec" or "loop"
    assignments: list[tuple[str, str]]  # (local, printed expression); a loop: one pass's
    entries: list[str]  # block: printed result entries, row-major; loop: the next state
    shape: tuple[int, ...]  # the result's shape (the output's when returned); a product: the
    # matrix's
    bind: list[str] | None  # locals the result is bound to (a loop: its state)
    matrix: str | None  # matrix local (block result or matvec operand)
    vector: str  # matvec: the printed vector operand
    count: int = 0  # a loop's passes
    note: str = ""  # what a loop does


def lowered_functions(model: KinematicModel) -> list[LoweredFunction]:
    """Every function of the model, CSE'd (see printing.functions and printing.cse); shared
    with the model's ``printing.lowered.Lowered``, whatever number of targets print it."""
    return list(lowered(model).functions)


def print_steps(
    fn: LoweredFunction,
    code: Callable[[sp.Expr], str],
    argument_slice_code: Callable[[str, int, int], str],
    locals_vector_code: Callable[[list[str]], str],
) -> list[PrintedStep]:
    steps = []
    for step in fn.steps:
        vector = ""
        if step.kind == "matvec":
            for arg in fn.spec.arguments:
                span = argument_slice(arg, step.vector)
                if span is not None:
                    vector = argument_slice_code(arg.name, *span)
                    break
            else:
                vector = locals_vector_code([s.name for s in step.vector])
        returned = step.bind is None and step.matrix is None
        steps.append(PrintedStep(
            kind=step.kind,
            assignments=[(a.symbol.name, code(a.expr)) for a in step.assignments],
            entries=[code(e) for e in step.entries],
            # a product: the matrix's shape (rows, len(vector))
            shape=(fn.spec.output.shape if returned else
                   (step.shape[0], len(step.vector)) if step.kind == "matvec" else step.shape),
            bind=[s.name for s in step.bind] if step.bind is not None else None,
            matrix=step.matrix,
            vector=vector,
            count=step.count,
            note=step.note,
        ))
    return steps


def read_names(fn: LoweredFunction) -> set[str]:
    """Names the expressions of ``fn`` read (a product's component nothing reads is not
    bound to a local)."""
    names: set[str] = set()
    for step in fn.steps:
        for expr in [a.expr for a in step.assignments] + list(step.entries):
            names |= {s.name for s in expr.free_symbols}
        names |= {s.name for s in step.vector}
    return names
