"""A fixed loop through the printing layer (printing.spec.Loop): lowered with what no pass
changes computed once before it, and as C statements whose state is reassigned (never
propagated as a constant) while the pass's locals are scoped to it."""

from __future__ import annotations

import pytest
import sympy as sp

from symkin.derivation.staged import Staged, TermNamer
from symkin.printing.cse import lower
from symkin.printing.spec import Argument, Block, FunctionSpec, Loop, OutputSpec
from symkin.printing.statements import LoopStatements, statements


def _step(x: float, c: float) -> float:
    """One step towards sqrt(c): x - (x - c/x) / (1 + c/x^2) (quadratic convergence)."""
    return x - (x - c / x) / (1 + c / x**2)


def _root() -> tuple[FunctionSpec, sp.Symbol, sp.Symbol, sp.Symbol]:
    """sqrt(a b) by 4 of ``_step`` from x = a (a b read twice a pass: a CSE temporary)."""
    namer = TermNamer()
    a, b = sp.symbols("a b", real=True)
    x = namer.symbol("x")
    q1, q2 = namer("q1", "q_1", a * b / x), namer("q2", "q_2", a * b / x**2)
    step = namer("next", "x'", x - (x - q1.symbol) / (1 + q2.symbol))
    spec = FunctionSpec(
        "root", "square root", r"\sqrt{ab}", (Argument("v", (a,), ("1",), "a"),),
        OutputSpec("out", (1,), "root"),
        (Block(Staged.of(sp.Matrix([a])), bind=(x,)),
         Loop((x,), Staged.of(sp.Matrix([step.symbol]), [q1, q2, step]), 4, "steps"),
         Block(Staged.of(sp.Matrix([x])))),
        Staged.of(sp.Matrix([a])))
    return spec, a, b, x


def test_what_no_pass_changes_is_computed_before_the_loop():
    spec, a, b, x = _root()
    fn = lower(spec, (b,))
    kinds = [s.kind for s in fn.steps]
    assert kinds == ["block", "block", "loop", "block"]
    hoisted, loop = fn.steps[1], fn.steps[2]
    assert [a_.expr for a_ in hoisted.assignments] == [a * b]
    assert all(x in a_.expr.free_symbols or a_.expr.free_symbols & {
        s.symbol for s in loop.assignments} for a_ in loop.assignments)
    assert loop.count == 4 and loop.bind == (x,) and loop.note == "steps"
    pass_ops = sum(sp.count_ops(a_.expr) for a_ in loop.assignments) + sum(
        sp.count_ops(e) for e in loop.entries)
    assert loop.ops == 4 * pass_ops


def test_the_loop_state_is_reassigned_not_propagated():
    spec, a, b, x = _root()
    body = statements(lower(spec, (b,)))
    # x = a is a symbol: a constant for propagation, but the loop reassigns it
    assert body.definitions[0] == (x, a) and x in body.state
    (loop,) = [d for d in body.definitions if isinstance(d, LoopStatements)]
    assert loop.state == (x,) and len(loop.next) == 1
    assert loop.finite_checks  # the pass divides by x: tested in every pass
    assert body.outputs == ((0, x),)
    # evaluate the statements as written: 4 steps from x = a towards sqrt(a b)
    env = {a: 2.0, b: 3.0}
    for d in body.definitions:
        if isinstance(d, LoopStatements):
            for _ in range(d.count):
                local = dict(env)
                for sym, expr in d.definitions:
                    local[sym] = float(expr.xreplace(local))
                env.update({s: local[v] for s, v in zip(d.state, d.next)})
        else:
            env[d[0]] = float(d[1].xreplace(env))
    value = 2.0
    for _ in range(4):
        value = _step(value, 6.0)
    assert env[x] == pytest.approx(value, rel=1e-15) and abs(value - 6.0 ** 0.5) < 1e-12
