"""Runs of the simulation study: primitives, open-loop trajectories and their metrics."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim.integrators import integrate
from symkin.sim.primitives import PRIMITIVES, Primitive
from symkin.sim.trajectories import Trajectory

__all__ = ["Run", "position_errors", "run_primitive", "run_trajectory", "primitive",
           "open_loop_commands", "check_steering", "monte_carlo", "misalignment_draws"]


@dataclass(frozen=True)
class Run:
    """Times (K,), simulated poses (K, ..., 3), reference poses (K, ..., 3) or None."""

    times: np.ndarray
    poses: np.ndarray
    reference: np.ndarray | None = None

    def errors(self) -> np.ndarray:
        """Position error |p - p_ref| at every time, m, (K, ...)."""
        return position_errors(self.poses, self.reference)

    def metrics(self) -> dict[str, np.ndarray]:
        """RMSE = sqrt(mean_k |p_k - p_ref(t_k)|^2) over all K samples (t = 0 included),
        final and maximum position error, all in m."""
        e = self.errors()
        return {"rmse": np.sqrt(np.mean(e**2, axis=0)), "final": e[-1], "max": e.max(axis=0)}


def position_errors(poses: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.linalg.norm(poses[..., :2] - reference[..., :2], axis=-1)


def primitive(robot: str, name: str) -> Primitive:
    table = PRIMITIVES.get(robot)
    if table is None:
        raise SymkinError(f"no motion primitives for {robot!r} (the paper's tables cover "
                          f"{', '.join(PRIMITIVES)})")
    for p in table:
        if name in (p.name, p.label):
            return p
    raise SymkinError(f"unknown primitive {name!r} for {robot} "
                      f"(available: {', '.join(p.name for p in table)})")


def run_primitive(module: ModuleType, prim: Primitive, dt: float = 0.01, duration: float = 10.0,
                  integrator: str = "euler", params: dict | None = None) -> Run:
    u = np.asarray(prim.u if prim.u is not None else module.ik_local(prim.twist, params), float)
    times, poses = integrate(module, np.zeros(3), lambda t: u, dt, duration, integrator, params)
    return Run(times, poses)


def open_loop_commands(module: ModuleType, trajectory: Trajectory, params: dict | None):
    """u(t) from the global IK along the reference (no feedback)."""
    def commands(t: float) -> np.ndarray:
        q, qdot = trajectory.state(t)
        return module.ik_global(q, qdot, params)
    return commands


def check_steering(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                   params: dict | None, samples: int = 2001) -> None:
    """Refuse a trajectory whose IK steering angles exceed a wheel's steering limit."""
    limited = [(i, w) for i, w in enumerate(model.robot.steered) if w.steer_limit is not None]
    if not limited:
        return
    t = np.linspace(0.0, trajectory.duration, samples)
    q, qdot = trajectory.state(t)
    u = module.ik_global(q, qdot, params)
    n = len(model.speeds)
    for i, wheel in limited:
        need = float(np.max(np.abs(u[:, n + i])))
        limit = float(wheel.steer_limit)
        if need > limit:
            raise SymkinError(
                f"{trajectory.name} is infeasible for {model.robot.name}: wheel {wheel.name} "
                f"would need a steering angle of {np.degrees(need):.1f} deg, its limit is "
                f"{np.degrees(limit):.1f} deg"
            )


def run_trajectory(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                   dt: float = 0.01, integrator: str = "euler", params: dict | None = None,
                   command_params: dict | None = None) -> Run:
    """Open-loop execution: commands from the IK with ``command_params`` (default: the same
    parameters as the simulated robot, ``params``)."""
    command_params = params if command_params is None else command_params
    check_steering(model, module, trajectory, command_params)
    commands = open_loop_commands(module, trajectory, command_params)
    q0, _ = trajectory.state(0.0)
    times, poses = integrate(module, q0, commands, dt, trajectory.duration, integrator, params)
    reference, _ = trajectory.state(times)
    ref = reference.reshape(reference.shape[:1] + (1,) * (poses.ndim - 2) + (3,))
    return Run(times, poses, np.broadcast_to(ref, poses.shape))


def misalignment_draws(model: KinematicModel, spread: float, samples: int, seed: int
                       ) -> dict[str, np.ndarray]:
    """Random mounting errors: every wheel's delta ~ N(0, spread^2), rad, (samples,) each."""
    rng = np.random.default_rng(seed)
    return {p.name: rng.normal(0.0, spread, samples) for p in model.robot.parameters
            if p.misalignment_of is not None}


def monte_carlo(model: KinematicModel, module: ModuleType, spread: float, samples: int,
                seed: int = 0, trajectory: Trajectory | None = None,
                prim: Primitive | None = None, dt: float = 0.01, duration: float = 10.0,
                integrator: str = "euler") -> Run:
    """Tolerance analysis: ``samples`` robots with random, unmodelled mounting errors execute
    the nominal commands, as one batched rollout (poses (K, samples, 3))."""
    params = misalignment_draws(model, spread, samples, seed)
    if trajectory is not None:
        return run_trajectory(model, module, trajectory, dt, integrator, params=params,
                              command_params={})
    if prim is None:
        raise ValueError("give a trajectory or a primitive")
    nominal = run_primitive(module, prim, dt, duration, integrator)
    u = np.asarray(prim.u if prim.u is not None else module.ik_local(prim.twist), float)
    times, poses = integrate(module, np.zeros(3), lambda t: u, dt, duration, integrator, params)
    return Run(times, poses, np.broadcast_to(nominal.poses[:, None, :], poses.shape))
