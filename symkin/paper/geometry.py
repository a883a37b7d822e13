"""The robots section: Figure 12 (the layouts) and Tables A1-A4 (parameters and wheels)."""

from __future__ import annotations

import math

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.paper import numbers
from symkin.paper.settings import PHYSICS_ROBOTS, ROBOTS, Files, Models, PaperSettings, Robots
from symkin.physics import outlines
from symkin.sim import outline_plots, plots
from symkin.targets.mjcf.writer import mjcf_xml


def input_names(model: KinematicModel) -> str:
    """The model's inputs with their units, "(v_left [m/s], v_right [m/s])"."""
    return "(" + ", ".join(f"{s.name} [{unit}]" for s, unit in
                           zip(model.inputs, model.input_units)) + ")"


def _value(expr: sp.Expr, values: dict, degrees: bool = False) -> str:
    """A geometry expression's value at ``values`` (4 digits; in deg if ``degrees``), with
    the expression after it when it is not a plain number: "0.2 (L/2)"."""
    expr = sp.sympify(expr)
    number = float(expr.xreplace(values))
    text = numbers.short(math.degrees(number) if degrees else number)
    return text if expr.is_Rational else f"{text} ({sp.sstr(expr)})"


def geometry_rows(model: KinematicModel) -> list[tuple[str, str, str, str]]:
    """(name, nominal value, unit, description) of every parameter of the robot, in the
    description's order (the mounting misalignments included)."""
    return [(p.name, numbers.short(float(p.value)), p.unit, p.description)
            for p in model.robot.parameters]


def _limit(limit: sp.Expr | None, values: dict) -> str:
    """", limit 40 deg" for a steering limit (rad), "" for none."""
    if limit is None:
        return ""
    return f", limit {numbers.short(math.degrees(float(sp.sympify(limit).xreplace(values))))} deg"


def _steering_cell(model: KinematicModel, wheel, values: dict) -> str:
    """How a wheel steers: its own input and limit, the coupling that makes it follow
    declared steering inputs (and their limits), or "-"."""
    robot = model.robot
    if not wheel.kind.steers:
        return "-"
    if wheel.steer is not None:
        return f"input {wheel.steer.name}" + _limit(wheel.steer_limit, values)
    limits = robot.steer_limits
    inputs = [s for s in robot.steer_inputs if wheel.coupling.has(s)]
    return (f"coupled to input {', '.join(s.name for s in inputs)}: "
            f"{sp.sstr(wheel.coupling)}" + "".join(_limit(limits[s], values) for s in inputs))


def wheel_rows(model: KinematicModel) -> list[tuple[str, ...]]:
    """One row per wheel at the nominal values: number, name, type, driven, x, y [m], alpha,
    beta, gamma [deg], radius [m], steering (input and limit, the coupling of a wheel that
    follows declared steering inputs, or "-")."""
    values = model.robot.nominal()
    rows = []
    for number, w in enumerate(model.robot.wheels, start=1):
        steering = _steering_cell(model, w, values)
        rows.append((str(number), w.name, str(w.type), "yes" if w.driven else "no",
                     _value(w.x, values), _value(w.y, values),
                     _value(w.alpha, values, True), _value(w.beta, values, True),
                     _value(w.gamma, values, True), _value(w.radius, values), steering))
    return rows


def section(models: Models, robots: Robots, settings: PaperSettings, files: Files
              ) -> list[str]:
    """The robots section: Figure 12 (the robots as simulated, from their MJCF models),
    Figure 12b (the layouts, wheels numbered) and a parameter and a wheel table per robot."""
    contact = None if settings.swedish_contact is None else SwedishContact(
        settings.swedish_contact)
    files["fig12_robots.png"] = outline_plots.plot_outlines(
        "Figure 12: the robots as the physics runs simulate them (from above)",
        [(f"{models[name].robot.title} ({name})",
          [(o.kind, o.polygon) for o in outlines.top_view(mjcf_xml(
              models[name], swedish_contact=contact))]) for name in PHYSICS_ROBOTS])
    files["fig12b_layouts.png"] = plots.plot_layouts(
        "Figure 12b: the four robots (body frame, nominal geometry)",
        [(models[name].robot.title, robots[name]) for name in ROBOTS])
    swedish = "their Swedish wheels " + (
        "as one ideal contact each (a capsule along the rollers' free direction)"
        if contact is SwedishContact.IDEAL else "with every passive roller's spheres")
    d_left, d_right = (math.degrees(d) for d in settings.misalignment)
    md = ["## The robots (the paper's Figure 12 and Appendix A)", "",
          "The presets' geometry, every parameter at its nominal value (SI units). Wheel "
          "positions are contact points in the body frame (x forward, y left); alpha, beta "
          "and gamma are the polar angle of the position, the axle angle and the "
          "roller angle (Siegwart's convention; framework.md). The misalignments are 0 "
          f"except in Section 5.3 (delta_left = {d_left:g} deg, delta_right = {d_right:g} deg) "
          "and in the Monte Carlo analysis.", "",
          "![Figure 12](fig12_robots.png)",
          "*Figure 12. The robots as MuJoCo simulates them, seen from above: every geom of "
          "their MJCF models (`symkin derive ROBOT --emit mjcf`, with the physics settings "
          "below) projected onto the ground in the body frame: the chassis box, the wheels "
          f"(ellipsoids; hubs of Swedish wheels), {swedish}, and the frictionless balls that "
          "hold up a robot on one axle (`diffdrive`).*", "",
          "![Figure 12b](fig12b_layouts.png)",
          "*Figure 12b. The four robots in their body frames (x_m red, y_m green): body "
          "outline, wheels as rectangles of their diameter by their width (the presets give "
          f"no width: drawn {plots.WHEEL_WIDTH:g} x the radius), numbered in the "
          "description's order (the order of the inputs). White strokes on a Swedish wheel: "
          "the axis of the roller touching the ground, at gamma from the wheel's rolling "
          "direction (the rollers seen from above are its mirror image).*", ""]
    for index, name in enumerate(ROBOTS, start=1):
        model = models[name]
        md += [f"**Table A{index}.** {model.robot.title} (`{name}`): parameters.", "",
               "| parameter | value | unit | description |", "|---|---|---|---|"]
        md += [f"| {n} | {v} | {u} | {d} |" for n, v, u, d in geometry_rows(model)]
        md += ["", f"Wheels of `{name}` (inputs {input_names(model)}):", "",
               "| # | wheel | type | driven | x [m] | y [m] | alpha [deg] | beta [deg] | "
               "gamma [deg] | radius [m] | steering |", "|---|---|---|---|---|---|---|---|---|"
               "---|---|"]
        md += ["| " + " | ".join(row) + " |" for row in wheel_rows(model)]
        md.append("")
    return md
