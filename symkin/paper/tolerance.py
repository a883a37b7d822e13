"""Beyond the paper: the mounting-tolerance table (Monte Carlo) of final errors and RMSEs."""

from __future__ import annotations

import math

from symkin.paper.settings import ROBOTS, Models, Modules, PaperSettings
from symkin.sim import study
from symkin.sim.trajectories import Trajectory


def section(models: Models, modules: Modules, trajectories: dict[str, Trajectory],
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
