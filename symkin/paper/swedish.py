"""Beyond the paper: the two models of a Swedish wheel side by side (omni3 and mecanum): the
share of a commanded sideways move each reaches in MuJoCo, what the rollers' geometry
predicts, and the lemniscate under each."""

from __future__ import annotations

import functools
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.paper.physics_settings import START_WORDS
from symkin.paper.settings import Findings, Models, Modules, PaperSettings
from symkin.physics import engine
from symkin.sim import study
from symkin.sim.primitives import Primitive
from symkin.sim.trajectories import Trajectory
from symkin.targets.mjcf.rollers import roller_geometry, rolling_ratio
from symkin.targets.mjcf.writer import physical_model
from symkin.wheels.kind import WheelBody

__all__ = ["section", "geometric_fraction", "SIDEWAYS"]

SIDEWAYS = {"omni3": "plus_y", "mecanum": "left"}  # each robot's sideways primitive


def geometric_fraction(model: KinematicModel, module: ModuleType, prim: Primitive) -> float:
    """The share of the primitive's commanded twist along its own direction that the
    rollers' geometry lets the robot reach: each Swedish wheel rolls at its effective radius
    along its own motion (``rollers.rolling_ratio``, the mean over a roller pitch), the body
    twist from those wheel speeds by the model's FK; 1 for a robot without rollers."""
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    layout, settings = physical_model(model, values, SwedishContact.ROLLERS)
    u = study.primitive_inputs(module, prim)
    twist = np.asarray(module.fk_local(u, None), dtype=float)
    phys = dict(zip((w.name for w in model.robot.wheels), settings.wheels))
    driven = {w.name: i for i, w in enumerate(model.robot.driven)}
    scaled = np.array(u, dtype=float)
    for wheel in layout.wheels:
        if wheel.name not in driven or wheel.kind.body is not WheelBody.ROLLERS:
            continue
        px, py = wheel.position
        v = np.array([twist[0] - twist[2] * py, twist[1] + twist[2] * px])
        m = np.array([v @ wheel.rolling, v @ wheel.axle]) / np.linalg.norm(v)
        p = phys[wheel.name]
        rollers = roller_geometry(wheel.radius, wheel.gamma, p.rollers, p.roller_radius)
        scaled[driven[wheel.name]] *= rolling_ratio(wheel.radius, wheel.gamma, rollers,
                                                    (float(m[0]), float(m[1])))
    achieved = np.asarray(module.fk_local(scaled, None), dtype=float)
    return float(achieved @ twist / (twist @ twist))


def _fraction(run: study.Run, commanded: study.Run) -> float:
    """The share of the commanded displacement the run reaches (along the commanded one)."""
    goal = commanded.poses[-1, :2]
    return float(run.poses[-1, :2] @ goal / (goal @ goal))


def section(models: Models, modules: Modules, lemniscate: Trajectory,
            settings: PaperSettings, findings: Findings | None = None) -> list[str]:
    """The Swedish wheel table: per robot and contact model, the sideways primitive's share
    reached (started moving: the kinematics alone), the geometric prediction, and the
    lemniscate's RMSE (started as ``settings.start``)."""
    dt, duration = settings.dt, settings.primitive_duration
    md = ["", "## Beyond the paper: two models of a Swedish wheel", "",
          "*Rollers*: passive rollers round each hub (the description's count), as the "
          "physics runs above; the rollers' geometry gives speed away where the contact lies "
          "off the middle of the bottom roller (its axis is tilted and turned away from the "
          "roller angle there); *predicted* is that loss computed from the simulated roller "
          "geometry alone (each wheel's effective radius along its own motion, averaged over "
          "a roller pitch). *Ideal*: one contact per wheel with friction along the roller "
          "axis only (a capsule along the rollers' free direction; what Gazebo's mecanum "
          "demo models with one sphere and friction along `fdir1`). Sideways move: the "
          f"primitive's {duration:g} s, started moving; lemniscate: position RMSE [m], "
          f"started {START_WORDS[settings.start]}.", "",
          "| robot | rollers per wheel | sideways, rollers | predicted by the geometry | "
          "sideways, ideal | lemniscate, rollers [m] | lemniscate, ideal [m] |",
          "|---|---|---|---|---|---|---|"]
    for name, prim_name in SIDEWAYS.items():
        model, module = models[name], modules[name]
        prim = study.primitive(model, module, prim_name)
        commanded = study.run_primitive(module, prim, dt, duration, "exact")
        cells = {}
        for contact in SwedishContact:
            simulator = functools.partial(engine.Simulator, swedish_contact=contact)
            sideways = study.run_primitive_in(simulator, model, module, prim, dt, duration,
                                              start="moving")
            run = study.run_trajectory_in(simulator, model, module, lemniscate, dt,
                                          start=settings.start)
            cells[contact] = (_fraction(sideways, commanded), float(run.metrics()["rmse"]))
        values = {k: float(v) for k, v in model.robot.defaults().items()}
        counts = sorted({p.rollers for w, p in zip(
            model.robot.wheels, physical_model(model, values)[1].wheels)
            if w.kind.body is WheelBody.ROLLERS})
        rollers, ideal = cells[SwedishContact.ROLLERS], cells[SwedishContact.IDEAL]
        predicted = geometric_fraction(model, module, prim)
        if findings is not None:  # the shares of the sideways move, for the claims
            findings.update({f"swedish/{name}/rollers": rollers[0],
                             f"swedish/{name}/ideal": ideal[0],
                             f"swedish/{name}/predicted": predicted})
        md.append(f"| {name} | {'/'.join(map(str, counts))} | {100 * rollers[0]:.2f} % | "
                  f"{100 * predicted:.2f} % | "
                  f"{100 * ideal[0]:.2f} % | {rollers[1]:.3e} | {ideal[1]:.3e} |")
    return md
