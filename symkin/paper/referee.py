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
row carries the misalignment to first order. The contact model (``forward = "contact"``:
least squares over every wheel's contact-velocity residual at its actual angle) is refereed
the same way, fed the same commands (``referee(..., contact=...)``), and on a straight run
(``straight_runs``: final lateral drift and heading).

Skid-steer turning (``skid_turn``): a robot whose fixed wheels forbid any rotation turns by
sliding them sideways. Commanded with one speed per side, the physics run's steady yaw rate
and effective track (v_R - v_L) / omega against the ideal model's (least squares with Sigma
from the sliding rows: omega = 0) and the contact model's, (v_R - v_L) / (chi T).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.physics import engine
from symkin.sim import study
from symkin.sim.integrators import integrate
from symkin.sim.trajectories import Trajectory

__all__ = ["SIGN_CASES", "RefereeRow", "misalignment_cases", "referee", "StraightRow",
           "straight_runs", "SkidRow", "skid_turn", "side_speeds"]

Model = tuple[KinematicModel, ModuleType]  # a derived model and its generated NumPy module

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
    # the contact model's: its predicted effect minus the physical effect (RMSE, m), its run
    contact_error: float | None = None
    contact_prediction: study.Run | None = None

    @property
    def explained(self) -> float:
        """The share of the physical effect the model predicts: 1 - error / effect."""
        return 1.0 - self.model_error / self.effect if self.effect > 0 else 1.0

    @property
    def contact_explained(self) -> float | None:
        """The same share for the contact model (None without it)."""
        if self.contact_error is None:
            return None
        return 1.0 - self.contact_error / self.effect if self.effect > 0 else 1.0


def _rmse(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(a[..., :2] ** 2, axis=-1))))


def misalignment_cases(model: KinematicModel, angle: float) -> dict[str, dict[str, float]]:
    """The sign cases for ``angle`` (rad): toe-in turns every wheel's front towards the x
    axis (delta = -angle on the left, y > 0, +angle on the right), toe-out the other way, a
    parallel yaw turns every wheel by +angle (counter-clockwise). Wheels on the x axis get 0
    for toe-in and toe-out."""
    names = {p.misalignment_of: p.name for p in model.robot.parameters
             if p.misalignment_of is not None}
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    side = {w.name: math.copysign(1.0, float(w.y.xreplace(values)))
            if abs(float(w.y.xreplace(values))) > 1e-12 else 0.0 for w in model.robot.wheels}
    return {
        "toe-in": {names[w]: -angle * s for w, s in side.items()},
        "toe-out": {names[w]: angle * s for w, s in side.items()},
        "parallel yaw": {names[w]: angle for w in side},
    }


def _commanded_run(module: ModuleType, commands, trajectory: Trajectory, dt: float,
                   params: dict[str, float]) -> study.Run:
    """``module``'s kinematic run (exact arcs) under given open-loop ``commands``."""
    q0, _ = trajectory.state(0.0)
    times, poses = integrate(module, q0, commands, dt, trajectory.duration, "exact", params)
    reference, _ = trajectory.state(times)
    return study.Run(times, poses, reference)


def referee(model: KinematicModel, module: ModuleType, trajectory: Trajectory, angle: float,
            dt: float = 0.01, extra: dict[str, dict[str, float]] | None = None,
            contact: Model | None = None) -> list[RefereeRow]:
    """One row per sign case of ``misalignment_cases(model, angle)``, then one per ``extra``
    case (name -> misalignment parameter -> rad). With ``contact`` (the contact model of the
    same robot and its module), each row also has the contact model's prediction: its run
    under the same commands (``module``'s nominal IK), misaligned minus nominal. The physics
    runs start moving at the reference's initial twist: the effect is the misalignment's
    alone, not the start's."""
    rows = []
    cases = {**misalignment_cases(model, angle), **(extra or {})}
    nominal_physics = study.run_trajectory_in(engine.Simulator, model, module, trajectory, dt,
                                              start="moving")
    nominal_model = study.run_trajectory(model, module, trajectory, dt, "exact")
    commands = study.open_loop_commands(module, trajectory, {})
    nominal_contact = (None if contact is None else
                       _commanded_run(contact[1], commands, trajectory, dt, {}))
    for case, delta in cases.items():
        physics = study.run_trajectory_in(engine.Simulator, model, module, trajectory, dt,
                                          params=delta, command_params={}, start="moving")
        prediction = study.run_trajectory(model, module, trajectory, dt, "exact",
                                          params=delta, command_params={})
        effect = physics.poses - nominal_physics.poses
        predicted = prediction.poses - nominal_model.poses
        contact_error = contact_run = None
        if contact is not None:
            contact_run = _commanded_run(contact[1], commands, trajectory, dt, delta)
            contact_error = _rmse(contact_run.poses - nominal_contact.poses - effect)
        rows.append(RefereeRow(case, delta, float(physics.metrics()["rmse"]), _rmse(effect),
                               _rmse(predicted - effect), physics, prediction,
                               contact_error, contact_run))
    return rows


@dataclass(frozen=True)
class StraightRow:
    """A straight run's final pose (x, y, theta; m, m, rad) under one misalignment case:
    in physics, under the ideal model and under the contact model."""

    case: str
    misalignment: dict[str, float]  # parameter -> rad
    physics: np.ndarray
    ideal: np.ndarray
    contact: np.ndarray

    def closer(self, index: int) -> str:
        """Which model's final pose component ``index`` (1: y, 2: theta) is nearer the
        physics run's: "contact", "ideal" or "tie" (within 1e-9)."""
        ideal = abs(self.ideal[index] - self.physics[index])
        contact = abs(self.contact[index] - self.physics[index])
        if abs(ideal - contact) <= 1e-9:
            return "tie"
        return "contact" if contact < ideal else "ideal"


def straight_runs(model: KinematicModel, module: ModuleType, contact: Model, angle: float,
                  speed: float = 0.5, duration: float = 10.0, dt: float = 0.01,
                  cases: dict[str, dict[str, float]] | None = None) -> list[StraightRow]:
    """Straight ahead at ``speed`` m/s for ``duration`` s, commanded with the nominal IK
    (u = ``module.ik_local((speed, 0, 0))``, constant): one row for the nominal mounting,
    then one per case (default ``misalignment_cases(model, angle)``). The kinematic runs
    are exact arcs; the physics run starts at the commanded twist, as ``engine``'s
    primitives do."""
    u = np.asarray(module.ik_local(np.array([speed, 0.0, 0.0]), {}), dtype=float)
    twist = np.asarray(module.fk_local(u, {}), dtype=float)
    rows = []
    for case, delta in {"nominal": {}, **(cases or misalignment_cases(model, angle))}.items():
        _, physics = engine.Simulator(model, delta, {}).run(lambda t: u, dt, duration, None,
                                                             twist)
        finals = [integrate(m, np.zeros(3), lambda t: u, dt, duration, "exact", delta)[1][-1]
                  for m in (module, contact[1])]
        rows.append(StraightRow(case, delta, physics[-1].copy(), *finals))
    return rows


@dataclass(frozen=True)
class SkidRow:
    """A skid-steer turn: each side's wheels commanded at one speed (m/s), the steady yaw
    rate omega (rad/s) and forward speed (body x, m/s) measured in physics and predicted by
    the ideal and the contact model; the geometric track T and the contact model's chi
    (omega = (v_R - v_L) / (chi T); None when the robot's layout has no closed form)."""

    robot: str
    v_left: float
    v_right: float
    track: float
    chi: float | None
    omega_physics: float
    omega_ideal: float
    omega_contact: float
    speed_physics: float
    speed_ideal: float
    speed_contact: float
    wheels_left: float  # the left and right wheels' mean measured tangential speeds, m/s
    wheels_right: float

    @staticmethod
    def effective(dv: float, omega: float) -> float:
        """(v_R - v_L) / omega, m (infinite where omega is 0)."""
        return dv / omega if abs(omega) > 1e-12 else math.inf

    @property
    def track_physics(self) -> float:
        """The physics run's effective track from the commanded speeds, m."""
        return self.effective(self.v_right - self.v_left, self.omega_physics)

    @property
    def track_measured(self) -> float:
        """The physics run's effective track from the wheels' measured speeds, m."""
        return self.effective(self.wheels_right - self.wheels_left, self.omega_physics)

    @property
    def track_contact(self) -> float:
        return self.effective(self.v_right - self.v_left, self.omega_contact)

    @property
    def chi_physics(self) -> float:
        """The physics run's chi: effective track from the measured speeds over T."""
        return self.track_measured / self.track


def side_speeds(model: KinematicModel, v_left: float, v_right: float) -> np.ndarray:
    """The inputs u of a skid-steer: ``v_left`` for the driven wheels with y > 0, ``v_right``
    for those with y < 0 (m/s), in ``robot.driven``'s order."""
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return np.array([v_left if float(w.y.xreplace(values)) > 0 else v_right
                     for w in model.robot.driven])


def skid_turn(model: KinematicModel, module: ModuleType, ideal: Model, contact: Model,
              v_left: float = 0.5, v_right: float = 1.0, duration: float = 8.0,
              dt: float = 0.01) -> SkidRow:
    """``model``'s robot in MuJoCo with the left wheels at ``v_left`` and the right ones at
    ``v_right`` m/s for ``duration`` s, started at ``module``'s twist for these commands (as
    ``engine``'s primitives are); omega, the forward speed and the wheels' speeds are the
    means over the second half (the turn has settled by then)."""
    from symkin.derivation.contact import effective_track

    u = side_speeds(model, v_left, v_right)
    sim = engine.Simulator(model)
    start = int(round(duration / 2 / dt))
    speeds: list[np.ndarray] = []

    def observe(t: float) -> None:
        if t >= start * dt - 1e-9:
            speeds.append(sim.wheel_speeds())

    _, poses = sim.run(lambda t: u, dt, duration, None, module.fk_local(u), observe=observe)
    window = poses[start:]
    omega = float((window[-1, 2] - window[0, 2]) / (len(window) - 1) / dt)
    step = np.diff(window[:, :2], axis=0) / dt
    heading = (window[1:, 2] + window[:-1, 2]) / 2
    forward = float(np.mean(np.cos(heading) * step[:, 0] + np.sin(heading) * step[:, 1]))
    left = side_speeds(model, 1.0, 0.0).astype(bool)
    measured = np.mean(np.array(speeds), axis=0)
    values = {k: float(v) for k, v in contact[0].robot.defaults().items()}
    closed = effective_track(contact[0].robot)
    ys = [float(w.y.xreplace(values)) for w in model.robot.driven]
    track = (float(closed[0].xreplace(values)) if closed is not None
             else max(ys) - min(ys))
    chi = float(closed[1].xreplace(values)) if closed is not None else None
    twist_ideal = np.asarray(ideal[1].fk_local(u), dtype=float)
    twist_contact = np.asarray(contact[1].fk_local(u), dtype=float)
    return SkidRow(model.robot.name, v_left, v_right, track, chi, omega,
                   float(twist_ideal[2]), float(twist_contact[2]), forward,
                   float(twist_ideal[0]), float(twist_contact[0]),
                   float(np.mean(measured[left])), float(np.mean(measured[~left])))
