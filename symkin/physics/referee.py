"""The physics run as the referee of the kinematic models of a misaligned robot.

A misalignment's sign matters physically: toe-in and toe-out make the wheels fight (they
scrub), a parallel yaw turns the robot's rolling direction (it drifts sideways). The
kinematic model takes Sigma from the nominal wheels (``symkin.derivation.model``), so it
predicts no drift for any of them. For each case, the robot is built with the misalignment,
commanded open loop with the nominal IK (the misalignment unknown to the controller, as on a
real robot), and three paths are compared with the physics run: the kinematic model with the
misalignment (integrated exactly, so what remains is the model), the nominal model, and the
ideal reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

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
    physics_vs_ideal: float  # position RMSE, m
    model_vs_physics: float  # the kinematic model with the misalignment
    nominal_vs_physics: float  # the nominal kinematic model
    physics: study.Run
    prediction: study.Run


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
    for case, delta in cases.items():
        physics = engine.run_trajectory(model, module, trajectory, dt, params=delta,
                                        command_params={})
        prediction = study.run_trajectory(model, module, trajectory, dt, "exact",
                                          params=delta, command_params={})
        nominal = study.run_trajectory(model, module, trajectory, dt, "exact")

        def rmse(a: study.Run, b: study.Run) -> float:
            return float(math.sqrt((study.position_errors(a.poses, b.poses) ** 2).mean()))

        rows.append(RefereeRow(case, delta, float(physics.metrics()["rmse"]),
                               rmse(prediction, physics), rmse(nominal, physics), physics,
                               prediction))
    return rows
