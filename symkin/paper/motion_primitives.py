"""Section 5.1, motion primitives: Tables 1-4 and Figures 8-11 with their CSV data."""

from __future__ import annotations

from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.paper import numbers
from symkin.paper.geometry import input_names
from symkin.paper.settings import FIGURE, ROBOTS, Files, Models, Modules, PaperSettings, Robots
from symkin.sim import plots, study
from symkin.sim.plots import Curve, Panel
from symkin.sim.primitives import PRIMITIVES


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


def section(models: Models, modules: Modules, robots: Robots, settings: PaperSettings,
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
            md.append(f"| ({prim.label}) | {prim.description} | "
                      f"{numbers.vector(np.round(u, 4) + 0.0)} | {numbers.fixed(end[0])} | "
                      f"{numbers.fixed(end[1])} | {numbers.fixed(end[2])} |")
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
