"""LaTeX target: ``<robot>.tex``, a standalone document of the derived model.

Nominal forms (delta = 0) are simplified per entry as a paper would print them; misaligned
forms are printed through named intermediate terms. Every equation carries a
``% symkin-eq: <key>`` marker (terms: ``% symkin-term: <key> <name>``) so the tests can parse
each entry back and compare it with the model.
"""

from __future__ import annotations

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import WheelType
from symkin.printing.latex_printer import LatexNames, display
from symkin.targets.render import provenance, render_template

__all__ = ["render", "equations"]


def _escape(text: str) -> str:
    for a, b in (("\\", r"\textbackslash{}"), ("_", r"\_"), ("&", r"\&"), ("%", r"\%"),
                 ("#", r"\#"), ("$", r"\$"), ("{", r"\{"), ("}", r"\}"), ("^", r"\^{}"),
                 ("~", r"\~{}")):
        text = text.replace(a, b)
    return text


def equations(model: KinematicModel) -> list[dict]:
    """The displayed equations: key, left-hand side, display (terms + matrix), caption."""
    names = LatexNames(model)
    zero = {d: sp.Integer(0) for d in model.robot.misalignments}
    speeds = r"\begin{bmatrix} %s \end{bmatrix}" % r" \\ ".join(
        names(s) for s in model.inputs)
    eqs = []

    def add(key: str, lhs: str, value: object, nominal: bool, caption: str,
            expand: bool = True) -> None:
        eqs.append({"key": key, "lhs": lhs, "caption": caption,
                    "display": display(key, value, names, zero if nominal else None, expand)})

    steering_note = (
        r" Steering angles $\beta_s = \arctan(v_\perp / v_\parallel)$ folded into "
        r"$(-\pi/2, \pi/2]$, written as $\operatorname{atan}_2(\sigma v_\perp, "
        r"\sigma v_\parallel)$ with $\sigma = 2H(v_\parallel) - 1$ and $H$ the unit step, "
        r"$H(0) = 1$; $v_\parallel, v_\perp$ are the contact-point velocity along and across "
        "the wheel at zero steering."
    )

    add("J", "J", model.J, True, "IK Jacobian: rolling constraints of the driven wheels, "
        r"normalised to wheel speed ($u = J \xi_m$).")
    if model.C1.rows:
        add("C1", "C_1", model.C1, True, "Sliding constraints ($C_1 \\xi_m = 0$).")
    if model.sigma is not None:
        add("Sigma", r"\Sigma", model.sigma, True,
            r"Admissible-motion basis, $\xi_m = \Sigma \eta$, $C_1 \Sigma = 0$.")
    if model.steers:
        add("ik", speeds, model.ik, True,
            "Inverse kinematics with the steering angles." + steering_note, expand=False)
    add("jsharp", r"J^{\#}", model.jsharp, True,
        f"Forward kinematics $\\xi_m = J^{{\\#}} u$; rule: ${model.forward.latex}$.")
    add("fk_global", r"\begin{bmatrix} \dot{x} \\ \dot{y} \\ \dot{\theta} \end{bmatrix}",
        model.fk_global, True, r"Global forward kinematics $\dot q = R(\theta) J^{\#} u$.")
    add("ik_global", speeds, model.ik_global, True,
        r"Global inverse kinematics $u = J R(\theta)^\top \dot q$.",
        expand=not model.steers)
    add("dfdq", r"\frac{\partial f}{\partial q}", model.dfdq, True,
        r"State Jacobian of $\dot q = f(q, u)$.")
    add("dfdu", r"\frac{\partial f}{\partial u}", model.dfdu, True,
        r"Input Jacobian of $\dot q = f(q, u)$.")
    add("J_misaligned", r"J(\delta)", model.J, False,
        r"IK Jacobian with mounting misalignments ($\beta_i \to \beta_i + \delta_i$).")
    add("jsharp_misaligned", r"J^{\#}(\delta)", model.jsharp, False,
        "Forward kinematics with mounting misalignments, through named terms.")
    if model.steers:
        add("ik_misaligned", speeds, model.ik, False,
            "Inverse kinematics with mounting misalignments.")
    return eqs


def _wheel_rows(model: KinematicModel, names: LatexNames) -> list[dict]:
    rows = []
    for w in model.robot.wheels:
        rows.append({
            "name": _escape(w.name),
            "type": w.type.value + (r" ($\gamma$)" if w.type is WheelType.SWEDISH else ""),
            "x": names(w.x), "y": names(w.y),
            "beta": names(w.beta) + (f" + {names(w.steer)}" if w.steer is not None else ""),
            "gamma": names(w.gamma) if w.type is WheelType.SWEDISH else "--",
            "radius": names(w.radius),
            "driven": "yes" if w.driven else "no",
            "delta": names(w.delta),
            "limit": "--" if w.steer_limit is None else
            r"\pm %s" % names(sp.nsimplify(w.steer_limit * 180 / sp.pi)) + r"^\circ",
        })
    return rows


def render(model: KinematicModel) -> list[tuple[str, str]]:
    robot = model.robot
    names = LatexNames(model)
    params = [
        {"symbol": p.latex, "name": _escape(p.name), "value": names(p.value),
         "unit": _escape(p.unit),
         "description": _escape(p.description)}
        for p in robot.parameters
    ]
    inputs = [{"symbol": names(s), "name": _escape(s.name), "unit": u}
              for s, u in zip(model.inputs, model.input_units)]
    return [render_template(
        "latex", "ROBOT.tex.jinja", robot.name,
        robot=robot, model=model, info=provenance(model),
        title=_escape(robot.title), summary=_escape(robot.summary),
        reference=_escape(robot.reference), source=_escape(robot.source),
        rule=_escape(model.forward.rule), structure=_escape(model.structure.describe()),
        params=params, wheels=_wheel_rows(model, names), inputs=inputs,
        equations=equations(model),
    )]
