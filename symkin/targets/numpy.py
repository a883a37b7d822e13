"""NumPy target: ``<robot>_numpy.py``, a module that imports only NumPy.

Every function broadcasts over leading batch dimensions, takes ``params`` as a dict whose
missing keys default and whose values may be arrays, and works unchanged on dask arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction, argument_slice, lower
from symkin.printing.functions import function_specs
from symkin.printing.numpy_printer import numpy_code
from symkin.targets.render import provenance, render_template

__all__ = ["render", "lowered_functions"]


@dataclass(frozen=True)
class _Step:
    kind: str
    assignments: list[tuple[str, str]]
    entries: list[str]
    shape: tuple[int, ...]
    bind: list[str] | None
    matrix: str | None
    vector: str


def lowered_functions(model: KinematicModel) -> list[LoweredFunction]:
    return [lower(spec, model.parameters) for spec in function_specs(model)]


def _vector_code(fn: LoweredFunction, vector: tuple[sp.Symbol, ...]) -> str:
    for arg in fn.spec.arguments:
        span = argument_slice(arg, vector)
        if span is not None:
            return f"{arg.name}[..., {span[0]}:{span[1]}]"
    return f"_vector({', '.join(s.name for s in vector)})"


def _steps(fn: LoweredFunction) -> list[_Step]:
    steps = []
    for step in fn.steps:
        steps.append(_Step(
            kind=step.kind,
            assignments=[(a.symbol.name, numpy_code(a.expr)) for a in step.assignments],
            entries=[numpy_code(e) for e in step.entries],
            shape=fn.spec.output.shape if (step.bind is None and step.matrix is None)
            else step.shape,
            bind=[s.name for s in step.bind] if step.bind is not None else None,
            matrix=step.matrix,
            vector=_vector_code(fn, step.vector) if step.kind == "matvec" else "",
        ))
    return steps


def render(model: KinematicModel) -> list[tuple[str, str]]:
    """[(file name, text)] of the NumPy module."""
    robot = model.robot
    functions = lowered_functions(model)
    params = [
        {"name": p.name, "value": repr(float(p.value)), "unit": p.unit,
         "description": p.description}
        for p in robot.parameters
    ]
    return [render_template(
        "numpy", "ROBOT_numpy.py.jinja", robot.name,
        robot=robot, model=model, info=provenance(model), params=params,
        inputs=[{"name": s.name, "unit": u} for s, u in zip(model.inputs, model.input_units)],
        functions=[{"fn": fn, "steps": _steps(fn)} for fn in functions],
        total_ops=sum(fn.ops for fn in functions),
        param_names=repr(tuple(p.name for p in robot.parameters)),
        input_names=repr(tuple(s.name for s in model.inputs)),
        input_units=repr(tuple(model.input_units)),
        steer_names=repr(tuple(s.name for s in model.steers)),
        steer_limits=repr({w.steer.name: None if w.steer_limit is None
                           else float(w.steer_limit) for w in robot.steered}),
    )]
