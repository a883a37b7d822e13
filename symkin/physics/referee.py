"""The physics run as the referee of the kinematic models of a misaligned robot.

A misalignment's sign matters physically: toe-in and toe-out make the wheels fight (they
scrub), a parallel yaw turns the robot's rolling direction (it drifts sideways). For each
case the robot is built with the misalignment, commanded open loop with the nominal IK (the
misalignment unknown to the controller, as on a real robot), and what the misalignment does
is compared: its physical effect, the misaligned physics run against the nominal physics run
(so that what the engine does to every robot, rollers and servo lag, cancels), against the
effect a kinematic model with the misalignment predicts, its own misaligned run against its
nominal run (both integrated exactly). For fixed wheels the model takes Sigma from the
nominal wheels (``symkin.derivation.model``) and predicts almost nothing; a Swedish wheel's
row carries the misalignment to first order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.physics import engine
from symkin.sim import study
from symkin.sim.trajectories import Trajectory

__all__ = ["SIGN_CASES", "RefereeRow", "misalignment_cases", "referee"]

SIGN_CASES = ("toe-in", "toe-out", "parallel yaw")


@dataclass(frozen=True)
class RefereeRow:
    case: str
    misalignment: dict[str, float]  # parameter -> rad
    physics_vs_ideal: float  # position RMSE of the misaligned physics run, m
    effect: float  # RMSE of the physical effect: misaligned minus nominal physics path, m
    model_error: float  # RMSE of the model's predicted effect minus the physical effect, m
    physics: study.Run
    prediction: study.Run

    @property
    def explained(self) -> float:
        """The share of the physical effect the model predicts: 1 - error / effect."""
        return 1.0 - self.model_error / self.effect if self.effect > 0 else 1.0


def _rmse(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(a[..., :2] ** 2, axis=-1))))


def misalignment_cases(model: KinematicModel, angle: float) -> dict[str, dict[str, float]]:
    """The sign cases for ``angle`` (rad): toe-in turns every wheel's front towards the x
    axis (delta = -angle on the left, y > 0, +angle on the right), toe-out the other way, a
    parallel yaw turns every wheel by +angle (counter-clockwise). Wheels on the x axis get 0
    for toe-in and toe-out."""
    names = {p.misalignment_of: p.name for p in model.robot.parameters
             if p.misalignment_of is not None}
    values = {p.symbol: float(p.value) for p in model.robot.parameters}
    side = {w.name: math.copysign(1.0, float(w.y.xreplace(values)))
            if abs(float(w.y.xreplace(values))) > 1e-12 else 0.0 for w in model.robot.wheels}
    return {
        "toe-in": {names[w]: -angle * s for w, s in side.items()},
        "toe-out": {names[w]: angle * s for w, s in side.items()},
        "parallel yaw": {names[w]: angle for w in side},
    }


def referee(model: KinematicModel, module: ModuleType, trajectory: Trajectory, angle: float,
            dt: float = 0.01, extra: dict[str, dict[str, float]] | None = None
            ) -> list[RefereeRow]:
    """One row per sign case of ``misalignment_cases(model, angle)``, then one per ``extra``
    case (name -> misalignment parameter -> rad)."""
    rows = []
    cases = {**misalignment_cases(model, angle), **(extra or {})}
    nominal_physics = engine.run_trajectory(model, module, trajectory, dt)
    nominal_model = study.run_trajectory(model, module, trajectory, dt, "exact")
    for case, delta in cases.items():
        physics = engine.run_trajectory(model, module, trajectory, dt, params=delta,
                                        command_params={})
        prediction = study.run_trajectory(model, module, trajectory, dt, "exact",
                                          params=delta, command_params={})
        effect = physics.poses - nominal_physics.poses
        predicted = prediction.poses - nominal_model.poses
        rows.append(RefereeRow(case, delta, float(physics.metrics()["rmse"]), _rmse(effect),
                               _rmse(predicted - effect), physics, prediction))
    return rows
