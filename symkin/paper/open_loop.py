"""Section 5.2, open-loop execution of the reference trajectories: the references, Table 5,
the integrator comparison and Figures 13-14 with their CSV data."""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.paper import numbers
from symkin.paper.physics_settings import START_WORDS, simulator
from symkin.paper.settings import (
    FOUR_WHEEL_CAR,
    NARROW_A,
    PHYSICS_ROBOTS,
    ROBOTS,
    Files,
    Findings,
    Models,
    Modules,
    PaperSettings,
    Robots,
)
from symkin.sim import plots, study
from symkin.sim.plots import Curve, Panel
from symkin.sim.study import STARTS
from symkin.sim.trajectories import Trajectory, lemniscate


def _steering(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
              times: np.ndarray) -> np.ndarray | None:
    """The open-loop steering inputs (K, n_inputs) rad along the reference, or None."""
    if not model.steers:
        return None
    u = study.open_loop_commands(module, trajectory, {})(times)
    return np.asarray(u, dtype=float)[:, len(model.speeds):]


def section(models: Models, modules: Modules, robots: Robots,
                  trajectories: dict[str, Trajectory], settings: PaperSettings,
                  files: Files, findings: Findings | None = None) -> list[str]:
    """Section 5.2: the references (phase, start poses, steering needed), Table 5, the
    integrator comparison and Figures 13-14 (with their CSV data, into ``files``); the
    RMSEs and cross-track errors of the runs go into ``findings`` ("robot/trajectory/run",
    run: euler, exact, rest, moving, and track_<start>)."""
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
    starts = "; ".join(f"{t}: {numbers.pose_text(tr.state(0.0)[0])}"
                       for t, tr in trajectories.items())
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
        f"**Table 5.** Position RMSE [m] against the ideal path. Physics runs started "
        f"{START_WORDS['rest']} (the robot at rest on its wheels) and "
        f"{START_WORDS['moving']} (at the reference's initial twist, as the kinematic model "
        f"assumes); Table 5b and Figures 13-14 show the runs started "
        f"{START_WORDS[settings.start]} (`--start {settings.start}`). {FOUR_WHEEL_CAR}: "
        "the paper's Ackermann robot with its four wheels, beside its bicycle model "
        f"(ackermann): the {FOUR_WHEEL_CAR} preset (two front wheels on one steering input "
        "through exact Ackermann geometry, the same wheelbase, track and radii) at the "
        "bicycle model's steering limit and mass.",
        "",
        "| robot | circle, kinematic | circle, physics from rest | circle, physics moving | "
        "lemniscate, kinematic | lemniscate, physics from rest | lemniscate, physics moving |",
        "|---|---|---|---|---|---|---|",
    ]
    simulate = simulator(settings)
    runs: dict[tuple[str, str], dict[str, study.Run]] = {}
    for name in PHYSICS_ROBOTS:
        for tname, trajectory in trajectories.items():
            runs[name, tname] = {
                integrator: study.run_trajectory(models[name], modules[name], trajectory,
                                                 settings.dt, integrator)
                for integrator in ("euler", "rk4", "exact")}
            for start in STARTS:
                runs[name, tname][start] = study.run_trajectory_in(
                    simulate, models[name], modules[name], trajectory, settings.dt,
                    start=start)
            runs[name, tname]["physics"] = runs[name, tname][settings.start]
        rmse = {(t, k): float(runs[name, t][k].metrics()["rmse"])
                for t in trajectories for k in ("euler", *STARTS)}
        for t in trajectories:
            if findings is not None:
                findings.update({f"{name}/{t}/{k}": float(runs[name, t][k].metrics()["rmse"])
                                 for k in ("euler", "exact", *STARTS)})
                findings.update({f"{name}/{t}/track_{k}": float(
                    runs[name, t][k].path_metrics()["cross_track"]) for k in STARTS})
        md.append(f"| {name} | " + " | ".join(
            f"{rmse[t, k]:.3e}" for t in trajectories for k in ("euler", *STARTS)) + " |")
    md += ["", "**Table 5b.** The same runs by kind of error: position RMSE against the "
           "reference at the same time (a robot on the path but late counts its lag), "
           "cross-track RMSE (distance to the reference path, wherever along it), heading "
           "RMSE and the final position error.", "",
           "| robot | trajectory | run | position RMSE [m] | cross-track RMSE [m] | "
           "heading RMSE [deg] | final error [m] |", "|---|---|---|---|---|---|---|"]
    for name in PHYSICS_ROBOTS:
        for tname in trajectories:
            for label, key in (("kinematic", "euler"),
                               *((f"physics {START_WORDS[k]}", k) for k in STARTS)):
                run = runs[name, tname][key]
                m, p = run.metrics(), run.path_metrics()
                md.append(f"| {name} | {tname} | {label} | {float(m['rmse']):.3e} | "
                          f"{float(p['cross_track']):.3e} | "
                          f"{math.degrees(float(p['heading'])):.3g} | "
                          f"{float(m['final']):.3e} |")
    larger = sum(float(runs[n, t]["physics"].metrics()["rmse"])
                 > float(runs[n, t]["euler"].metrics()["rmse"])
                 for n in PHYSICS_ROBOTS for t in trajectories)
    referee_rmse = {(n, t): float(math.sqrt(np.mean(study.position_errors(
        runs[n, t]["physics"].poses, runs[n, t]["exact"].poses) ** 2)))
        for n in PHYSICS_ROBOTS for t in trajectories}
    md += ["", f"The physics error (runs started {START_WORDS[settings.start]}) is larger "
           f"than the kinematic one in {larger} of "
           f"{len(PHYSICS_ROBOTS) * len(trajectories)} runs. The kinematic column is Euler's "
           "error alone (next table); the physics column is what the engine's wheel-ground "
           "contact, servo lag and, for the Swedish wheels, the rollers add to a robot that "
           "integrates its motion exactly. Their own difference, the physics run against the "
           "exactly integrated kinematic model (the model's prediction error), in m: "
           + "; ".join(f"{n} {t} {referee_rmse[n, t]:.2e}" for n in PHYSICS_ROBOTS
                       for t in trajectories)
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
            m = {k: float(runs[name, tname][k].metrics()["rmse"])
                 for k in ("euler", "rk4", "exact")}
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
