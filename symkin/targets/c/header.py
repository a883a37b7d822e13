"""C target: ``<robot>.h``, a header-only C99 library for firmware (no allocation, no globals,
only <math.h>), compiling in double or float (``<ROBOT>_REAL``).

Every function returns ``<ROBOT>_OK`` (0) or a negative error code and writes its outputs only
on success. ``<ROBOT>_ERR_STEER_LIMIT``: a steering angle beyond its wheel's declared limit,
whether the caller gives it (``u``, ``steering``) or the function computes it (IK).
``<ROBOT>_ERR_SINGULAR``: a result is not finite (a singular configuration, or a NaN or
infinite input or parameter); every result is tested, and so is every value that divides.
``<robot>_wheel_angles(p, steering, angles)``, each steered wheel's steering angle, exists for
robots with steered wheels only (``printing.functions``), as in every target.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction
from symkin.printing.lowered import Lowered
from symkin.printing.lowered import lowered as lowered_of
from symkin.printing.prepare import ParameterStage
from symkin.printing.spec import default_values
from symkin.printing.statements import LoopStatements, statements
from symkin.targets.c.printer import CCodePrinter, comment_text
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
    note: str  # what the function's comment adds (FunctionSpec.note)
    steer_checks: list[dict]  # computed steering angles with a limit (IK outputs)
    finite_checks: list[str]  # every non-constant result and every value that divides
    finite_condition: str  # the finite_checks as one (wrapped) condition
    # the contact IK's test of its result (spec.unachievable): the FK function, its inputs
    # and the argument asked for; the FK functions declared before this one
    achieved: dict | None = None
    declare: tuple = ()


@dataclass(frozen=True)
class _Body:
    reads: list[str]
    lines: list[str]
    outputs: list[tuple[int, str]]
    ops: int
    finite_checks: list[str]


def _body(fn: LoweredFunction, printer: CCodePrinter, read: set[sp.Symbol],
          context: str = "p", trusted: frozenset[sp.Symbol] = frozenset()) -> _Body:
    """The C of ``fn``'s scalar statements (``printing.statements``): the reads of parameters
    (from the pointer ``context``: the parameters or the prepared values) and argument
    components, the locals, the output assignments (index, value), the operation count and the
    values to test with isfinite(). ``read`` and ``trusted`` are ``statements``'."""
    real = f"{printer.prefix}_REAL"
    body = statements(fn, read, trusted)
    reads = [f"const {real} {s.name} = {context}->{s.name};" for s in body.parameters]
    if not body.parameters:
        reads.append(f"(void){context};")
    for arg in fn.spec.arguments:
        used = body.components[arg.name]
        reads += [f"const {real} {c.name} = {arg.name}[{i}];" for i, c in used]
        if not used:
            reads.append(f"(void){arg.name};")
    lines = []
    for item in body.definitions:
        if isinstance(item, LoopStatements):
            lines += _loop_lines(item, printer)
        else:
            sym, expr = item
            const = "" if sym in body.state else "const "  # a loop reassigns its state
            lines.append(f"{const}{real} {sym.name} = {printer.doprint(expr)};")
    outputs = [(k, v.name if v.is_Symbol else printer.doprint(v)) for k, v in body.outputs]
    return _Body(reads, lines, outputs, body.ops, [s.name for s in body.finite_checks])


def _loop_lines(loop: LoopStatements, printer: CCodePrinter) -> list[str]:
    """A fixed loop: its pass's locals, the test of those that divide (every pass), then the
    state reassigned."""
    real = f"{printer.prefix}_REAL"
    lines = [f"for (int _pass = 0; _pass < {loop.count}; ++_pass) {{ /* "
             f"{comment_text(loop.note)} */"]
    lines += [f"    const {real} {sym.name} = {printer.doprint(expr)};"
              for sym, expr in loop.definitions]
    if loop.finite_checks:
        lines += [f"    if (!({_condition([s.name for s in loop.finite_checks], 14)})) {{",
                  f"        return {printer.prefix}_ERR_SINGULAR;", "    }"]
    lines += [f"    {s.name} = {v.name};" for s, v in zip(loop.state, loop.next)]
    return lines + ["}"]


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
            outputs=body.outputs, size=size, ops=body.ops, can_fail=spec.can_fail, note=spec.note,
            steer_checks=steer_checks, finite_checks=body.finite_checks,
            finite_condition=_condition(body.finite_checks),
            achieved=_achieved(spec),
        ))
    return _declared(out)


def _achieved(spec) -> dict | None:
    """What an IK whose twist may not be achievable calls to test its result: the FK of the
    same variant (plain or _prepared), its inputs and the argument it must reproduce."""
    if not spec.unachievable:
        return None
    suffix = "_prepared" if spec.name.endswith("_prepared") else ""
    if spec.name.startswith("ik_local"):
        return {"function": "fk_local" + suffix, "inputs": "u", "asked": "twist"}
    return {"function": "fk_global" + suffix, "inputs": "pose, u", "asked": "pose_dot"}


def _declared(functions: list[_CFunction]) -> list[_CFunction]:
    """``functions`` with the FK functions an IK calls declared before the first IK that
    calls them (they are defined after it)."""
    by_name = {f.name: f for f in functions}
    declared: set[str] = set()
    out = []
    for f in functions:
        if f.achieved is not None:
            later = [by_name[name] for name in
                     (f.name.replace("ik_local", "fk_local").replace("ik_global", "fk_local"),
                      f.name.replace("ik_local", "fk_global").replace("ik_global", "fk_global"))
                     if name in by_name and name not in declared]
            declared.update(g.name for g in later)
            f = dataclasses.replace(f, declare=tuple(later))
        out.append(f)
    return out


def _prepare(model: KinematicModel, printer: CCodePrinter, stage: ParameterStage) -> dict:
    """The ``<robot>_prepare`` function and the fields of ``<robot>_prepared_t``."""
    (fn,) = _functions(model, printer, [stage.prepare])
    fields = [{"name": f.symbol.name, "description": f.description} for f in stage.fields]
    return {"function": fn, "fields": fields}


def render(model: KinematicModel, precision: str = "double", lowered: Lowered | None = None
           ) -> list[tuple[str, str]]:
    """[(file name, text)] of the C header; ``precision`` is the default of <ROBOT>_REAL;
    ``lowered``: the model's (``printing.lowered``), if the caller has it."""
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
    lowered = lowered or lowered_of(model)
    functions = _functions(model, printer, lowered.functions)
    stage = lowered.stage
    prepared = _functions(model, printer, stage.functions, "pp",
                          frozenset(f.symbol for f in stage.fields))
    prepare = _prepare(model, printer, stage)
    return [render_template(
        "c", "ROBOT.h.jinja", robot.name, filters={"c_comment": comment_text},
        robot=robot, model=model, info=provenance(model), prefix=prefix, lower=robot.name,
        precision=precision, params=params, functions=functions, prepared=prepared,
        prepare=prepare,
        n_inputs=len(model.inputs), n_speeds=len(model.speeds), n_steers=len(model.steers),
        inputs=[f"{s.name} [{u}]" for s, u in zip(model.inputs, model.input_units)],
        total_ops=sum(f.ops for f in functions),
        prepared_ops=sum(f.ops for f in prepared),
        partial=model.inverse.partial,
        steer_limits=[f"{s.name} +-{_limit(limit, printer)[1]} deg"
                      for s, limit in robot.steer_limits.items() if limit is not None],
    )]


def operation_counts(model: KinematicModel, prepared: bool = False) -> dict[str, int]:
    """Operations (after CSE, matrix products unrolled) of each C function; ``prepared``: of
    the ``_prepared`` variants, and of ``prepare`` itself."""
    printer = CCodePrinter(model.robot.name.upper())
    lowered = lowered_of(model)
    if not prepared:
        return {f.name: f.ops for f in _functions(model, printer, lowered.functions)}
    stage = lowered.stage
    counts = {f.name: f.ops for f in _functions(model, printer, stage.functions, "pp",
                                                frozenset(f.symbol for f in stage.fields))}
    return {"prepare": _prepare(model, printer, stage)["function"].ops, **counts}
