"""CasADi target: ``<robot>_casadi.py``, a module that builds ``casadi.Function`` objects (SX by
default, MX on request) from the same CSE'd expressions as every other target.
``wheel_angles(steering, params)``, each steered wheel's steering angle, exists for robots with
steered wheels only (``printing.functions``), as in every target."""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.printing.cse import LoweredFunction
from symkin.printing.lowered import Lowered
from symkin.printing.lowered import lowered as lowered_of
from symkin.printing.spec import default_values, steer_limit_values
from symkin.printing.steps import print_steps, read_names
from symkin.targets.casadi.printer import casadi_code
from symkin.targets.render import provenance, render_template

__all__ = ["render"]


def _function(fn: LoweredFunction) -> dict:
    return {"fn": fn, "read": read_names(fn), "steps": print_steps(
        fn, casadi_code,
        argument_slice_code=lambda name, start, stop: f"{name}[{start}:{stop}]",
        locals_vector_code=lambda names: f"ca.vertcat({', '.join(names)})")}


def render(model: KinematicModel, lowered: Lowered | None = None) -> list[tuple[str, str]]:
    """[(file name, text)] of the CasADi module; ``lowered``: the model's
    (``printing.lowered``), if the caller has it."""
    robot = model.robot
    lowered = lowered or lowered_of(model)
    functions = [_function(fn) for fn in lowered.functions]
    stage = lowered.stage
    prepared = [_function(fn) for fn in stage.functions]
    names = [f.symbol.name for f in stage.fields]
    params = [{"name": d.parameter.name, "value": repr(float(d.value)),
               "unit": d.parameter.unit, "description": d.parameter.description,
               "note": d.note} for d in default_values(robot)]
    example = robot.parameters[0]
    return [render_template(
        "casadi", "ROBOT_casadi.py.jinja", robot.name,
        robot=robot, model=model, info=provenance(model), params=params,
        param_index={p.name: i for i, p in enumerate(robot.parameters)},
        inputs=[{"name": s.name, "unit": u} for s, u in zip(model.inputs, model.input_units)],
        functions=functions, prepared=prepared, prepare=_function(stage.prepare),
        prepared_index={name: i for i, name in enumerate(names)},
        prepared_names=repr(tuple(names)),
        param_names=repr(tuple(p.name for p in robot.parameters)),
        param_units=repr(tuple(p.unit for p in robot.parameters)),
        params_example=repr({example.name: float(example.value)}),
        input_names=repr(tuple(s.name for s in model.inputs)),
        input_units=repr(tuple(model.input_units)),
        steer_names=repr(tuple(s.name for s in model.steers)),
        steer_limits=repr(steer_limit_values(robot)),
        limited=any(limit is not None for limit in steer_limit_values(robot).values()),
        partial=model.inverse.partial,
    )]
