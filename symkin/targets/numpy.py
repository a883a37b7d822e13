"""NumPy target: ``<robot>_numpy.py``, a module that imports only NumPy.

Every function broadcasts over leading batch dimensions, takes ``params`` as a dict whose
missing keys default and whose values may be arrays, and works unchanged on dask arrays.
"""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.printing.numpy_printer import numpy_code
from symkin.printing.steps import PrintedStep, lowered_functions, print_steps
from symkin.targets.render import provenance, render_template

__all__ = ["render"]


def _steps(fn) -> list[PrintedStep]:
    return print_steps(
        fn, numpy_code,
        argument_slice_code=lambda name, start, stop: f"{name}[..., {start}:{stop}]",
        locals_vector_code=lambda names: f"_vector({', '.join(names)})",
    )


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
