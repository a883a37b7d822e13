"""Runs of the simulation study: primitives, open-loop trajectories and their metrics."""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import Protocol

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.description.loader import steered_contact_refusal, with_forward
from symkin.description.schema import ForwardRule, InverseRule, Robot
from symkin.errors import SymkinError
from symkin.sim.crab import steered_planes
from symkin.sim.integrators import (
    integrate,
    last_pose,
    pose_blocks,
    poses_over_time,
    step_count,
)
from symkin.sim.primitives import Primitive, primitives_for, steering_limits
from symkin.sim.trajectories import Trajectory

__all__ = ["Run", "CHUNK", "position_errors", "cross_track_errors", "run_primitive",
           "run_trajectory", "primitive", "primitive_inputs", "open_loop_commands",
           "required_steering", "check_steering", "tabulated_commands",
           "monte_carlo", "monte_carlo_errors", "MonteCarloErrors", "misalignment_names",
           "misalignment_draws", "error_statistics", "available_memory", "csv_text",
           "steering_limits", "MODELS", "model_robot", "model_name", "model_label", "Engine",
           "EngineFactory", "run_trajectory_in", "run_primitive_in", "IK_RULES", "STARTS",
           "twist_normal", "commanded_trajectory", "twist_residual"]

CHUNK = 10_000  # Monte Carlo rollouts computed together
MODELS = ("paper", "contact")  # the forward models the study integrates (--model)
IK_RULES = ("rolling", "contact")  # the inverses that compute the commands (--ik)
STARTS = ("rest", "moving")  # how an engine run starts (--start)
_NULL_TOL = 1e-9  # relative singular value below which K's twist plane is taken as exact
_IDEAL_TOL = 1e-12  # |n_x|, |n_omega| below which the twist plane is the ideal vy = 0


def model_robot(robot: Robot, which: str | None = None, ik: str | None = None) -> Robot:
    """The robot whose forward kinematics the study integrates: ``which`` ``None``, the
    description's own rule; ``"paper"``, the ideal model (the description's rule, least
    squares when that is the contact model); ``"contact"``, the contact model
    (``with_forward``). Its IK (the commands): ``ik`` ``None``, the description's own under
    its own model, the contact inverse under ``"contact"`` where it is derived
    (``steered_contact_refusal``; the rolling one otherwise and under ``"paper"``);
    ``"rolling"`` or ``"contact"`` that inverse (SymkinError where the contact inverse cannot
    be derived: a model other than the contact model, or steering it is not derived for)."""
    if which not in (None, *MODELS):
        raise ValueError(f"model must be one of {MODELS}, got {which!r}")
    if ik not in (None, *IK_RULES):
        raise ValueError(f"ik must be one of {IK_RULES}, got {ik!r}")
    if which == "paper":
        robot = (with_forward(robot, ForwardRule.LEAST_SQUARES)
                 if robot.forward is ForwardRule.CONTACT else robot)
    elif which == "contact":
        own = robot.forward is ForwardRule.CONTACT
        robot = with_forward(robot, ForwardRule.CONTACT)
        if ik is None and not own and steered_contact_refusal(robot) is None:
            ik = "contact"
    if ik is None or InverseRule(ik) is robot.inverse:
        return robot
    if ik == "contact" and robot.forward is not ForwardRule.CONTACT:
        raise SymkinError(f"{robot.name}: --ik contact inverts the contact model, and "
                          f"{robot.name} is simulated with forward = {robot.forward.value!r} "
                          "(give --model contact, or describe it with forward = 'contact')")
    refusal = steered_contact_refusal(robot)
    if ik == "contact" and refusal is not None:
        raise SymkinError(f"{robot.name}: --ik contact: {refusal}")
    return dataclasses.replace(robot, inverse=InverseRule(ik), inverse_declared=True)


def twist_normal(model: KinematicModel, module: ModuleType, params: Mapping[str, float] | None
                 ) -> np.ndarray | None:
    r"""The unit normal :math:`n` (3,) of the plane :math:`n \cdot (v_x, v_y, \omega) = 0` of
    the body twists that the contact inverse realises at ``params``: :math:`K`'s left null
    vector, with :math:`K` (3 x N) the module's contact FK ``fk_local`` of the unit
    wheel-speed vectors. None (no crab angle) for the rolling IK, for
    :math:`\operatorname{rank} K \ne 2` (every twist achievable, or no plane), for the ideal
    plane :math:`v_y = 0` and for a robot with steering inputs (its contact inverse chooses the
    steering, so its twists form no fixed plane: ``sim.crab``)."""
    if model.inverse.kind != "contact" or model.steers:
        return None
    k = np.column_stack([np.asarray(module.fk_local(e, params), dtype=float)
                         for e in np.eye(len(model.speeds))])
    left, values, _ = np.linalg.svd(k)
    rank = int(np.sum(values > _NULL_TOL * values[0]))
    if rank != 2:
        return None
    normal = left[:, 2]
    if abs(normal[0]) < _IDEAL_TOL and abs(normal[2]) < _IDEAL_TOL:
        return None
    return normal


def commanded_trajectory(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                         params: Mapping[str, float] | None) -> Trajectory:
    """The reference as the commands follow it: with a tangent heading, offset by the crab
    angle of the twist plane that the IK at ``params`` realises (``twist_normal``; with
    steering inputs, the plane of least offset among those the steering chooses from:
    ``sim.crab``), so that the reference twist is achievable (on a circle exactly) and the
    run starts at that heading; else ``trajectory`` itself."""
    if not trajectory.tangent_heading or trajectory.crab is not None:
        return trajectory
    if model.inverse.kind == "contact" and model.steers:
        return trajectory.crabbing(steered_planes(module, params, module.STEER_LIMITS))
    normal = twist_normal(model, module, params)
    return trajectory if normal is None else trajectory.crabbing(normal)


def model_name(model: KinematicModel) -> str:
    """"contact" for the contact model, "paper" for the ideal model of the other rules."""
    return "contact" if model.robot.forward is ForwardRule.CONTACT else "paper"


def model_label(model: KinematicModel) -> str:
    """The model in words: ``paper model (forward = least-squares: J# = ...)``."""
    return f"{model_name(model)} model (forward = {model.robot.forward.value}: " \
        f"{model.forward.rule})"


@dataclass(frozen=True)
class Run:
    """Times (K,), simulated poses (K, ..., 3), reference poses (K, ..., 3) or None."""

    times: np.ndarray
    poses: np.ndarray
    reference: np.ndarray | None = None

    def errors(self) -> np.ndarray:
        r"""Position error :math:`\lVert p - p_\mathrm{ref} \rVert` at every time, m,
        (K, ...)."""
        return position_errors(self.poses, self.reference)

    def metrics(self) -> dict[str, np.ndarray]:
        r"""RMSE :math:`= \sqrt{\tfrac{1}{K} \sum_k \lVert p_k - p_\mathrm{ref}(t_k) \rVert^2}`
        over all :math:`K` samples (:math:`t = 0` included), final and maximum position error,
        all in m (time-synchronised: a robot on the path
        but late counts its lag)."""
        e = self.errors()
        return {"rmse": np.sqrt(np.mean(e**2, axis=0)), "final": e[-1], "max": e.max(axis=0)}

    def path_metrics(self) -> dict[str, np.ndarray]:
        r"""``cross_track``: the RMS distance to the reference path (m, ``cross_track_errors``:
        a lag along the path does not count); ``heading``: the RMS heading error (rad,
        wrapped to :math:`(-\pi, \pi]`)."""
        track = cross_track_errors(self.poses, self.reference)
        heading = np.angle(np.exp(1j * (self.poses[..., 2] - self.reference[..., 2])))
        return {"cross_track": np.sqrt(np.mean(track**2, axis=0)),
                "heading": np.sqrt(np.mean(heading**2, axis=0))}


_NEAREST = 64  # vertices of the reference path whose segments each point tests first
_PAIRS = 1 << 21  # point-vertex pairs a chunk of cross_track_errors holds (about 16 MB)


def cross_track_errors(poses: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """The distance (m) of every position of ``poses`` (K, ..., 3) to the reference path, the
    polyline through the positions of ``reference`` (K, ..., 3) in time order, (K, ...):
    the nearest point of any segment, wherever along the path it is. Exact: a segment nearer
    than the nearest vertex d has an end within d + (the longest segment), so the segments
    of the ``_NEAREST`` nearest vertices are enough where those include every such end; the
    other points (equidistant from much of the path, as a circle's centre) test them all."""
    points = poses[..., :2]
    path = np.broadcast_to(reference[..., :2], points.shape)
    batch = points.reshape(len(points), -1, 2)
    paths = path.reshape(len(points), -1, 2)
    out = np.empty(batch.shape[:2])
    for b in range(batch.shape[1]):
        out[:, b] = _to_polyline(batch[:, b], paths[:, b])
    return out.reshape(points.shape[:-1])


def _segment_distances(q: np.ndarray, start: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Distances of points q (..., 2) to segments start + [0, 1] step (..., 2)."""
    length2 = np.sum(step**2, axis=-1)
    along = np.sum((q - start) * step, axis=-1) / np.where(length2 > 0, length2, 1.0)
    gap = q - start - np.clip(along, 0.0, 1.0)[..., None] * step
    return np.sqrt(np.sum(gap**2, axis=-1))


def _to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """``cross_track_errors`` of points (n, 2) to the polyline through vertices (K, 2)."""
    if len(vertices) == 1:
        return np.linalg.norm(points - vertices[0], axis=-1)
    start, step = vertices[:-1], np.diff(vertices, axis=0)
    longest = float(np.sqrt(np.max(np.sum(step**2, axis=-1))))
    nearest = min(_NEAREST, len(vertices))
    squares = np.sum(vertices**2, axis=1)
    scale = float(np.max(np.abs(vertices))) + float(np.max(np.abs(points)))
    margin = 1e-6 * max(scale, 1.0)  # m: far above the product's rounding
    out = np.empty(len(points))
    rows = max(1, _PAIRS // len(vertices))
    for k in range(0, len(points), rows):
        q = points[k:k + rows]
        # |q - v|^2 by one matrix product (c, K): only to choose vertices, so its rounding
        # (1e-16 of |q|^2) is met by a margin in the test below
        d2 = np.sum(q**2, axis=1)[:, None] + squares[None] - 2.0 * (q @ vertices.T)
        index = np.argpartition(d2, nearest - 1, axis=1)[:, :nearest]
        near = np.sqrt(np.maximum(np.take_along_axis(d2, index, axis=1), 0.0))
        segments = np.clip(np.concatenate([index - 1, index], axis=1), 0, len(step) - 1)
        found = np.min(_segment_distances(q[:, None], start[segments], step[segments]), axis=1)
        exact = (nearest == len(vertices)) | (near.max(axis=1) > near.min(axis=1) + longest
                                               + margin)
        for i in np.flatnonzero(~exact):  # every segment
            found[i] = np.min(_segment_distances(q[i], start, step))
        out[k:k + rows] = found
    return out


def position_errors(poses: np.ndarray, reference: np.ndarray) -> np.ndarray:
    r""":math:`\lVert p - p_\mathrm{ref} \rVert` of poses (..., 3) against reference poses
    (broadcasting), m, (...)."""
    return np.linalg.norm(poses[..., :2] - reference[..., :2], axis=-1)


def primitive(model: KinematicModel, module: ModuleType, name: str) -> Primitive:
    """The robot's primitive called ``name`` (or labelled with that letter)."""
    table = primitives_for(model, module)
    robot = model.robot.name
    if not table:
        raise SymkinError(f"no motion primitives for {robot!r}: no admissible motion of its "
                          "model is realised by its driven wheels within its steering limits")
    for p in table:
        if name in (p.name, p.label):
            return p
    raise SymkinError(f"unknown primitive {name!r} for {robot} "
                      f"(available: {', '.join(p.name for p in table)})")


def primitive_inputs(module: ModuleType, prim: Primitive, params: dict | None = None
                     ) -> np.ndarray:
    """The constant inputs :math:`u` (N,) of a primitive: its own, or the IK's for its
    twist."""
    return np.asarray(prim.u if prim.u is not None else module.ik_local(prim.twist, params),
                      float)


def run_primitive(module: ModuleType, prim: Primitive, dt: float = 0.01, duration: float = 10.0,
                  integrator: str = "euler", params: dict | None = None) -> Run:
    u = primitive_inputs(module, prim, params)
    times, poses = integrate(module, np.zeros(3), lambda t: u, dt, duration, integrator, params)
    return Run(times, poses)


def open_loop_commands(module: ModuleType, trajectory: Trajectory, params: dict | None):
    """u(t) from the global IK along the reference (no feedback). The contact inverse's
    TwistNotAchievableWarning is not repeated at every step: ``twist_residual`` measures it
    along the whole reference once."""
    unachievable = getattr(module, "TwistNotAchievableWarning", None)

    def commands(t: float) -> np.ndarray:
        q, qdot = trajectory.state(t)
        if unachievable is None:
            return module.ik_global(q, qdot, params)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", unachievable)
            return module.ik_global(q, qdot, params)
    return commands


def twist_residual(module: ModuleType, trajectory: Trajectory, params: dict | None,
                   samples: int = 2001) -> float:
    r"""The largest relative miss
    :math:`\lVert \mathrm{FK}(\mathrm{IK}(\xi)) - \xi \rVert / \lVert \xi \rVert` of the
    reference's body twist :math:`\xi` over ``samples`` times in :math:`[0, T]`: 0 up to
    rounding where the reference is achievable (a circle at its crab heading), small for the
    quasi-static crab heading on a varying turn (the lemniscate)."""
    t = np.linspace(0.0, trajectory.duration, samples)
    q, qdot = trajectory.state(t)
    u = open_loop_commands(module, trajectory, params)(t)
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    twist = np.stack([c * qdot[:, 0] + s * qdot[:, 1], -s * qdot[:, 0] + c * qdot[:, 1],
                      qdot[:, 2]], -1)
    achieved = np.asarray(module.fk_local(u, params), dtype=float)
    miss = np.linalg.norm(achieved - twist, axis=-1)
    return float(np.max(miss / np.maximum(np.linalg.norm(twist, axis=-1), 1e-300)))


def required_steering(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                      params: dict | None, samples: int = 2001) -> dict[str, float]:
    """The largest ``|steering input|`` (rad) the global IK gives along the trajectory
    (``samples`` times over [0, T]), by steering input name (``robot.steer_inputs``: an
    independently steered wheel's own input, or a declared input that coupled wheels follow);
    {} for a robot without steering. The steering limits are not applied (``check_steering``
    refuses on them)."""
    inputs = model.robot.steer_inputs
    if not inputs:
        return {}
    t = np.linspace(0.0, trajectory.duration, samples)
    q, qdot = trajectory.state(t)
    with warnings.catch_warnings():  # the module's own limit warning: judged by the caller
        warnings.simplefilter("ignore")
        u = np.asarray(module.ik_global(q, qdot, params), dtype=float)
    n = len(model.speeds)
    return {s.name: float(np.max(np.abs(u[:, n + i]))) for i, s in enumerate(inputs)}


def check_steering(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                   params: dict | None, samples: int = 2001) -> None:
    """Refuse a trajectory whose IK steering inputs exceed their limits."""
    limits = steering_limits(model)
    if not limits:
        return
    for name, need in required_steering(model, module, trajectory, params, samples).items():
        if name in limits and need > limits[name]:
            raise SymkinError(
                f"{trajectory.name} is infeasible for {model.robot.name}: steering input "
                f"{name} would need a steering angle of {np.degrees(need):.1f} deg, its limit "
                f"is {np.degrees(limits[name]):.1f} deg"
            )


def run_trajectory(model: KinematicModel, module: ModuleType, trajectory: Trajectory,
                   dt: float = 0.01, integrator: str = "euler", params: dict | None = None,
                   command_params: dict | None = None) -> Run:
    """Open-loop execution: commands from the IK with ``command_params`` (default: the same
    parameters as the simulated robot, ``params``) along ``commanded_trajectory`` (the
    heading offset by the crab angle under the contact inverse), started on it; the run's
    reference is that trajectory."""
    command_params = params if command_params is None else command_params
    trajectory = commanded_trajectory(model, module, trajectory, command_params)
    check_steering(model, module, trajectory, command_params)
    commands = open_loop_commands(module, trajectory, command_params)
    q0, _ = trajectory.state(0.0)
    times, poses = integrate(module, q0, commands, dt, trajectory.duration, integrator, params)
    reference, _ = trajectory.state(times)
    ref = reference.reshape(reference.shape[:1] + (1,) * (poses.ndim - 2) + (3,))
    return Run(times, poses, np.broadcast_to(ref, poses.shape))


class Engine(Protocol):
    """A simulator that executes open-loop commands on a robot: ``run`` gives the times
    (K + 1,) and poses (K + 1, 3) of ``duration`` s commanded every ``dt`` s by
    ``commands(t)`` -> u (N,), from pose ``q0`` (default 0) with body twist ``twist0`` (m/s,
    m/s, rad/s; default at rest). ``symkin.physics.engine.Simulator`` is one; the caller
    passes it in, so that sim and physics do not import each other."""

    def run(self, commands: Callable[[float], np.ndarray], dt: float, duration: float,
            q0: np.ndarray | None = None, twist0: np.ndarray | None = None,
            progress: Callable[[float, float], None] | None = None
            ) -> tuple[np.ndarray, np.ndarray]: ...


# builds an Engine for a model's robot at ``params``, commanded with ``command_params``
# (name -> value; None: the defaults, or ``params``), e.g. physics.engine.Simulator
EngineFactory = Callable[[KinematicModel, Mapping[str, float] | None,
                          Mapping[str, float] | None], Engine]


def _launch(start: str, twist: np.ndarray) -> np.ndarray | None:
    """The body twist an engine run starts with: None (at rest) or ``twist`` ("moving")."""
    if start not in STARTS:
        raise ValueError(f"start must be one of {STARTS}, got {start!r}")
    return twist if start == "moving" else None


def run_trajectory_in(engine: EngineFactory, model: KinematicModel, module: ModuleType,
                      trajectory: Trajectory, dt: float = 0.01,
                      params: Mapping[str, float] | None = None,
                      command_params: Mapping[str, float] | None = None,
                      progress: Callable[[float, float], None] | None = None,
                      start: str = "rest") -> Run:
    """Open-loop execution of ``trajectory`` in ``engine``: the commands of
    ``run_trajectory`` (the global IK along the reference with ``command_params``, default
    ``params``) applied to the robot built at ``params``, started at the reference's q0 (of
    ``commanded_trajectory``: at the crab heading), at rest (``start`` "rest", as a robot
    spawned in a simulator starts: the motors' torque limit and the wheels' slip while it
    accelerates count) or moving with the reference's initial twist ("moving": what the
    kinematic model assumes, which measures the kinematics alone)."""
    command_params = params if command_params is None else command_params
    trajectory = commanded_trajectory(model, module, trajectory, command_params)
    check_steering(model, module, trajectory, command_params)
    commands = tabulated_commands(open_loop_commands(module, trajectory, command_params), dt,
                          step_count(dt, trajectory.duration))
    q0, _ = trajectory.state(0.0)
    sim = engine(model, params, command_params)
    times, poses = sim.run(commands, dt, trajectory.duration, q0,
                           _launch(start, trajectory.initial_twist()), progress)
    reference, _ = trajectory.state(times)
    return Run(times, poses, reference)


def tabulated_commands(commands: Callable[[np.ndarray], np.ndarray], dt: float, steps: int
                       ) -> Callable[[float], np.ndarray]:
    """``commands`` evaluated once on the whole grid t_k = k dt, k < ``steps`` (one vectorised
    call: a physics run asks for u(t_k) at every tick, and the IK's Python per call cost
    several times MuJoCo's steps for a small robot), looked up by the tick's time."""
    with warnings.catch_warnings():  # the steering was checked along the whole reference
        warnings.simplefilter("ignore")
        table = np.asarray(commands(np.arange(steps) * dt), dtype=float)

    def tabulated(t: float) -> np.ndarray:
        return table[int(round(t / dt))]

    return tabulated


def run_primitive_in(engine: EngineFactory, model: KinematicModel, module: ModuleType,
                     prim: Primitive, dt: float = 0.01, duration: float = 10.0,
                     params: Mapping[str, float] | None = None,
                     progress: Callable[[float, float], None] | None = None,
                     start: str = "rest",
                     command_params: Mapping[str, float] | None = None) -> Run:
    """A motion primitive's constant inputs (computed with ``command_params``, default
    ``params``) applied in ``engine`` to the robot built at ``params`` for ``duration`` s from
    q0 = 0, started at rest or (``start`` "moving") at the twist the kinematic run moves with
    from t = 0 (``run_trajectory_in``)."""
    command_params = params if command_params is None else command_params
    u = primitive_inputs(module, prim, command_params)
    sim = engine(model, params, command_params)
    twist0 = _launch(start, np.asarray(module.fk_local(u, command_params), dtype=float))
    times, poses = sim.run(lambda t: u, dt, duration, None, twist0, progress)
    return Run(times, poses)


def misalignment_names(model: KinematicModel) -> list[str]:
    """The mounting-misalignment parameters (one per wheel), in the description's order."""
    return [p.name for p in model.robot.parameters if p.misalignment_of is not None]


def _draw(rng: np.random.Generator, names: list[str], spread: float, samples: int
          ) -> dict[str, np.ndarray]:
    r"""``samples`` rows (samples, n_wheels) of :math:`\mathcal{N}(0, \text{spread}^2)`
    draws, as parameter columns."""
    draws = rng.normal(0.0, spread, (samples, len(names)))
    return {name: draws[:, i] for i, name in enumerate(names)}


def misalignment_draws(model: KinematicModel, spread: float, samples: int, seed: int
                       ) -> dict[str, np.ndarray]:
    r"""Random mounting errors: every wheel's
    :math:`\delta \sim \mathcal{N}(0, \text{spread}^2)`, rad, (samples,) each; row i of the
    (samples, n_wheels) draws is robot i, as ``monte_carlo`` draws them."""
    return _draw(np.random.default_rng(seed), misalignment_names(model), spread, samples)


def available_memory() -> int | None:
    """Bytes of memory available to this process (Linux MemAvailable), None if unknown."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _check_memory(samples: int, arrays: int = 1) -> None:
    needed = (arrays + 1) * 8 * samples  # the result arrays and one sorted copy (percentiles)
    available = available_memory()
    if available is not None and needed > available:
        what = "final errors" if arrays == 1 else "final errors and RMSEs"
        raise SymkinError(f"{samples:,} Monte Carlo samples need {needed / 2**30:.3g} GiB for "
                          f"their {what}, {available / 2**30:.3g} GiB are available")


@dataclass(frozen=True)
class MonteCarloErrors:
    r"""Per-rollout position errors, m, (samples,) each: at the end (``final``) and the RMSE
    over time, :math:`\sqrt{\tfrac{1}{K} \sum_k \lVert p_k - p_\mathrm{ref}(t_k) \rVert^2}`
    over all :math:`K` = steps + 1 samples (:math:`t = 0` included, as ``Run.metrics``)."""

    final: np.ndarray
    rmse: np.ndarray


def monte_carlo(model: KinematicModel, module: ModuleType, spread: float, samples: int,
                seed: int = 0, trajectory: Trajectory | None = None,
                prim: Primitive | None = None, dt: float = 0.01, duration: float = 10.0,
                integrator: str = "euler", chunk: int | None = None,
                progress: Callable[[int, int], None] | None = None) -> np.ndarray:
    r"""Tolerance analysis: ``samples`` robots with random, unmodelled mounting errors (every
    wheel's :math:`\delta \sim \mathcal{N}(0, \text{spread}^2)`, rad) execute the nominal
    commands of the trajectory (open loop) or of the primitive (for ``duration`` s). Returns
    their final position errors (samples,) m against the reference's end (the trajectory's, or
    the nominal robot's); ``monte_carlo_errors`` also gives each rollout's RMSE over time. The
    robots move as ``model``'s forward kinematics says: derive it from
    ``model_robot(robot, "contact")`` for the contact model (misaligned fixed wheels also slip
    sideways), "paper" for the ideal one.

    The rollouts run ``chunk`` (default CHUNK) at a time, keeping only each chunk's current
    poses (chunk, 3): memory is the final errors plus a few chunks, whatever ``samples`` and
    the number of steps. The draws come from one generator seeded with ``seed``, row by row
    (sample, wheel), so the result does not depend on ``chunk``. ``progress(done, samples)`` is
    called after every chunk. Refused (SymkinError) when the final errors do not fit in the
    available memory.
    """
    return _monte_carlo(model, module, spread, samples, seed, trajectory, prim, dt, duration,
                        integrator, chunk, progress, with_rmse=False).final


def monte_carlo_errors(model: KinematicModel, module: ModuleType, spread: float, samples: int,
                       seed: int = 0, trajectory: Trajectory | None = None,
                       prim: Primitive | None = None, dt: float = 0.01,
                       duration: float = 10.0, integrator: str = "euler",
                       chunk: int | None = None,
                       progress: Callable[[int, int], None] | None = None
                       ) -> MonteCarloErrors:
    """``monte_carlo`` (the same robots, the same ``final``, bit for bit) with each rollout's
    position RMSE over time against the reference at every step (the trajectory, or the
    nominal robot stepped alongside). A constant sideways drift on a closed path returns to
    the start (small final error) but not its RMSE. The squared errors are summed while
    stepping: memory is two arrays (samples,) plus a few chunks, whatever the number of
    steps."""
    return _monte_carlo(model, module, spread, samples, seed, trajectory, prim, dt, duration,
                        integrator, chunk, progress, with_rmse=True)


def _monte_carlo(model: KinematicModel, module: ModuleType, spread: float, samples: int,
                 seed: int, trajectory: Trajectory | None, prim: Primitive | None, dt: float,
                 duration: float, integrator: str, chunk: int | None,
                 progress: Callable[[int, int], None] | None, with_rmse: bool
                 ) -> MonteCarloErrors:
    """The rollouts of ``monte_carlo``; the RMSE array is empty unless ``with_rmse``."""
    chunk = CHUNK if chunk is None else chunk
    if samples < 1 or chunk < 1:
        raise ValueError(f"samples and chunk must be positive, got {samples}, {chunk}")
    _check_memory(samples, 2 if with_rmse else 1)
    if trajectory is not None:
        trajectory = commanded_trajectory(model, module, trajectory, {})
        check_steering(model, module, trajectory, {})
        commands = open_loop_commands(module, trajectory, {})
        steps = step_count(dt, trajectory.duration)
        q0, _ = trajectory.state(0.0)

        def references() -> Iterator[np.ndarray]:
            """The reference pose (3,) at t_k = k dt, k = 0, ..., steps."""
            return (trajectory.state(k * dt)[0] for k in range(steps + 1))

        def final_reference() -> np.ndarray:
            return trajectory.state(steps * dt)[0]
    elif prim is not None:
        u = primitive_inputs(module, prim)

        def commands(t: float) -> np.ndarray:
            return u

        steps = step_count(dt, duration)
        q0 = np.zeros(3)

        def references() -> Iterator[np.ndarray]:
            """The nominal robot's pose (3,) at t_k, stepped alongside the rollouts."""
            return poses_over_time(module, q0, commands, dt, steps, integrator, None)

        def final_reference() -> np.ndarray:
            return last_pose(pose_blocks(module, q0, commands, dt, steps, integrator, None,
                                         last_only=True))
    else:
        raise ValueError("give a trajectory or a primitive")
    names = misalignment_names(model)
    rng = np.random.default_rng(seed)
    final = np.empty(samples)
    rmse = np.empty(samples if with_rmse else 0)
    end = None if with_rmse else final_reference()  # all the final errors need
    for start in range(0, samples, chunk):
        n = min(chunk, samples - start)
        blocks = pose_blocks(module, q0, commands, dt, steps, integrator,
                             _draw(rng, names, spread, n), last_only=end is not None)
        if end is not None:  # only the last poses: no error at the other steps
            final[start:start + n] = position_errors(last_pose(blocks), end)
        else:
            squares = np.zeros(n)  # sum over the steps so far of |p_k - p_ref(t_k)|^2, m^2
            reference = references()
            for block in blocks:  # (count, n, 3) and the reference's (count, 1, 3)
                here = np.array([next(reference) for _ in range(len(block))])[:, None, :]
                errors = position_errors(block, here)  # (count, n) m
                squares += np.einsum("kn,kn->n", errors, errors)
            final[start:start + n] = errors[-1]  # those at t_K = T
            rmse[start:start + n] = np.sqrt(squares / (steps + 1))
        if progress is not None:
            progress(start + n, samples)
    return MonteCarloErrors(final, rmse)


def csv_text(header: list[str], columns: list[np.ndarray]) -> str:
    """CSV: the header, then one row per sample of the columns (K,) each (9 digits)."""
    rows = np.column_stack(columns)
    text = ",".join(header) + "\n" + "\n".join(",".join(f"{v:.9g}" for v in r) for r in rows)
    return text + "\n"


def error_statistics(errors: np.ndarray) -> dict[str, float]:
    """Mean, standard deviation, median, 90th/95th/99th percentiles (linear interpolation)
    and maximum of errors (n,), in their unit."""
    p50, p90, p95, p99 = np.percentile(errors, [50, 90, 95, 99])
    return {"mean": float(errors.mean()), "std": float(errors.std()), "median": float(p50),
            "p90": float(p90), "p95": float(p95), "p99": float(p99),
            "max": float(errors.max())}
