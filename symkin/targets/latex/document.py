r"""The kinematic-model document's content, shared by the LaTeX and Markdown targets.

``content(model, text, superscript)`` is everything the document states (parameters, wheels,
inputs, coupled steering, structural class and forward rule, the skid-steer effective track
and ``equations(model)``) as template fields of three kinds:

- text: a description's text field, already through the format's ``text`` escaping;
- math: LaTeX math without delimiters (both formats print math as LaTeX, through
  ``LatexNames``), None where a table has nothing to show;
- prose: a fixed sentence with inline ``$...$`` math (captions, the rule, the class), plain
  outside the math: valid as LaTeX source as written, and as Markdown once its text is escaped.

Every display carries a marker, ``ROBOT KIND [OPTIONS]`` (the contract with ``symkin
verify-doc``; the format writes it as a comment on the line before the display): KIND is the
equation's key without ``_misaligned``, ``define`` for a named term (defining its symbol for
the equations after it), ``coupling`` for a coupled wheel's steering angle and
``effective_track`` for the skid-steer chi; the nominal forms (misalignments at zero) and the
terms they use carry ``delta=0``.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import sympy as sp

from symkin.derivation.contact import effective_track
from symkin.derivation.model import KinematicModel
from symkin.derivation.simplify import Folding
from symkin.description.expressions import ExpressionError, parse_expression
from symkin.description.schema import Parameter
from symkin.printing.lowered import lowered
from symkin.printing.spec import default_values
from symkin.targets.latex.printer import LatexNames, display

__all__ = ["content", "equations", "marker", "NOMINAL"]

NOMINAL = "delta=0"  # the marker option of a form printed with the misalignments at zero

# what each forward rule means, in words (keyed by ForwardSolution.kind and .latex)
_RULE_NOTES = {
    ("inverse", r"J^{\#} = J^{-1}"): "$J$ is square",
    ("pseudo-inverse", r"J^{\#} = J^{+} = (J^\top J)^{-1} J^\top"):
        "least squares: the robot is redundant",
    ("constrained", r"J^{\#} = \Sigma\,(J \Sigma)^{-1}"):
        r"admissible motions $\xi_m = \Sigma \eta$",
    ("constrained", r"J^{\#} = \Sigma\,(\mathbf{1}^\top J \Sigma)^{-1}\,\mathbf{1}^\top"):
        r"admissible motions $\xi_m = \Sigma \eta$, $\eta$ from the sum of the driven wheels' "
        "equations: the paper's rule",
    ("constrained",
     r"J^{\#} = \Sigma\,\big((J\Sigma)^\top J \Sigma\big)^{-1} (J\Sigma)^\top"):
        r"least squares over the admissible motions $\xi_m = \Sigma \eta$",
    ("stacked",
     r"J^{\#} = (B^\top B)^{-1} J^\top,\quad B = \begin{bmatrix} J \\ C_1 \end{bmatrix}"):
        "least squares over all rolling and sliding constraints: independently steered wheels",
    ("contact", r"J^{\#} = (A^\top A + w_{\perp} B^\top B)^{-1} A^\top"):
        r"the contact-consistent model: the twist that minimises the squared contact-point "
        r"velocity residuals, the rolling rows $A$ of the driven wheels (in m/s) and the "
        r"sliding rows $B$ of the fixed and steered wheels at their actual angles, weighted by "
        r"$w_{\perp}$, the ratio of lateral to longitudinal contact stiffness",
}


def marker(model: KinematicModel, kind: str, *options: str) -> str:
    """A display's marker, ``ROBOT KIND [OPTIONS]`` (without the comment around it)."""
    return " ".join((model.robot.name, kind, *options))


def _rule(model: KinematicModel) -> str:
    """The forward rule as prose: the formula, and what it means when known."""
    forward = model.forward
    note = _RULE_NOTES.get((forward.kind, forward.latex))
    return f"${forward.latex}$" + (f" ({note})" if note else "")


def _inverse_rule(model: KinematicModel) -> str:
    """The contact inverse as prose ("" for the rolling IK, which the equations show)."""
    inverse = model.inverse
    if inverse.kind != "contact":
        return ""
    if model.steers:  # derivation.steered_inverse
        search = (f"the steering $\\sigma^*$ within the limits of least residual "
                  f"$\\lVert (I - K K^{{+}}) \\xi \\rVert^2 = (n^\\top \\xi)^2 / n^\\top n$ "
                  f"($M = A^\\top A + w_{{\\perp}} B^\\top B$, $n_A$ the normal of two "
                  f"independent rolling rows), from the best of the rolling IK's steering, "
                  f"the roots of $n^\\top \\xi$ where they have a closed form and a grid, "
                  f"refined by {inverse.steps} safeguarded Newton steps (a loop in the "
                  "generated code); then ")
        return (f"${inverse.latex}$: " + search + "the least-norm wheel speeds "
                f"$K(\\sigma^*)^{{+}} \\xi$ of the contact model's $\\xi_m = K u$ "
                f"($K = J^{{\\#}}$, of rank {inverse.rank}); for a twist no steering achieves, "
                "the inputs of the nearest achievable one, which the generated code reports")
    return (f"${inverse.latex}$, the Moore-Penrose inverse of the contact model's "
            f"$\\xi_m = K u$ ($K = J^{{\\#}}$, of rank {inverse.rank} at nominal "
            "misalignment): the least-norm inputs that give an achievable twist"
            + ("; for a twist outside the range of $K$, the inputs of the nearest achievable "
               "one (least squares), which the generated code reports" if inverse.partial
               else ""))


def _written(p: Parameter, names: LatexNames) -> str:
    r"""A parameter's nominal value as the description wrote it (``0.0895``, ``30^\circ``,
    ``pi/2``); the exact value when the writing is not available."""
    if p.written is not None:
        try:
            shown = parse_expression(p.written, {}, display=True)  # type: ignore[call-arg]
        except (TypeError, ExpressionError):  # a parser without display, or not parseable
            shown = None
        if shown is not None:
            return names(shown)
    return names(p.value)


def equations(model: KinematicModel) -> list[dict]:
    """The displayed equations: key, left-hand side, display (terms + matrix), caption, and
    the markers of the equation and of its terms. Built once per model (the LaTeX and the
    Markdown document show the same; the bounded simplification of the displays is most of a
    document's time)."""
    return lowered(model).part("document equations", _equations)


def _equations(model: KinematicModel) -> list[dict]:
    names = LatexNames(model)
    # the nominal forms (misalignments at zero): J#, fk_global, df/dq and df/du share J#'s terms
    zero = Folding({d: sp.Integer(0) for d in model.robot.misalignments})
    speeds = r"\begin{bmatrix} %s \end{bmatrix}" % r" \\ ".join(
        names(s) for s in model.inputs)
    eqs = []

    def add(key: str, lhs: str, value: object, nominal: bool, caption: str,
            expand: bool = True, simplify: bool = False) -> None:
        shown = display(key, value, names, zero if nominal else None, expand, simplify)
        options = (NOMINAL,) if nominal else ()
        eqs.append({"key": key, "lhs": lhs, "caption": caption, "display": shown,
                    "marker": marker(model, key.removesuffix("_misaligned"), *options),
                    "term_marker": marker(model, "define", *options)})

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
    if model.contact is not None:
        add("B", "B", model.contact.B, True, "Sliding rows of the contact model ($B \\xi_m$: "
            "the contact-point velocity across each fixed and steered wheel).")
    if model.sigma is not None:
        add("Sigma", r"\Sigma", model.sigma, True,
            r"Admissible-motion basis, $\xi_m = \Sigma \eta$, $C_1 \Sigma = 0$.")
    contact_ik = model.inverse.kind == "contact"
    # the steered contact IK's Newton steps are stated as a rule (``_inverse_rule``), not
    # printed: as a display they are hundreds of terms that say less than the rule
    searched = model.ik_iterated is not None
    if model.steers and not searched:
        add("ik", speeds, model.ik, True,
            "Inverse kinematics with the steering angles." + steering_note, expand=False)
    elif contact_ik and not searched:
        add("ik", speeds, model.ik, True,
            f"Inverse kinematics of the contact model, ${model.inverse.latex}$.")
    add("jsharp", r"J^{\#}", model.jsharp, True,
        f"Forward kinematics $\\xi_m = J^{{\\#}} u$; rule: ${model.forward.latex}$.")
    add("fk_global", r"\begin{bmatrix} \dot{x} \\ \dot{y} \\ \dot{\theta} \end{bmatrix}",
        model.fk_global, True, r"Global forward kinematics $\dot q = R(\theta) J^{\#} u$.")
    if not searched:
        add("ik_global", speeds, model.ik_global, True,
            r"Global inverse kinematics $u = K^{+} R(\theta)^\top \dot q$." if contact_ik
            else r"Global inverse kinematics $u = J R(\theta)^\top \dot q$.",
            expand=not model.steers)
    add("dfdq", r"\frac{\partial f}{\partial q}", model.dfdq, True,
        r"State Jacobian of $\dot q = f(q, u)$.")
    add("dfdu", r"\frac{\partial f}{\partial u}", model.dfdu, True,
        r"Input Jacobian of $\dot q = f(q, u)$.")
    add("J_misaligned", r"J(\delta)", model.J, False,
        r"IK Jacobian with mounting misalignments ($\beta_i \to \beta_i + \delta_i$).",
        simplify=True)
    add("jsharp_misaligned", r"J^{\#}(\delta)", model.jsharp, False,
        "Forward kinematics with mounting misalignments, through named terms.")
    if model.steers and not contact_ik:  # the steered contact IK's steps: the prose rule
        add("ik_misaligned", speeds, model.ik, False,
            "Inverse kinematics with mounting misalignments.")
    return eqs


def _limit(limit: sp.Expr | None, names: LatexNames) -> str | None:
    """A steering limit in degrees when that is exact, else in radians (None: no limit)."""
    if limit is None:
        return None
    degrees = sp.sympify(limit * 180 / sp.pi)
    if degrees.is_Rational:
        return r"\pm %s^\circ" % names(degrees)
    return r"\pm %s\,\mathrm{rad}" % names(limit)


def _wheel_rows(model: KinematicModel, names: LatexNames, text: Callable[[str], str]
                ) -> list[dict]:
    """One row a wheel: name (text), type (prose), the geometry (math; gamma None unless
    it has rollers), driven (text), the steering limit (math, None: none) or coupled."""
    rows = []
    for w in model.robot.wheels:
        rows.append({
            "name": text(w.name),
            "type": w.type.value + (r" ($\gamma$)" if w.kind.has_rollers else ""),
            "x": names(w.x), "y": names(w.y),
            "beta": names(w.beta) + (f" + {names(w.steering)}" if w.steer is not None else
                                     r" + \beta_{s%s}" % w.label if w.coupling is not None
                                     else ""),
            "gamma": names(w.gamma) if w.kind.has_rollers else None,
            "radius": names(w.radius),
            "driven": "yes" if w.driven else "no",
            "delta": names(w.delta),
            "coupled": w.coupling is not None,
            "limit": _limit(w.steer_limit, names) if w.coupling is None else None,
        })
    return rows


def _effective_track(model: KinematicModel, names: LatexNames) -> dict | None:
    """The skid-steer effective track (derivation.contact.effective_track) as LaTeX, with
    its value at the nominal parameters."""
    found = effective_track(model.robot)
    if found is None:
        return None
    track, chi = found
    nominal = {k: float(v) for k, v in model.robot.nominal().items()}
    return {"track": names(track), "chi": names(chi),
            "value": format(float(chi.xreplace(nominal)), ".4g"),
            "marker": marker(model, "effective_track")}


def _coupled(model: KinematicModel, names: LatexNames, text: Callable[[str], str]
             ) -> list[dict]:
    """Each declared steering input and the angles of the wheels that follow it."""
    out = []
    for s in model.robot.steering:
        wheels = [{"symbol": r"\beta_{s%s}" % w.label, "angle": names(w.coupling),
                   "marker": marker(model, "coupling")} for w in model.robot.steered
                  if w.coupling is not None and w.coupling.has(s.symbol)]
        out.append({"symbol": names(s.symbol), "name": text(s.name),
                    "x": names(s.x), "y": names(s.y), "limit": _limit(s.limit, names),
                    "description": text(s.description), "wheels": wheels})
    return out


def content(model: KinematicModel, text: Callable[[str], str],
            superscript: Callable[[str], str]) -> dict:
    """The document's template fields, text fields through ``text`` and the exponents of
    units (``kg m^2``) through ``superscript``."""
    robot = model.robot
    names = LatexNames(model)

    def unit(written: str) -> str:
        parts = re.split(r"\^(-?[0-9]+)", written)
        return "".join(text(p) if i % 2 == 0 else superscript(p) for i, p in enumerate(parts))

    params = [
        {"symbol": p.latex, "name": text(p.name), "value": _written(p, names),
         "unit": unit(p.unit), "description": text(p.description)}
        for p in robot.parameters
    ]
    inputs = [{"symbol": names(s), "name": text(s.name), "unit": unit(u)}
              for s, u in zip(model.inputs, model.input_units)]
    calibrated = [{"symbol": d.parameter.latex, "value": d.shown,
                   "unit": unit(d.parameter.unit)}
                  for d in default_values(robot) if d.source is not None]
    return {
        "robot": robot, "model": model,
        "title": text(robot.title), "summary": text(robot.summary),
        "reference": text(robot.reference),
        "speed_unit": unit(model.speed_unit), "rule": _rule(model),
        "inverse_rule": _inverse_rule(model),
        "structure": model.structure.describe_latex(),
        "params": params, "wheels": _wheel_rows(model, names, text), "inputs": inputs,
        "equations": equations(model), "track": _effective_track(model, names),
        "coupled": _coupled(model, names, text), "calibrated": calibrated,
        "calibrated_from": text(robot.calibrated_from),
    }
