"""Kinematic Monte Carlo throughput (issue 28): rollouts per second of
``symkin.sim.study.monte_carlo`` (what ``symkin simulate --monte-carlo`` runs) against the
issue's baseline.

2,000 misaligned robots (every wheel's delta ~ N(0, (1 deg)^2)) follow the open-loop commands
of the circle for 1,000 Euler steps of 10 ms; one call times the whole study (commands, draws,
rollouts, final errors), the best of 3. The baseline is the issue's measurement on this
machine before the block integrator of commit 638bf00, with the same workload.
"""

from __future__ import annotations

import math
import time

from symkin import derive, load_robot
from symkin.runtime import numpy_module
from symkin.sim import study
from symkin.sim.trajectories import circle

ROLLOUTS = 2_000
STEPS = 1_000
DT = 0.01  # s
REPEAT = 3
# rollouts per second before commit 638bf00 (issue 28: 2,000 rollouts x 1,000 steps along the
# circle, best of 3, on the machine benchmarks/results.md names)
BASELINE = {"diffdrive": 5_396.0, "mecanum": 2_867.0}
GOAL = 2.0  # issue 28: at least twice the baseline

__all__ = ["ROLLOUTS", "STEPS", "BASELINE", "GOAL", "rollouts_per_second", "mc_table"]


def rollouts_per_second(robot: str, rollouts: int = ROLLOUTS, steps: int = STEPS,
                        repeat: int = REPEAT) -> float:
    """Rollouts per second of the kinematic Monte Carlo of ``robot`` on the circle (``steps``
    Euler steps of DT s), the best of ``repeat`` runs."""
    model = derive(load_robot(robot))
    module = numpy_module(model)
    trajectory = circle(duration=steps * DT)
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        errors = study.monte_carlo(model, module, math.radians(1.0), rollouts, seed=0,
                                   trajectory=trajectory, dt=DT)
        best = min(best, time.perf_counter() - start)
        assert errors.shape == (rollouts,) and bool((errors >= 0).all())
    return rollouts / best


def mc_table(table, targets: list) -> None:
    """The throughput of every robot of BASELINE, its ratio to the baseline and the goal
    (recorded with ``table``; the worst robot's ratio in ``targets``)."""
    rows, worst = [], (math.inf, "")
    for robot, baseline in BASELINE.items():
        rate = rollouts_per_second(robot)
        ratio = rate / baseline
        worst = min(worst, (ratio, robot))
        rows.append([robot, f"{rate:,.0f}", f"{baseline:,.0f}", f"{ratio:.2f}", f">= {GOAL}",
                     "met" if ratio >= GOAL else "missed"])
    table(f"Kinematic Monte Carlo (study.monte_carlo): rollouts per second of {ROLLOUTS:,} "
          f"misaligned robots x {STEPS:,} Euler steps along the circle, best of {REPEAT}; "
          "baseline: issue 28's measurement before the block integrator (commit 638bf00)",
          ["robot", "rollouts/s", "baseline", "ratio", "goal", "met"], rows)
    targets.append((f"kinematic Monte Carlo rollouts per second / issue 28's baseline, worst "
                    f"robot ({worst[1]})", f">= {GOAL}", worst[0],
                    "rollouts/s: " + ", ".join(f"{r[0]} {r[1]}" for r in rows)))
