"""NumPy target: ``<robot>_numpy.py``, a module that imports only NumPy (and the standard
library).

Every function broadcasts over leading batch dimensions, takes ``params`` as a mapping whose
missing keys default and whose values may be arrays, and works unchanged on dask arrays.
Where the C header returns an error code the module warns instead and returns the values:
``SingularWarning`` when a result of a function that divides is not finite,
``SteeringLimitWarning`` when a steering angle (an IK result or a steering input) exceeds its
wheel's limit, ``TwistNotAchievableWarning`` when the contact IK is asked for a velocity the
robot cannot achieve (it returns the inputs of the nearest achievable one).
``wheel_angles(steering, params=None)``, each steered wheel's steering angle, exists for
robots with steered wheels only (``printing.functions``), as in every target.
"""

from __future__ import annotations

import textwrap

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction, divides
from symkin.printing.lowered import Lowered
from symkin.printing.lowered import lowered as lowered_of
from symkin.printing.spec import default_values, steer_limit_values
from symkin.printing.steps import PrintedStep, print_steps, read_names
from symkin.targets.numpy.printer import numpy_code
from symkin.targets.render import provenance, render_template

__all__ = ["render"]


def _steps(fn: LoweredFunction) -> list[PrintedStep]:
    return print_steps(
        fn, numpy_code,
        argument_slice_code=lambda name, start, stop: f"{name}[..., {start}:{stop}]",
        locals_vector_code=lambda names: f"_vector({', '.join(names)})",
    )


def _can_be_singular(fn: LoweredFunction) -> bool:
    """Whether a result of ``fn`` can be non-finite although its inputs are finite."""
    return any(divides(e) for step in fn.steps
               for e in [a.expr for a in step.assignments] + list(step.entries))


def _function(model: KinematicModel, fn: LoweredFunction) -> dict:
    """What the template needs of one function: its printed steps, whether its result is
    tested for finiteness, and which steering angles it tests against their limits."""
    limited = any(limit is not None for limit in model.robot.steer_limits.values())
    names = {a.name for a in fn.spec.arguments}
    steer_in = []
    if limited and "u" in names:
        steer_in.append({"name": "u", "limits": "_LIMITED_U"})
    if limited and "steering" in names:
        steer_in.append({"name": "steering", "limits": "_LIMITED_STEERING"})
    name = fn.spec.name.removesuffix("_prepared")
    achieved = ""
    if fn.spec.unachievable:  # FK of the result, beside what was asked
        prepared = fn.spec.name != name
        fk = ("_" if prepared else "") + ("fk_local" if name == "ik_local" else "fk_global") \
            + ("_prepared" if prepared else "")
        context = "pp" if prepared else "params"
        achieved = (f"twist, {fk}(u, {context})" if name == "ik_local"
                    else f"pose_dot, {fk}(pose, u, {context})")
    return {
        "fn": fn,
        "name": name,
        "achieved": achieved,
        "steps": _steps(fn),
        "read": read_names(fn),
        "singular": _can_be_singular(fn),
        "steer_out": limited and fn.spec.name.removesuffix("_prepared") in ("ik_local",
                                                                              "ik_global"),
        "steer_in": steer_in,
    }


def render(model: KinematicModel, lowered: Lowered | None = None) -> list[tuple[str, str]]:
    """[(file name, text)] of the NumPy module; ``lowered``: the model's (``printing.lowered``),
    if the caller has it."""
    robot = model.robot
    lowered = lowered or lowered_of(model)
    functions = [_function(model, fn) for fn in lowered.functions]
    stage = lowered.stage
    prepared = [_function(model, fn) for fn in stage.functions]
    (step,) = _steps(stage.prepare)
    prepare = {"fn": stage.prepare, "step": step, "singular": _can_be_singular(stage.prepare),
               "fields": [{"name": f.symbol.name, "description": f.description}
                          for f in stage.fields]}
    params = [
        {"name": d.parameter.name, "value": repr(float(d.value)), "unit": d.parameter.unit,
         "description": d.parameter.description, "note": d.note}
        for d in default_values(robot)
    ]
    example = robot.parameters[0]
    return [render_template(
        "numpy", "ROBOT_numpy.py.jinja", robot.name,
        robot=robot, model=model, info=provenance(model), params=params,
        inputs=[{"name": s.name, "unit": u} for s, u in zip(model.inputs, model.input_units)],
        functions=functions, prepared=prepared, prepare=prepare,
        total_ops=sum(f["fn"].ops for f in functions),
        singular_functions=textwrap.wrap(
            ", ".join(f["fn"].spec.name for f in functions if f["singular"]), 70),
        limited=any(limit is not None for limit in steer_limit_values(robot).values()),
        partial=model.inverse.partial,
        params_example=repr({example.name: float(example.value)}),
        param_names=repr(tuple(p.name for p in robot.parameters)),
        param_units=repr(tuple(p.unit for p in robot.parameters)),
        input_names=repr(tuple(s.name for s in model.inputs)),
        input_units=repr(tuple(model.input_units)),
        steer_names=repr(tuple(s.name for s in model.steers)),
        steer_limits=repr(steer_limit_values(robot)),
    )]
