"""``symkin paper --out DIR``: the kinematic part of the paper's Section 5, reproduced with the
generated models: the robots' geometry (the paper's Figure 12 and Appendix A), Tables 1-6 in
``report.md``, Figures 8-15 as PNG, and the CSV data behind every figure. The physics columns
(ROS 2 + Gazebo in the paper) come from MuJoCo (``symkin.physics``) running the robots' MJCF
models with the same open-loop commands; a section beyond the paper uses those runs to
referee the kinematic models of misaligned robots.

Every output is computed in memory first and the whole set is written at the end in one
``symkin.files.write_set``: a run that fails or is interrupted leaves no partial set and no
temporary file.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
import sympy as sp

from symkin import __version__
from symkin.derivation import derive
from symkin.derivation.model import KinematicModel
from symkin.description import load_robot
from symkin.description.schema import WheelType
from symkin.files import write_set
from symkin.physics import engine, referee
from symkin.runtime import numpy_module as numpy_target
from symkin.sim import plots, study
from symkin.sim.plots import Curve, Panel
from symkin.sim.primitives import PRIMITIVES
from symkin.sim.trajectories import Trajectory, circle, lemniscate
from symkin.targets.mjcf.writer import physical_model

__all__ = ["PaperSettings", "write_paper", "geometry_rows", "wheel_rows", "primitive_panels",
           "input_names"]

ROBOTS = ("diffdrive", "ackermann", "omni3", "mecanum")
REFEREE_ANGLE = math.radians(2.0)  # rad, the misalignment of the sign cases
FIGURE = {"diffdrive": 8, "ackermann": 9, "omni3": 10, "mecanum": 11}
NARROW_A = 1.0  # m: the narrower lemniscate the report shows a car cannot steer


Models = dict[str, KinematicModel]  # preset name -> model
Modules = dict[str, ModuleType]  # preset name -> its generated NumPy module
Robots = dict[str, plots.Footprint]  # preset name -> the robot as drawn
Files = dict[str, str | bytes]  # output file name -> contents


@dataclass(frozen=True)
class PaperSettings:
    dt: float = 0.01  # s, as the authors' code
    primitive_duration: float = 10.0  # s
    misalignment: tuple[float, float] = (math.radians(5.0), math.radians(2.0))  # delta_L, _R
    monte_carlo_spread: float = math.radians(1.0)
    monte_carlo_samples: int = 2000
    # the forward model of the Monte Carlo analysis (study.MODELS; None: each preset's own
    # rule, the paper model for the four presets); Table 6 is computed under both models
    model: str | None = None

    def monte_carlo_model(self) -> str:
        """The Monte Carlo analysis' model in words."""
        return "contact model" if self.model == "contact" else "paper model"


def _num(value: float) -> str:
    text = f"{value:.4f}"
    return "0.0000" if text == "-0.0000" else text


def _fmt(values: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _short(value: float) -> str:
    """A value to 4 significant digits, without a negative zero."""
    text = f"{value:.4g}"
    return "0" if text == "-0" else text


def _pose(q: np.ndarray) -> str:
    """(x, y, theta) as text: m, m, and theta in deg, to 1e-9 (rounding: 1e-16 is 0)."""
    x, y, theta = (round(float(v), 9) for v in (q[0], q[1], math.degrees(q[2])))
    return f"(x, y, theta) = ({_short(x)} m, {_short(y)} m, {_short(theta)} deg)"


def input_names(model: KinematicModel) -> str:
    """The model's inputs with their units, "(v_left [m/s], v_right [m/s])"."""
    return "(" + ", ".join(f"{s.name} [{unit}]" for s, unit in
                           zip(model.inputs, model.input_units)) + ")"


def _value(expr: sp.Expr, values: dict, degrees: bool = False) -> str:
    """A geometry expression's value at ``values`` (4 digits; in deg if ``degrees``), with
    the expression after it when it is not a plain number: "0.2 (L/2)"."""
    expr = sp.sympify(expr)
    number = float(expr.xreplace(values))
    text = _short(math.degrees(number) if degrees else number)
    return text if expr.is_Rational else f"{text} ({sp.sstr(expr)})"


def geometry_rows(model: KinematicModel) -> list[tuple[str, str, str, str]]:
    """(name, nominal value, unit, description) of every parameter of the robot, in the
    description's order (the mounting misalignments included)."""
    return [(p.name, _short(float(p.value)), p.unit, p.description)
            for p in model.robot.parameters]


def _limit(limit: sp.Expr | None, values: dict) -> str:
    """", limit 40 deg" for a steering limit (rad), "" for none."""
    if limit is None:
        return ""
    return f", limit {_short(math.degrees(float(sp.sympify(limit).xreplace(values))))} deg"


def _steering_cell(model: KinematicModel, wheel, values: dict) -> str:
    """How a wheel steers: its own input and limit, the coupling that makes it follow
    declared steering inputs (and their limits), or "-"."""
    robot = model.robot
    if wheel.type is not WheelType.STEERED:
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


def _geometry(models: Models, robots: Robots, settings: PaperSettings, files: Files
              ) -> list[str]:
    """The robots section: Figure 12 (layouts) and a parameter and a wheel table per robot."""
    files["fig12_robots.png"] = plots.plot_layouts(
        "Figure 12: the four robots (body frame, nominal geometry)",
        [(models[name].robot.title, robots[name]) for name in ROBOTS])
    d_left, d_right = (math.degrees(d) for d in settings.misalignment)
    md = ["## The robots (the paper's Figure 12 and Appendix A)", "",
          "The presets' geometry, every parameter at its nominal value (SI units). Wheel "
          "positions are contact points in the body frame (x forward, y left); alpha, beta "
          "and gamma are the polar angle of the position, the wheel-plane angle and the "
          "roller angle (Siegwart's convention; framework.md). The misalignments are 0 "
          f"except in Section 5.3 (delta_left = {d_left:g} deg, delta_right = {d_right:g} deg) "
          "and in the Monte Carlo analysis.", "",
          "![Figure 12](fig12_robots.png)",
          "*Figure 12. The four robots in their body frames (x_m red, y_m green): body "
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


def primitive_panels(model: KinematicModel, module: ModuleType, robot: plots.Footprint,
                     dt: float, duration: float) -> tuple[list[Panel], list[study.Run]]:
    """One panel per primitive of the robot's table (titled in words, the robot drawn with
    its wheels, steered wheels at the primitive's steering angle), and the runs."""
    panels, runs = [], []
    n = len(model.speeds)
    for prim in PRIMITIVES[model.robot.name]:
        run = study.run_primitive(module, prim, dt, duration)
        u = study.primitive_inputs(module, prim)
        steer = np.broadcast_to(u[n:], (len(run.times), len(u) - n)) if len(u) > n else None
        panels.append(Panel(f"({prim.label}) {prim.description}",
                            [Curve("kinematic", run.poses, run.times, steer)], robot))
        runs.append(run)
    return panels, runs


def _primitives(models: Models, modules: Modules, robots: Robots, settings: PaperSettings,
                files: Files) -> list[str]:
    """Section 5.1: Tables 1-4 and Figures 8-11 (with their CSV data, into ``files``)."""
    md = ["## 5.1 Motion primitives", ""]
    for table, name in enumerate(ROBOTS, start=1):
        model, mod = models[name], modules[name]
        number = FIGURE[name]
        md += [f"**Table {table}.** {model.robot.title}: constant inputs u = "
               f"{input_names(model)} for {settings.primitive_duration:g} s.", "",
               "| case | motion | u | final x [m] | final y [m] | final theta [rad] |",
               "|---|---|---|---|---|---|"]
        panels, runs = primitive_panels(model, mod, robots[name], settings.dt,
                                        settings.primitive_duration)
        header, columns = ["t"], []
        for prim, run in zip(PRIMITIVES[name], runs):
            u = study.primitive_inputs(mod, prim)
            end = run.poses[-1]
            md.append(f"| ({prim.label}) | {prim.description} | {_fmt(np.round(u, 4) + 0.0)} | "
                      f"{_num(end[0])} | {_num(end[1])} | {_num(end[2])} |")
            header += [f"{prim.name}_x", f"{prim.name}_y", f"{prim.name}_theta"]
            columns += [run.poses[:, 0], run.poses[:, 1], run.poses[:, 2]]
        stem = f"fig{number:02d}_{name}_primitives"
        files[f"{stem}.csv"] = study.csv_text(header, [runs[0].times, *columns])
        files[f"{stem}.png"] = plots.plot_panels(
            f"Figure {number}: {model.robot.title}, motion primitives", panels, footprints=3)
        turning = [f"({prim.label})" for prim, panel in zip(PRIMITIVES[name], panels)
                   if "heading" in panel.kinds()]
        where = f" Cases {', '.join(turning)} turn in place: the path is a point, so their " \
            "heading theta(t) is plotted under it (and the robot's heading marked with the " \
            "time)." if turning else ""
        md += ["", f"![Figure {number}]({stem}.png)",
               f"*Figure {number}. {model.robot.title}: the primitives of Table {table}, the "
               f"robot drawn at the start, half-way and the end (arrow: its heading), arrows "
               f"along the path: the direction of travel.{where} Data: `{stem}.csv`.*", ""]
    return md


def _steering(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
              times: np.ndarray) -> np.ndarray | None:
    """The open-loop steering inputs (K, n_inputs) rad along the reference, or None."""
    if not model.steers:
        return None
    u = study.open_loop_commands(module, trajectory, {})(times)
    return np.asarray(u, dtype=float)[:, len(model.speeds):]


def _trajectories(models: Models, modules: Modules, robots: Robots,
                  trajectories: dict[str, Trajectory], settings: PaperSettings,
                  files: Files) -> list[str]:
    """Section 5.2: the references (phase, start poses, steering needed), Table 5, the
    integrator comparison and Figures 13-14 (with their CSV data, into ``files``)."""
    tr_c, tr_l = trajectories["circle"], trajectories["lemniscate"]
    car, car_module = models["ackermann"], modules["ackermann"]
    front = car.robot.steer_inputs[0].name  # the front wheel's steering input
    limit = math.degrees(study.steering_limits(car)[front])
    need = {t: math.degrees(study.required_steering(car, car_module, tr, {})[front])
            for t, tr in trajectories.items()}
    a, b, phase = (tr_l.parameters[k] for k in ("a", "b", "phase"))
    narrow = lemniscate(a=NARROW_A, b=b, phase=phase, duration=tr_l.duration)
    narrow_need = math.degrees(
        study.required_steering(car, car_module, narrow, {})[front])
    crossing, _ = lemniscate(a=a, b=b, phase=0.0, duration=tr_l.duration).state(0.0)
    starts = "; ".join(f"{t}: {_pose(tr.state(0.0)[0])}" for t, tr in trajectories.items())
    md = [
        "## 5.2 Open-loop execution of complex trajectories",
        "",
        f"Circle: radius {tr_c.parameters['radius']:g} m, centre (0, "
        f"{tr_c.parameters['radius']:g}) m, one revolution in T = {tr_c.duration:g} s, starting "
        f"at the origin heading +x. Gerono lemniscate in the paper's form x = a sin(w t + phi), "
        "y = b sin(w t + phi) cos(w t + phi), w = 2 pi / T, shifted by its value at t = 0 so "
        f"that it starts at the origin: a = {a:g} m, b = {b:g} m (y spans +-b/2), T = "
        f"{tr_l.duration:g} s, phi = {phase:.4g} rad ({math.degrees(phase):g} deg). The paper "
        "adds the phase to give the motion a well-defined initial direction; its value was "
        f"lost. symkin chooses phi = {math.degrees(phase):g} deg: the figure eight then starts "
        "at the top of its right lobe, where the tangent is +x, so the robot starts at rest "
        "on the reference facing its direction of motion, at the same q0 = 0 as every other "
        "run (phi = 0 would start at the crossing point heading "
        f"{math.degrees(crossing[2]):.1f} deg). The phase only moves the starting point "
        f"along the same path. Start poses of the references: {starts}. Heading along the "
        "tangent. Wheel commands come only from the global IK along the reference, held over "
        "each step (open loop).",
        "",
        f"Steering (from the IK along each reference, the largest |angle| of the Ackermann "
        f"front wheel; its limit is {limit:g} deg and symkin refuses a trajectory beyond it): "
        f"circle {need['circle']:.1f} deg, lemniscate {need['lemniscate']:.1f} deg. A "
        f"lemniscate with a = {NARROW_A:g} m (b = {b:g} m) would need {narrow_need:.1f} deg"
        + (" and is refused." if narrow_need > limit else "."),
        "",
        "**Table 5.** Position RMSE [m] against the ideal path.",
        "",
        "| robot | circle, kinematic | circle, physics | lemniscate, kinematic | "
        "lemniscate, physics |",
        "|---|---|---|---|---|",
    ]
    runs: dict[tuple[str, str], dict[str, study.Run]] = {}
    for name in ROBOTS:
        for tname, trajectory in trajectories.items():
            runs[name, tname] = {
                integrator: study.run_trajectory(models[name], modules[name], trajectory,
                                                 settings.dt, integrator)
                for integrator in ("euler", "rk4", "exact")}
            runs[name, tname]["physics"] = engine.run_trajectory(
                models[name], modules[name], trajectory, settings.dt)
        rmse = {(t, k): float(runs[name, t][k].metrics()["rmse"])
                for t in trajectories for k in ("euler", "physics")}
        md.append(f"| {name} | {rmse['circle', 'euler']:.3e} | {rmse['circle', 'physics']:.3e} "
                  f"| {rmse['lemniscate', 'euler']:.3e} | {rmse['lemniscate', 'physics']:.3e} |")
    larger = sum(float(runs[n, t]["physics"].metrics()["rmse"])
                 > float(runs[n, t]["euler"].metrics()["rmse"])
                 for n in ROBOTS for t in trajectories)
    referee_rmse = {(n, t): float(math.sqrt(np.mean(study.position_errors(
        runs[n, t]["physics"].poses, runs[n, t]["exact"].poses) ** 2)))
        for n in ROBOTS for t in trajectories}
    md += ["", f"The physics error is larger than the kinematic one in {larger} of "
           f"{2 * len(ROBOTS)} runs. The kinematic column is Euler's error alone (next "
           "table); the physics column is what the engine's wheel-ground contact, servo lag "
           "and, for the Swedish wheels, the rollers add to a robot that integrates its motion "
           "exactly. Their own difference, the physics run against the exactly integrated "
           "kinematic model (the model's prediction error), in m: "
           + "; ".join(f"{n} {t} {referee_rmse[n, t]:.2e}" for n in ROBOTS for t in trajectories)
           + "."]
    md += ["", "The kinematic errors are the same for every robot: each model's IK and FK invert "
           "exactly, so all four follow the same q_dot(t) and what remains is Euler's error on "
           "it. How much of it is the integrator (beyond the paper): position RMSE [m] of the "
           "same open-loop commands, each held over its step. On the circle the commands are "
           "constant, so the exact arc is exact; on the lemniscate what remains for RK4 and the "
           "exact arc is the hold of the commands.", "",
           "| robot | trajectory | Euler (ode1) | RK4 | exact arc |", "|---|---|---|---|---|"]
    for name in ROBOTS:
        for tname in trajectories:
            m = {k: float(r.metrics()["rmse"]) for k, r in runs[name, tname].items()}
            md.append(f"| {name} | {tname} | {m['euler']:.3e} | {m['rk4']:.3e} | "
                      f"{m['exact']:.3e} |")
    for number, tname in ((13, "circle"), (14, "lemniscate")):
        panels, header, columns = [], ["t"], []
        for name in ROBOTS:
            run = runs[name, tname]["euler"]
            steer = _steering(models[name], modules[name], trajectories[tname], run.times)
            physics = runs[name, tname]["physics"]
            panels.append(Panel(models[name].robot.title,
                                [Curve("ideal", run.reference, run.times),
                                 Curve("kinematic", run.poses, run.times, steer),
                                 Curve("physics", physics.poses, physics.times)],
                                robots[name]))
            header += [f"{name}_x", f"{name}_y", f"{name}_theta"]
            columns += [run.poses[:, 0], run.poses[:, 1], run.poses[:, 2]]
            header += [f"{name}_physics_x", f"{name}_physics_y", f"{name}_physics_theta"]
            columns += [physics.poses[:, 0], physics.poses[:, 1], physics.poses[:, 2]]
        reference = runs[ROBOTS[0], tname]["euler"].reference
        header += ["ideal_x", "ideal_y", "ideal_theta"]
        columns += [reference[:, 0], reference[:, 1], reference[:, 2]]
        files[f"fig{number}_{tname}.csv"] = study.csv_text(header, [run.times, *columns])
        files[f"fig{number}_{tname}.png"] = plots.plot_panels(
            f"Figure {number}: {tname}, ideal, kinematic and physics (open loop)", panels,
            footprints=4)
        md += ["", f"![Figure {number}](fig{number}_{tname}.png)",
               f"*Figure {number}. The {tname}: ideal path (black, dashed, drawn over the "
               "others), kinematic simulation of each robot (wide blue line) and the physics "
               "run in MuJoCo (orange, with circles), the robot "
               "drawn along it with its wheels (steered wheels at their commanded angle), "
               "arrows along the direction of travel; under each path its position error "
               "|p - p_ideal| over time, for the kinematic and the physics (MuJoCo) run. "
               f"Data: `fig{number}_{tname}.csv` (columns <robot>_* kinematic, "
               "<robot>_physics_* physics).*"]
    return md


def _misalignment(models: Models, modules: Modules, trajectory: Trajectory,
                  settings: PaperSettings, files: Files,
                  contact: tuple[KinematicModel, ModuleType] | None = None) -> list[str]:
    """Section 5.3: what misalignment means in the model, Table 6 and Figure 15 (the paper
    model), and with ``contact`` (the differential drive's contact model and its module)
    Table 6c: the same cases under the contact model."""
    d_left, d_right = settings.misalignment
    true = {"delta_left": d_left, "delta_right": d_right}
    model, mod = models["diffdrive"], modules["diffdrive"]
    dt = settings.dt
    # case -> (the simulated robot's parameters, the IK's parameters)
    setups = {
        "nominal mounting": (None, None),
        "misalignment modelled in the IK": (true, None),
        "misalignment present, neglected in the IK": (true, {}),
    }
    cases = {label: study.run_trajectory(model, mod, trajectory, dt, "euler", *setup)
             for label, setup in setups.items()}
    physics = {label: engine.run_trajectory(model, mod, trajectory, dt, *setup)
               for label, setup in setups.items()}
    contact_cases = {} if contact is None else {
        label: study.run_trajectory(*contact, trajectory, dt, "euler", *setup)
        for label, setup in setups.items()}
    ik = [f"{s.name} = {sp.sstr(e)}" for s, e in zip(model.speeds, model.ik.expanded())]
    fk = [f"{s} = {sp.sstr(e)}" for s, e in zip(
        model.twist, sp.Matrix(model.jsharp.expanded()) * sp.Matrix(model.speeds))]
    sigma = sp.sstr(model.sigma.tolist())
    md = ["", "## 5.3 Wheel misalignment", "",
          f"Differential drive on the circle; mounting misalignments delta_L = "
          f"{math.degrees(d_left):g} deg and delta_R = {math.degrees(d_right):g} deg "
          "(exaggerated on purpose, as in the paper) in the simulated robot, and either "
          "modelled in the IK that computes the commands or neglected (nominal IK).", "",
          "**What misalignment means in the model.** A wheel's misalignment delta is added "
          "to its wheel-plane angle, beta -> beta + delta (rad). A positive delta turns the "
          "wheel counter-clockwise seen from above: with delta_L = "
          f"{math.degrees(d_left):+g} deg and delta_R = {math.degrees(d_right):+g} deg both "
          "wheels point to the left of straight ahead (Figure 15, right: nominal mounting "
          "dashed). The misalignment enters the rolling rows J, so the IK with the "
          f"misalignment modelled (the paper's local IK of Section 5.3) is `{'`, `'.join(ik)}`. "
          "The admissible motions Sigma keep the fixed wheels' no-sideways-slip constraints "
          f"at their nominal mounting, Sigma = {sigma} (vy = 0): exactly misaligned fixed "
          "wheels would over-constrain the body (a real robot resolves the conflict by "
          "slip). The simulated robot's FK is then J# = Sigma (J Sigma)^-1: "
          f"`{'`, `'.join(fk)}`: each wheel drives the body as if its speed were v / cos(delta) "
          "along x; its sideways component is the slip the ideal model leaves out. Modelled, "
          "the IK's cos(delta) cancels it; neglected, each side runs 1/cos(delta) too fast "
          f"({1 / math.cos(d_left):.5f} and {1 / math.cos(d_right):.5f}), and the unequal "
          "factors turn the robot off the circle.", "",
          "**Table 6.** Position RMSE [m] of the misalignment cases: the kinematic model "
          "integrated with Euler, and the robot built with the same misalignment in MuJoCo, "
          "both fed the same open-loop commands.", "",
          "| case | kinematic | physics | final error, kinematic [m] | final error, physics "
          "[m] |", "|---|---|---|---|---|"]
    rmse = {}
    for label, run in cases.items():
        m, p = run.metrics(), physics[label].metrics()
        rmse[label] = (float(m["rmse"]), float(p["rmse"]))
        md.append(f"| {label} | {float(m['rmse']):.3e} | {float(p['rmse']):.3e} | "
                  f"{float(m['final']):.3e} | {float(p['final']):.3e} |")
    nominal, modelled, neglected = (rmse[k] for k in cases)
    ratio = neglected[0] / modelled[0]
    ratio_physics = neglected[1] / modelled[1]
    holds = ratio_physics > 2.0 and modelled[1] < 2.0 * nominal[1]
    md += ["", f"Neglecting the misalignment multiplies the kinematic RMSE by {ratio:.1f}; "
           "modelled, it is the ideal-mounting error (integration only), the paper's finding. "
           f"In physics the factor is {ratio_physics:.1f} (modelled {modelled[1]:.3e} m, "
           f"neglected {neglected[1]:.3e} m, nominal mounting {nominal[1]:.3e} m): the "
           "finding " + ("holds in physics too." if holds else
                         "does not hold in physics: modelled or neglected, the robot is far "
                         "from the ideal-mounting error, because the model's correction (the "
                         "IK's cos delta) leaves out the sideways slip that misaligned fixed "
                         "wheels force on the body; the physics run has it (both wheels "
                         "turned to the left make the robot drift to the left).")]
    reference = cases["nominal mounting"]
    robot = plots.footprint(model, true)
    panels = []
    for title, runs in (("kinematic", cases), ("physics (MuJoCo)", physics)):
        curves = [Curve("ideal", reference.reference, reference.times)] + [
            Curve(label, run.poses, run.times) for label, run in runs.items()]
        panels.append(Panel(title, curves, robot,
                            robot_on="misalignment present, neglected in the IK",
                            layout=runs is physics))
    files["fig15_misalignment.png"] = plots.plot_panels(
        "Figure 15: differential drive, circle, wheel misalignment", panels, footprints=3)
    keys = ("nominal", "modelled", "neglected")
    files["fig15_misalignment.csv"] = study.csv_text(
        ["t", "ideal_x", "ideal_y", "ideal_theta",
         *[f"{key}_{c}" for key in keys for c in ("x", "y", "theta")],
         *[f"physics_{key}_{c}" for key in keys for c in ("x", "y", "theta")],
         *[f"contact_{key}_{c}" for key in keys if contact_cases for c in ("x", "y", "theta")]],
        [reference.times, *[reference.reference[:, k] for k in range(3)],
         *[run.poses[:, k] for run in cases.values() for k in range(3)],
         *[run.poses[:, k] for run in physics.values() for k in range(3)],
         *[run.poses[:, k] for run in contact_cases.values() for k in range(3)]])
    md += ["", "![Figure 15](fig15_misalignment.png)",
           "*Figure 15. Left: the kinematic runs; right: the same cases in MuJoCo. In each, "
           "the ideal path (black, dashed) and the three cases (nominal mounting: wide blue "
           "band; misalignment modelled: orange circles; neglected: green triangles), the "
           "misaligned robot (wheels at +5 and +2 deg) drawn along the last; under each, the "
           "position errors over time. Data: columns nominal_*, modelled_*, neglected_* "
           "(kinematic, paper model), physics_* "
           + ("and contact_* (kinematic, contact model: Table 6c) " if contact_cases else "")
           + "of `fig15_misalignment.csv`.*"]
    if contact is not None:
        md += _misalignment_contact(contact[0], cases, physics, contact_cases)
    return md


def _contact_fk(model: KinematicModel) -> list[str]:
    """The contact model's FK xi = J# u at lateral_weight = 1, as text (sin^2 = 1 - cos^2 of
    the misalignments, cancelled and factored: the short form of its expanded entries)."""
    weight = model.robot.lateral_weight
    squares = {sp.sin(d) ** 2: 1 - sp.cos(d) ** 2 for d in model.robot.misalignments}
    fk = sp.Matrix(model.jsharp.expanded()) * sp.Matrix(model.speeds)
    return [f"{s} = {sp.sstr(sp.factor(sp.cancel(e.xreplace({weight: 1}).xreplace(squares))))}"
            for s, e in zip(model.twist, fk)]


def _misalignment_contact(model: KinematicModel, cases: dict[str, study.Run],
                          physics: dict[str, study.Run], contact: dict[str, study.Run]
                          ) -> list[str]:
    """Table 6c: the cases of Table 6 under the contact model, against the physics runs."""
    def versus(run: study.Run, other: study.Run) -> float:
        return float(np.sqrt(np.mean(study.position_errors(run.poses, other.poses) ** 2)))

    md = ["", f"**Table 6c.** The cases of Table 6 under the contact model (`--model "
          f"contact`: the differential drive with forward = \"contact\", lateral_weight = "
          "1): every wheel's rolling and sliding rows at its actual, misaligned angle, the body "
          "twist the least-squares fit of the contact-point velocities, "
          f"`{'`, `'.join(_contact_fk(model))}`. The commands are Table 6's (the IK u = J xi "
          "is the same in both models), the physics column is Table 6's. *Model vs physics*: "
          "the position RMSE [m] between the kinematic and the physics run of a case (the "
          "model's prediction error), under each model; *final y*: the lateral position at "
          "the end (the circle ends at y = 0).", "",
          "| case | kinematic, contact model | physics | final error, contact model [m] | "
          "final y, contact model [m] | final y, paper model [m] | final y, physics [m] | "
          "contact model vs physics | paper model vs physics |",
          "|---|---|---|---|---|---|---|---|---|"]
    rmse = {}
    for label, run in contact.items():
        m, p = run.metrics(), physics[label].metrics()
        rmse[label] = float(m["rmse"])
        md.append(f"| {label} | {float(m['rmse']):.3e} | {float(p['rmse']):.3e} | "
                  f"{float(m['final']):.3e} | {_metres(run.poses[-1, 1])} | "
                  f"{_metres(cases[label].poses[-1, 1])} | "
                  f"{_metres(physics[label].poses[-1, 1])} | "
                  f"{versus(run, physics[label]):.3e} | "
                  f"{versus(cases[label], physics[label]):.3e} |")
    nominal, modelled, neglected = (rmse[k] for k in contact)
    misaligned = list(contact)[1:]  # the cases after nominal mounting
    better = [label for label in misaligned
              if versus(contact[label], physics[label]) < versus(cases[label], physics[label])]
    left = [label for label in misaligned if contact[label].poses[-1, 1] > 1e-6
            and physics[label].poses[-1, 1] > 1e-6]
    removes = modelled < 2.0 * nominal
    md += ["", "Under the contact model the finding " + (
        "holds too: modelled, the misalignment's error is removed "
        f"(RMSE {modelled:.3e} m, nominal mounting {nominal:.3e} m; neglected "
        f"{neglected:.3e} m)." if removes else
        f"does not hold: modelled in the IK, the misalignment leaves an RMSE of "
        f"{modelled:.3e} m, {modelled / nominal:.1f} times the ideal-mounting error (neglected: "
        f"{neglected:.3e} m). The IK corrects only the rolling rows (each wheel's speed for its "
        "turned plane); the sliding rows of the turned wheels still push the body sideways, "
        "and no commands cancel that: the two wheel speeds reach a plane of body twists that "
        "holds the sideways-free twists of a single turning radius only.") + (
        f" With nominal mounting both models are the same run. With the misalignment, the "
        f"contact model is closer to the physics run than the paper model in {len(better)} "
        f"of the {len(misaligned)} cases" + (f" ({'; '.join(better)})" if better else "")
        + (f"; like the physics run, it ends to the left of the start (final y > 0) in "
           f"{len(left)} of them, while the paper model has no sideways velocity at all "
           "(vy = 0)." if left else "."))]
    return md


def _metres(value: float) -> str:
    """A length to 4 significant digits, rounded to 1e-9 m (rounding noise is 0)."""
    return _short(round(float(value), 9))


def _derived(robot, rule: str | None = None) -> tuple[KinematicModel, ModuleType]:
    """A robot's model (under forward ``rule``, default its own) and its generated NumPy
    module, for the referee's extra models."""
    from symkin.description.loader import with_forward

    model = derive(robot if rule is None else with_forward(robot, rule))
    return model, numpy_target(model, None)


def _explained(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _referee(models: Models, modules: Modules, trajectory: Trajectory,
             settings: PaperSettings) -> list[str]:
    """Beyond the paper: the physics runs as the referee of the misaligned models, the
    paper (ideal) model against the contact model; then skid-steer turning."""
    angle = REFEREE_ANGLE
    d_left, d_right = settings.misalignment
    md = ["", "## Beyond the paper: which kinematic model to trust with misaligned wheels", "",
          f"The sign of a misalignment matters physically: with every wheel turned by "
          f"{math.degrees(angle):g} deg, toe-in (each wheel's front towards the x axis) and "
          "toe-out make the wheels fight and scrub, a parallel yaw (all counter-clockwise) "
          "turns the direction the robot rolls. Each case: the robot built with the "
          "misalignment in MuJoCo, commanded open loop with the nominal IK along the circle "
          "(the misalignment unknown to the controller, as on a real robot). *Effect*: what "
          "the misalignment does physically, the position RMSE [m] between the misaligned and "
          "the nominal physics runs (what the engine does to every run cancels). *Model "
          "error*: the RMSE between the effect the kinematic model with the misalignment "
          "predicts (its misaligned run minus its nominal run, both integrated exactly) and "
          "the physical effect; *explained*: 1 - model error / effect (1: the model predicts "
          "the effect, 0: it predicts none of it, negative: worse than none). The paper model "
          "first, then the contact-consistent model (`forward = \"contact\"`, lateral_weight "
          "= 1: least squares over every wheel's contact-velocity residual at its actual, "
          "misaligned angle), fed the same commands.", "",
          "| robot | case | misalignment [deg] | physics vs ideal | effect | model error | "
          "explained | contact model error | contact model explained |",
          "|---|---|---|---|---|---|---|---|---|"]
    table6 = {"diffdrive": {f"Table 6 ({math.degrees(d_left):+g}, {math.degrees(d_right):+g})":
                            {"delta_left": d_left, "delta_right": d_right}}}
    explained: dict[str, list[tuple[str, float]]] = {}
    contact_explained: dict[str, list[tuple[str, float]]] = {}
    contacts = {}
    circle_runs: dict[str, tuple[study.Run, ...]] = {}  # diffdrive: physics, contact, paper
    for name in ("diffdrive", "mecanum"):
        contacts[name] = _derived(models[name].robot, "contact")
        for row in referee.referee(models[name], modules[name], trajectory, angle, settings.dt,
                                   table6.get(name), contact=contacts[name]):
            deltas = ", ".join(f"{math.degrees(v):+g}" for v in row.misalignment.values())
            md.append(f"| {name} | {row.case} | {deltas} | {row.physics_vs_ideal:.3e} | "
                      f"{row.effect:.3e} | {row.model_error:.3e} | {row.explained:.2f} | "
                      f"{row.contact_error:.3e} | {_explained(row.contact_explained)} |")
            explained.setdefault(name, []).append((row.case, row.explained))
            contact_explained.setdefault(name, []).append((row.case, row.contact_explained))
            if name == "diffdrive" and row.case in referee.SIGN_CASES:
                circle_runs[row.case] = (row.physics, row.contact_prediction, row.prediction)
    verdicts = []
    for name, cases in explained.items():
        good = [c for c, e in cases if e >= 0.8]
        bad = [c for c, e in cases if e < 0.8]
        verdicts.append(f"{name}: the current model predicts "
                        + (f"the effect of {', '.join(good)}" if good else "none of the effects")
                        + (f" but not of {', '.join(bad)}" if good and bad else "")
                        + ".")
    better = {name: [c for (c, e), (_, k) in zip(explained[name], contact_explained[name])
                     if k > e] for name in explained}
    worse = {name: [c for (c, e), (_, k) in zip(explained[name], contact_explained[name])
                    if k < e] for name in explained}
    contact_verdicts = [
        f"{name}: the contact model explains more of the effect than the paper model in "
        f"{len(better[name])} of {len(explained[name])} cases"
        + (f" ({', '.join(better[name])})" if better[name] else "")
        + (f" and less in {', '.join(worse[name])}" if worse[name] else "")
        + (" (it is the paper model here: Swedish wheels have no sliding rows, and their "
           "rolling rows are at the actual angles in both)"
           if not better[name] and not worse[name] else "") + "."
        for name in explained]
    offsets = {case: tuple(_path_offsets(run) for run in runs)
               for case, runs in circle_runs.items()}
    along = "; ".join(
        f"{case}: physics {1000 * o[0][0]:+.0f} mm along, {1000 * o[0][1]:+.0f} mm across, "
        f"the contact model {1000 * o[1][0]:+.0f} and {1000 * o[1][1]:+.0f} mm, the paper "
        f"model {1000 * o[2][0]:+.0f} and {1000 * o[2][1]:+.0f} mm"
        for case, o in offsets.items())
    md += ["", " ".join(verdicts) + " For fixed wheels the model takes Sigma from the "
           "nominal wheels, so a misalignment enters its FK only through cos(delta) "
           "(0.06 % for 2 deg) while the robot physically scrubs or drifts; a Swedish wheel's "
           "rolling row carries the misalignment to first order, which is why a parallel "
           "yaw of the mecanum wheels is predicted, but the rollers' fight under toe-in and "
           "toe-out is not.", "",
           " ".join(contact_verdicts) + " Along the circle neither model matches the "
           "physics run well. Half way round (t = T/2), the differential drive's offset from "
           "the reference, along the path (positive: ahead) and across it (positive: "
           f"outwards), is {along}. With toe-in and toe-out the wheels fight with saturated, "
           "sliding friction while the robot is pulled round the circle: a dynamic effect "
           "(the contact model is kinematic: each wheel's residual weighed like a viscous "
           "contact, no inertia). What the contact model does get is what the misalignment "
           "does to the rolling direction, as the straight run shows:"]
    md += _straight_table(models["diffdrive"], modules["diffdrive"], contacts["diffdrive"],
                          angle, settings.dt)
    md += _skid_section(settings.dt)
    return md


def _path_offsets(run: study.Run) -> tuple[float, float]:
    """A run's offset [m] from its circular reference half way through: along the path
    (positive: ahead, the angle about the circle's centre times its radius) and across it
    (positive: outside the circle)."""
    centre = np.mean(run.reference[:, :2], axis=0)
    k = (len(run.times) - 1) // 2
    p, r = run.poses[k, :2] - centre, run.reference[k, :2] - centre
    radius = float(np.hypot(*r))
    turn = math.atan2(r[0] * p[1] - r[1] * p[0], float(r @ p))
    direction = math.copysign(1.0, float(run.reference[-1, 2] - run.reference[0, 2]))
    return direction * turn * radius, float(np.hypot(*p)) - radius


def _straight_table(model: KinematicModel, module: ModuleType,
                    contact: tuple[KinematicModel, ModuleType], angle: float, dt: float
                    ) -> list[str]:
    """The differential drive's sign cases on a straight run: final pose in physics and
    under both models."""
    speed, duration = 0.5, 10.0
    rows = referee.straight_runs(model, module, contact, angle, speed, duration, dt)
    md = ["", f"**Straight run.** The differential drive commanded straight ahead at {speed:g} "
          f"m/s for {duration:g} s (the nominal IK, {_short(speed * duration)} m), each sign "
          f"case at {math.degrees(angle):g} deg: the final pose, x and the lateral drift y "
          "[m], heading theta [rad], in physics and under both models (exact arcs).", "",
          "| case | x, physics | x, paper model | x, contact model | y, physics | "
          "y, paper model | y, contact model | theta, physics | theta, paper model | "
          "theta, contact model |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r.case} | " + " | ".join(
            f"{float(run[k]):.5f}" if k == 0 else _metres(run[k])
            for k in range(3) for run in (r.physics, r.ideal, r.contact)) + " |")
    nominal = rows[0].physics
    cases = {r.case: r for r in rows[1:]}
    drift = cases["parallel yaw"]
    scrub = cases["toe-in"]
    # the physics distance relative to the nominal run's (the engine's own offset cancels)
    loss = scrub.physics[0] / nominal[0] - 1.0
    commanded = speed * duration
    # which model is closer to physics, in x (relative to the nominal runs) and y
    relative = [referee.StraightRow(r.case, r.misalignment,
                                    r.physics * np.array([commanded / nominal[0], 1, 1]),
                                    r.ideal, r.contact) for r in rows[1:]]
    closer = {k: [r.closer(k) for r in relative] for k in (0, 1)}
    heading = max(abs(float(r.physics[2])) for r in rows)
    md += ["", f"A parallel yaw rolls the robot along the turned wheels: physics drifts "
           f"{_metres(drift.physics[1])} m to the left, the contact model "
           f"{_metres(drift.contact[1])} m ({commanded:g} m x sin "
           f"{math.degrees(angle):g} deg = {_metres(commanded * math.sin(angle))} m), "
           f"the paper model {_metres(drift.ideal[1])} m. Toe-in and toe-out do not drift "
           "(the wheels' sideways pushes cancel) but cost distance: physics covers "
           f"{100 * loss:+.2f} % against the nominal run, the contact model "
           f"{100 * (scrub.contact[0] / commanded - 1):+.2f} % (v cos delta: the wheels' "
           f"rolling rows), the paper model {100 * (scrub.ideal[0] / commanded - 1):+.2f} % "
           "(v / cos delta: the IK's correction read backwards). Closer to physics (x against "
           f"the nominal run): in x the contact model in {closer[0].count('contact')} of "
           f"{len(relative)} cases (the paper model in {closer[0].count('ideal')}), in y the "
           f"contact model in {closer[1].count('contact')} (the paper model in "
           f"{closer[1].count('ideal')}, the rest ties at 0); the physics heading stays "
           f"within {heading:.1e} rad of 0, as both models' (the cases are symmetric)."]
    return md


def _skid_section(dt: float) -> list[str]:
    """Skid-steer turning: skid4 and skid6 with the left wheels at 0.5 m/s and the right
    ones at 1.0 m/s, in physics and under both models."""
    v_left, v_right, duration = 0.5, 1.0, 8.0
    md = ["", "## Beyond the paper: skid-steer turning", "",
          f"A skid-steer's fixed wheels on two or three axles forbid any rotation: it turns by "
          f"sliding them sideways. The presets skid4 (Husky geometry, 50 kg) and skid6 (60 "
          f"kg) commanded with the left wheels at {v_left:g} m/s and the right ones at "
          f"{v_right:g} m/s: the paper (ideal) model (least squares, Sigma from the sliding "
          "rows) has no rotation to give, omega = 0; the contact model (the presets' own "
          "rule, lateral_weight = 1) turns at omega = (v_R - v_L) / (chi T); MuJoCo measures "
          f"the steady turn (the means over the last {duration / 2:g} of {duration:g} s). "
          "*Effective track* (v_R - v_L) / omega [m] from the commanded speeds and, for "
          "physics, from the wheels' measured speeds; *chi* = effective track / T (physics: "
          "from the measured speeds).", "",
          "| robot | T [m] | omega, physics [rad/s] | omega, paper model | omega, contact "
          "model | effective track, physics (commanded / measured speeds) [m] | effective "
          "track, contact model [m] | chi, physics | chi, contact model | forward speed, "
          "physics [m/s] | forward speed, models [m/s] |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows, skids = [], []
    for name in ("skid4", "skid6"):
        model, module = _derived(load_robot(name))
        ideal = _derived(model.robot, "least-squares")
        row = referee.skid_turn(model, module, ideal, (model, module), v_left, v_right,
                                duration, dt)
        rows.append(row)
        skids.append(model)
        chi = "-" if row.chi is None else f"{row.chi:.4f}"
        md.append(f"| {name} | {row.track:g} | {row.omega_physics:.4f} | "
                  f"{row.omega_ideal:.4f} | {row.omega_contact:.4f} | "
                  f"{row.track_physics:.4f} / {row.track_measured:.4f} | "
                  f"{row.track_contact:.4f} | {row.chi_physics:.4f} | {chi} | "
                  f"{row.speed_physics:.4f} | {row.speed_contact:.4f} |")
    notes = []
    for r, model in zip(rows, skids):
        error = abs(r.omega_contact - r.omega_physics) / r.omega_physics
        ideal = abs(r.omega_ideal - r.omega_physics) / r.omega_physics
        geometric = (r.v_right - r.v_left) / r.track
        values = {k: float(v) for k, v in model.robot.defaults().items()}
        phys = physical_model(model, values)[1]
        notes.append(f"{r.robot} turns at {r.omega_physics:.3f} rad/s, "
                     f"{100 * r.omega_physics / geometric:.0f} % of the geometric "
                     f"(v_R - v_L) / T = {geometric:.3f} rad/s, its wheels measured at "
                     f"{r.wheels_left:.4f} and {r.wheels_right:.4f} m/s (motor torque limit "
                     f"{phys.torque_limit:.3g} N m, servo kv {phys.servo_gain:.3g} N m s/rad: "
                     "the full friction torque of a robot that turns by scrubbing); the contact "
                     f"model's omega is {100 * error:.1f} % off the physics run's, the paper "
                     f"model's {100 * ideal:.0f} %.")
    closest = all(abs(r.omega_contact - r.omega_physics) < abs(r.omega_ideal - r.omega_physics)
                  for r in rows)
    md += ["", " ".join(notes) + (" The contact model is the closer one for both robots: "
           if closest else " The contact model is not the closer one for every robot: ")
           + "the paper model's omega = 0 is the rigid constraints' answer, which a robot "
           "that must slip to turn does not follow. The contact model's chi = 1 + w L^2 / T^2 "
           "(skid4; 1 + (2/3) w L^2 / T^2 with a middle axle) at w = 1 is the "
           "isotropic-friction estimate; the measured chi is the number to calibrate w "
           "against (ROS 2's wheel_separation_multiplier)."]
    return md


def _physics_settings(models: Models) -> list[str]:
    """The MuJoCo model settings of every robot, for the report."""
    md = ["", f"**Physics.** The physics columns come from MuJoCo {engine.mujoco_version()} "
          "(not Gazebo: neither ROS 2 nor Gazebo is packaged for this platform), running each "
          "robot's MJCF model (`symkin derive ROBOT --emit mjcf`) with the same open-loop "
          "commands held over each 0.01 s tick, the pose read from the simulator. A run "
          "settles the robot for 0.3 s and starts it with the reference's initial twist. "
          "MuJoCo is deterministic: the same run gives the same numbers. Settings:", "",
          "| robot | " + " | ".join(k for k, _ in _settings_rows(models[ROBOTS[0]])) + " |",
          "|---|" + "---|" * len(_settings_rows(models[ROBOTS[0]]))]
    for name in ROBOTS:
        md.append(f"| {name} | " + " | ".join(v for _, v in _settings_rows(models[name]))
                  + " |")
    return md + ["", "Wheels: driven wheels are velocity servos with armature, Swedish wheels "
                 "carry 12 passive rollers of five spheres each (barrel profile), the "
                 "differential drive stands on two frictionless balls."]


def _settings_rows(model: KinematicModel) -> list[tuple[str, str]]:
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return physical_model(model, values)[1].rows()


def _monte_carlo(models: Models, modules: Modules, trajectories: dict[str, Trajectory],
                 settings: PaperSettings) -> list[str]:
    """The Monte Carlo tolerance table: final errors and RMSEs, their statistics, m; the
    robots are simulated with ``models`` (the models of ``settings.model``)."""
    spread, samples = settings.monte_carlo_spread, settings.monte_carlo_samples
    rules = ", ".join(f"{name} {models[name].robot.forward.value}" for name in ROBOTS)
    which = settings.monte_carlo_model()
    md = ["", "## Beyond the paper: mounting tolerance (Monte Carlo)", "",
          f"Model: the robots are simulated with the {which} (`symkin paper --model "
          f"{which.split()[0]}`; forward rules: {rules})"
          + (", every wheel's rolling and sliding rows at its misaligned angle, so a "
             "misalignment also makes the robot slip sideways. " if settings.model == "contact"
             else ", the fixed wheels' sliding constraints at their nominal angle (`--model "
             "contact` takes them at the misaligned angle). "),
          f"{samples} robots per row, every wheel's misalignment drawn from N(0, "
          f"({math.degrees(spread):g} deg)^2) and unknown to the (nominal) IK, as one batched "
          "rollout. Per robot: the final position error and the position RMSE over the run "
          "(against the ideal path at every step, as in Table 5); then their statistics over "
          "the robots, in m. On a closed path the final error alone misleads: a robot that "
          "drifts sideways by a constant body velocity drifts round a circle with it and comes "
          "back near its start, while its RMSE keeps the drift.", "",
          "| robot | trajectory | final: mean | median | p95 | max | RMSE: mean | median | "
          "p95 | max |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ROBOTS:
        for tname, trajectory in trajectories.items():
            errors = study.monte_carlo_errors(models[name], modules[name], spread, samples,
                                              seed=1, trajectory=trajectory, dt=settings.dt)
            cells = []
            for values in (errors.final, errors.rmse):
                stats = study.error_statistics(values)
                cells += [f"{stats[k]:.3e}" for k in ("mean", "median", "p95", "max")]
            md.append(f"| {name} | {tname} | " + " | ".join(cells) + " |")
    return md


def _variant(model: KinematicModel, which: str | None) -> KinematicModel:
    """The model of the same robot under ``which`` (study.model_robot): ``model`` itself
    when the rule stays."""
    robot = study.model_robot(model.robot, which)
    return model if robot is model.robot else derive(robot, wheel_speed=model.wheel_speed)


def write_paper(out: Path, settings: PaperSettings = PaperSettings(),
                progress: Callable[[str], None] = lambda message: None) -> Path:
    """Run the study and write ``out/report.md`` with its figures and data (all files at the
    end, as one set); returns the report's path."""
    files: Files = {}  # file name in ``out`` -> contents
    models = {name: derive(load_robot(name)) for name in ROBOTS}
    modules = {name: numpy_target(models[name], None) for name in ROBOTS}
    robots = {name: plots.footprint(models[name]) for name in ROBOTS}
    trajectories = {"circle": circle(), "lemniscate": lemniscate()}
    md = [
        "# Section 5 reproduced: kinematic and physics simulation study",
        "",
        f"Generated by symkin {__version__} (`symkin paper`) from the presets "
        f"{', '.join(ROBOTS)}, with their generated NumPy modules. Integration: explicit "
        f"Euler (ode1), dt = {settings.dt} s, as in the authors' code. Every run starts at "
        "q0 = (0, 0, 0): the primitives as in the authors' code, the reference trajectories "
        "by construction (Section 5.2). The original numbers of Tables 1-4 were lost: the "
        "inputs below are symkin's choices (`symkin/sim/primitives.py`). The physics columns "
        "(ROS 2 + Gazebo in the paper) come from MuJoCo (see *Physics* below).",
        "",
        "**Position RMSE** of a run against its ideal path: "
        "RMSE = sqrt((1/K) sum_k |p_k - p_ref(t_k)|^2) over the K = T/dt + 1 samples "
        "(t = 0 included), p = (x, y) in m. *Final* and *max* are |p_K - p_ref(T)| and "
        "max_k |p_k - p_ref(t_k)|.",
        "",
    ]
    progress("robots")
    md += _geometry(models, robots, settings, files)
    progress("primitives")
    md += _primitives(models, modules, robots, settings, files)
    md += _physics_settings(models)
    progress("trajectories")
    md += _trajectories(models, modules, robots, trajectories, settings, files)
    progress("misalignment study (paper and contact model)")
    contact = _variant(models["diffdrive"], "contact")
    md += _misalignment(models, modules, trajectories["circle"], settings, files,
                        contact=(contact, numpy_target(contact, None)))
    progress("misalignment referee (physics)")
    md += _referee(models, modules, trajectories["circle"], settings)
    progress(f"Monte Carlo tolerance analysis ({settings.monte_carlo_model()})")
    mc_models = {name: _variant(models[name], settings.model) for name in ROBOTS}
    mc_modules = {name: modules[name] if mc_models[name] is models[name]
                  else numpy_target(mc_models[name], None) for name in ROBOTS}
    md += _monte_carlo(mc_models, mc_modules, trajectories, settings)
    files["report.md"] = "\n".join(md) + "\n"
    progress(f"writing {len(files)} files")
    write_set([(out / name, data) for name, data in files.items()])
    return out / "report.md"
