"""C target: ``<robot>.h``, a header-only C99 library for firmware (no allocation, no globals,
only <math.h>), compiling in double or float (``<ROBOT>_REAL``).

Every function returns ``<ROBOT>_OK`` (0) or a negative error code and writes its outputs only
on success. ``<ROBOT>_ERR_STEER_LIMIT``: a steering angle beyond its wheel's declared limit,
whether the caller gives it (``u``, ``steering``) or the function computes it (IK).
``<ROBOT>_ERR_SINGULAR``: a result is not finite (a singular configuration, or a NaN or
infinite input or parameter); every result is tested, and so is every value that divides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction, count_ops, divides
from symkin.printing.prepare import parameter_stage
from symkin.printing.spec import default_values
from symkin.printing.steps import lowered_functions
from symkin.targets.c.printer import CCodePrinter
from symkin.targets.render import provenance, render_template

__all__ = ["render", "PRECISIONS", "operation_counts"]

PRECISIONS = ("double", "float")
_CHECKS_PER_LINE = 4  # isfinite() tests per line of the condition


@dataclass(frozen=True)
class _CFunction:
    name: str
    summary: str
    equation: str
    arguments: list[dict]  # name, size, description, components+units, used
    output: dict  # name, size, description
    reads: list[str]  # parameters and argument components as named locals
    input_checks: list[dict]  # steering inputs with a limit: value, name, limit, degrees
    lines: list[str]  # the computation (locals)
    outputs: list[tuple[int, str]]  # output index, value
    size: int
    ops: int
    can_fail: str
    steer_checks: list[dict]  # computed steering angles with a limit (IK outputs)
    finite_checks: list[str]  # every non-constant result and every value that divides
    finite_condition: str  # the finite_checks as one (wrapped) condition


@dataclass(frozen=True)
class _Body:
    reads: list[str]
    lines: list[str]
    outputs: list[tuple[int, str]]
    ops: int
    finite_checks: list[str]


def _body(fn: LoweredFunction, printer: CCodePrinter, read: set[sp.Symbol],
          context: str = "p", trusted: frozenset[sp.Symbol] = frozenset()) -> _Body:
    """Statements, output assignments (index, value), operation count and the values to test
    with isfinite(); ``read``: argument components to read even if no result needs them
    (steering inputs with a limit, which are tested); ``context``: the pointer the parameters
    (or the prepared values) are read from; ``trusted``: values ``<robot>_prepare`` has already
    tested (a result that is one of them needs no test).

    Matrix-vector products are unrolled (zero entries vanish, unit entries need no product),
    then definitions nothing reads are dropped (C warns about unused locals). Every result
    that is not a constant is held in a local (a CSE local already, or ``_out<k>``) so that it
    can be tested before any output is written.
    """
    real = f"{printer.prefix}_REAL"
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
    # constant propagation: a local bound to a number or another symbol is substituted
    env: dict[sp.Symbol, sp.Expr] = {}
    propagated: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, expr in defs:
        expr = expr.xreplace(env)
        if expr.is_number or expr.is_Symbol:
            env[sym] = expr
        else:
            propagated.append((sym, expr))
    defs = propagated
    results = [sp.expand(r.xreplace(env)) if env else r for r in results]
    needed: set[sp.Symbol] = set().union(*(e.free_symbols for e in results))
    kept: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, expr in reversed(defs):
        if sym in needed:
            kept.append((sym, expr))
            needed |= expr.free_symbols
    kept.reverse()

    reads = [f"const {real} {s.name} = {context}->{s.name};"
             for s in fn.parameters if s in needed]
    if not any(s in needed for s in fn.parameters):
        reads.append(f"(void){context};")
    for arg in fn.spec.arguments:
        used = [(i, c) for i, c in enumerate(arg.components) if c in needed or c in read]
        reads += [f"const {real} {c.name} = {arg.name}[{i}];" for i, c in used]
        if not used:
            reads.append(f"(void){arg.name};")
    # the values that divide are tested as well as the results: a division by zero that a
    # later operation hides (atan of an infinity) is still a singular configuration
    checks = [sym.name for sym, expr in kept if divides(expr)]
    outputs: list[tuple[int, str]] = []
    # a result equal to a local already defined (constant propagation can make one) is that
    # local: no second definition, no second test
    defined = {expr: sym for sym, expr in kept}
    for k, e in enumerate(results):
        if e.is_number:  # a constant entry (0, 1, ...) is finite
            outputs.append((k, printer.doprint(e)))
            continue
        e = defined.get(e, e)
        if e.is_Symbol:  # a local already
            name = e.name
            if e in trusted:
                outputs.append((k, name))
                continue
        else:
            name = f"_out{k}"
            symbol = sp.Symbol(name, real=True)
            kept.append((symbol, e))
            defined[e] = symbol
        outputs.append((k, name))
        if name not in checks:
            checks.append(name)
    lines = [f"const {real} {sym.name} = {printer.doprint(expr)};" for sym, expr in kept]
    ops = sum(count_ops(e) for _, e in kept)
    return _Body(reads, lines, outputs, ops, checks)


def _condition(checks: list[str], indent: int = 10) -> str:
    """``isfinite(a) && isfinite(b) && ...``, a few tests per line."""
    tests = [f"isfinite({v})" for v in checks]
    chunks = [" && ".join(tests[i:i + _CHECKS_PER_LINE])
              for i in range(0, len(tests), _CHECKS_PER_LINE)]
    return ("\n" + " " * indent + "&& ").join(chunks)


def _limit(limit: sp.Expr, printer: CCodePrinter) -> tuple[str, str]:
    """The C literal of a steering limit (rad) and its value in degrees for the comment."""
    value = sp.Float(limit.evalf(25), 20)
    return printer.doprint(value), format(math.degrees(float(value)), ".6g")


def _functions(model: KinematicModel, printer: CCodePrinter,
               lowered: list[LoweredFunction] | tuple[LoweredFunction, ...],
               context: str = "p", trusted: frozenset[sp.Symbol] = frozenset()
               ) -> list[_CFunction]:
    out = []
    limits = {s: limit for s, limit in model.robot.steer_limits.items() if limit is not None}
    for fn in lowered:
        spec = fn.spec
        input_checks = []
        for arg in spec.arguments:
            for c in arg.components:
                if c in limits:
                    literal, degrees = _limit(limits[c], printer)
                    input_checks.append({"value": c.name, "name": c.name, "limit": literal,
                                         "degrees": degrees})
        body = _body(fn, printer, {c for arg in spec.arguments for c in arg.components
                                   if c in limits}, context, trusted)
        values = dict(body.outputs)
        steer_checks = []
        if spec.name.removesuffix("_prepared") in ("ik_local", "ik_global"):
            for k, s in enumerate(model.inputs):
                if s in limits:
                    literal, degrees = _limit(limits[s], printer)
                    steer_checks.append({"value": values[k], "name": s.name, "limit": literal,
                                         "degrees": degrees})
        arguments = []
        for arg in spec.arguments:
            arguments.append({
                "name": arg.name, "size": arg.size, "description": arg.description,
                "components": [f"{c.name} [{u}]" for c, u in zip(arg.components, arg.units)],
                "used": [(i, c.name) for i, c in fn.components[arg.name]],
            })
        size = 1
        for n in spec.output.shape:
            size *= n
        shape = " x ".join(str(n) for n in spec.output.shape)
        out.append(_CFunction(
            name=spec.name, summary=spec.summary, equation=spec.equation,
            arguments=arguments,
            output={"name": spec.output.name, "size": size,
                    "description": f"{spec.output.description} ({shape}"
                    + (", row-major)" if len(spec.output.shape) == 2 else ")"),
                    "components": [f"{c} [{u}]" for c, u in
                                   zip(spec.output.components, spec.output.units)]},
            reads=body.reads, input_checks=input_checks, lines=body.lines,
            outputs=body.outputs, size=size, ops=body.ops, can_fail=spec.can_fail,
            steer_checks=steer_checks, finite_checks=body.finite_checks,
            finite_condition=_condition(body.finite_checks),
        ))
    return out


def _prepare(model: KinematicModel, printer: CCodePrinter) -> dict:
    """The ``<robot>_prepare`` function and the fields of ``<robot>_prepared_t``."""
    stage = parameter_stage(model)
    (fn,) = _functions(model, printer, [stage.prepare])
    fields = [{"name": f.symbol.name, "description": f.description} for f in stage.fields]
    return {"function": fn, "fields": fields}


def render(model: KinematicModel, precision: str = "double") -> list[tuple[str, str]]:
    """[(file name, text)] of the C header; ``precision`` is the default of <ROBOT>_REAL."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}")
    robot = model.robot
    prefix = robot.name.upper()
    printer = CCodePrinter(prefix)
    params = [
        {"name": d.parameter.name, "unit": d.parameter.unit,
         "description": d.parameter.description or d.parameter.name, "note": d.note,
         "value": printer.doprint(sp.Float(d.value.evalf(25), 20) if d.value != 0
                                  else sp.Float(0))}
        for d in default_values(robot)
    ]
    functions = _functions(model, printer, lowered_functions(model))
    stage = parameter_stage(model)
    prepared = _functions(model, printer, stage.functions, "pp",
                          frozenset(f.symbol for f in stage.fields))
    prepare = _prepare(model, printer)
    return [render_template(
        "c", "ROBOT.h.jinja", robot.name,
        robot=robot, model=model, info=provenance(model), prefix=prefix, lower=robot.name,
        precision=precision, params=params, functions=functions, prepared=prepared,
        prepare=prepare,
        n_inputs=len(model.inputs), n_speeds=len(model.speeds), n_steers=len(model.steers),
        inputs=[f"{s.name} [{u}]" for s, u in zip(model.inputs, model.input_units)],
        total_ops=sum(f.ops for f in functions),
        prepared_ops=sum(f.ops for f in prepared),
        steer_limits=[f"{s.name} +-{_limit(limit, printer)[1]} deg"
                      for s, limit in robot.steer_limits.items() if limit is not None],
    )]


def operation_counts(model: KinematicModel, prepared: bool = False) -> dict[str, int]:
    """Operations (after CSE, matrix products unrolled) of each C function; ``prepared``: of
    the ``_prepared`` variants, and of ``prepare`` itself."""
    printer = CCodePrinter(model.robot.name.upper())
    if not prepared:
        return {f.name: f.ops for f in _functions(model, printer, lowered_functions(model))}
    stage = parameter_stage(model)
    counts = {f.name: f.ops for f in _functions(model, printer, stage.functions, "pp",
                                                frozenset(f.symbol for f in stage.fields))}
    return {"prepare": _prepare(model, printer)["function"].ops, **counts}
