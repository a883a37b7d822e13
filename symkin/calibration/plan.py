"""Excitation plans: what to drive so that a calibration log identifies the parameters.

``excitation_plan(model)`` chooses the run by the robot's class:

* non-holonomic without steering (differential drive, skid-steer: Campion types (2,0) and
  (1,0) without steering inputs): Borenstein & Feng's UMBmark (IEEE T-RA 12(6), 1996), an
  L x L square (``side``, default 4 m) driven clockwise and counter-clockwise, ``runs`` times
  each (UMBmark: 5), as straight legs and 90 deg turns on the spot with a short rest at every
  corner. The clockwise square turns right: (0, 0) -> (L, 0) -> (L, -L) -> (0, -L); the
  counter-clockwise square turns left through (L, L). Each run ends with the fourth turn, so
  it ends where and how it started;
* holonomic (delta_m = 3: mecanum, omni): forward, backward, left, right and both diagonals
  (each out and back, ``side`` m), then a full turn in place each way, heading otherwise held;
* steered (car-like: ackermann, car4, tricycle; any robot with steering inputs): a straight
  run, then a full circle left and a full circle right at each of a few steering angles
  (1/4, 1/2 and 3/4 of min(steering limit, 40 deg), a little less after the circle's
  duration is rounded to whole ticks) with straights between them, driven at a constant
  speed (slower where the yaw rate would exceed ``turn_rate``): the steering changes smoothly
  (curvature ramps) while the robot rolls, never at rest. ``runs`` and ``rest`` do not apply.

Stop-and-go segments follow a minimum-jerk profile (position 10 u^3 - 15 u^4 + 6 u^5 of
u = t / T: speed and acceleration continuous, zero at both ends), its peak speed the limit
(``speed`` m/s, ``turn_rate`` rad/s; the study's primitives' 0.5 m/s and 0.5 rad/s): T =
1.875 distance / peak. The reference pose is the integral of the body twist, computed once on
a 1 ms grid (midpoint rule) and between grid points by one more midpoint step: the pose and its
derivative agree to ~1e-9 (the square's corners are exact to 1e-13 m), and the plan is the
same, bit for bit, every time. Every segment lasts a whole number of TICKs (0.1 s), so runs
with dt = 0.01 s step through it exactly.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim.primitives import (
    SPEED,
    TURN_RATE,
    admissible_rotation,
    admissible_translations,
    arc_curvature,
    fixed_rows,
    steering_limits,
)
from symkin.sim.trajectories import Trajectory

__all__ = ["Segment", "Plan", "PlanTrajectory", "excitation_plan", "umbmark_square",
           "GRID", "TICK", "whole", "MAX_CAR_STEER", "STEER_FRACTIONS"]

GRID = 1e-3  # s, the step on which the reference pose is integrated
MAX_CAR_STEER = math.radians(40.0)  # rad: the circles' steering, at most (of the limit)
STEER_FRACTIONS = (0.25, 0.5, 0.75)  # of min(limit, MAX_CAR_STEER): the circles' steering
PEAK = 1.875  # the minimum-jerk profile's peak speed over its mean speed
TICK = 0.1  # s: every segment lasts a whole number of these (runs step dt = 0.01 s)


def whole(seconds: float) -> float:
    """``seconds`` rounded up to a whole number of TICKs (a move then peaks just below its
    speed limit)."""
    return math.ceil(seconds / TICK - 1e-9) * TICK


def _smooth(u: np.ndarray) -> np.ndarray:
    """The minimum-jerk blend p(u) = 10 u^3 - 15 u^4 + 6 u^5 on [0, 1] (0 -> 1)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def _smooth_rate(u: np.ndarray) -> np.ndarray:
    """p'(u) = 30 u^2 (1 - u)^2 on [0, 1], 0 outside."""
    inside = (u >= 0.0) & (u <= 1.0)
    return np.where(inside, 30.0 * u**2 * (1.0 - u) ** 2, 0.0)


@dataclass(frozen=True)
class Segment:
    """One piece of the plan: ``start`` and ``duration`` in s, what to drive (``text``) and
    what it excites (``identifies``: parameter names).

    The body twist over the segment (m/s, m/s, rad/s) at local time tau in [0, duration]:
    ``kind`` "move": ``direction`` (3,) x (amount / duration) x p'(tau / duration) (a
    stop-and-go translation or turn of ``amount`` m or rad); "rest": zero; "cruise":
    speed(tau) x (``direction`` + k(tau) ``rotation``) with the speed going from ``speed0`` to
    ``speed1`` and k (the turn per metre, 1/m) from ``k0`` to ``k1`` along p(tau / duration)."""

    name: str
    text: str
    kind: str
    start: float
    duration: float
    identifies: tuple[str, ...] = ()
    direction: tuple[float, float, float] = (0.0, 0.0, 0.0)
    amount: float = 0.0
    rotation: tuple[float, float, float] = (0.0, 0.0, 1.0)
    speed0: float = 0.0
    speed1: float = 0.0
    k0: float = 0.0
    k1: float = 0.0

    def twist(self, tau: np.ndarray) -> np.ndarray:
        """Body twist (..., 3) at local times tau (...,) s."""
        tau = np.asarray(tau, dtype=float)
        u = tau / self.duration
        d = np.asarray(self.direction)
        if self.kind == "rest":
            return np.zeros(tau.shape + (3,))
        if self.kind == "move":
            return (self.amount / self.duration * _smooth_rate(u))[..., None] * d
        blend = _smooth(u)[..., None]
        speed = self.speed0 + (self.speed1 - self.speed0) * blend
        k = self.k0 + (self.k1 - self.k0) * blend
        return speed * (d + k * np.asarray(self.rotation))


@dataclass(frozen=True, eq=False)
class PlanTrajectory(Trajectory):
    """A ``Trajectory`` made of segments: ``state(t)`` integrates their body twists (see the
    module docstring); ``nodes`` (K, 3) are the poses at t = k GRID."""

    segments: tuple[Segment, ...] = ()
    nodes: np.ndarray = field(default_factory=lambda: np.zeros((1, 3)))

    def twist(self, t) -> np.ndarray:
        """Body twist (..., 3) at times t (...,) s: the segment's that contains t."""
        t = np.asarray(t, dtype=float)
        starts = np.array([s.start for s in self.segments])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0,
                        len(self.segments) - 1)
        out = np.zeros(t.shape + (3,))
        for i, segment in enumerate(self.segments):
            chosen = index == i
            if np.any(chosen):
                out[chosen] = segment.twist(t[chosen] - segment.start)
        return out

    def state(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Reference pose q(t) (..., 3) (theta continuous) and q_dot(t) (..., 3)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        k = np.minimum(np.floor(t / GRID).astype(int), len(self.nodes) - 1)
        tau = t - k * GRID
        start = self.nodes[k]
        mid = self.twist(k * GRID + 0.5 * tau)
        theta_mid = start[..., 2] + 0.5 * tau * mid[..., 2]
        c, s = np.cos(theta_mid), np.sin(theta_mid)
        pose = np.stack([start[..., 0] + tau * (c * mid[..., 0] - s * mid[..., 1]),
                         start[..., 1] + tau * (s * mid[..., 0] + c * mid[..., 1]),
                         start[..., 2] + tau * mid[..., 2]], -1)
        xi = self.twist(t)
        c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
        pose_dot = np.stack([c * xi[..., 0] - s * xi[..., 1], s * xi[..., 0] + c * xi[..., 1],
                             xi[..., 2]], -1)
        return pose, pose_dot

    def position(self, t):
        pose, dot = self.state(t)
        nan = np.full_like(pose[..., 0], np.nan)  # no second derivatives: not needed
        return pose[..., 0], pose[..., 1], dot[..., 0], dot[..., 1], nan, nan


def _trajectory(name: str, segments: list[Segment], parameters: dict[str, float]
                ) -> PlanTrajectory:
    """The segments' poses integrated on the GRID from q0 = 0 (midpoint rule)."""
    duration = segments[-1].start + segments[-1].duration
    steps = int(math.ceil(duration / GRID - 1e-9))
    bare = PlanTrajectory(name, duration, parameters, False, tuple(segments))
    mid = bare.twist((np.arange(steps) + 0.5) * GRID)
    theta = np.concatenate([[0.0], np.cumsum(GRID * mid[:, 2])])
    theta_mid = theta[:-1] + 0.5 * GRID * mid[:, 2]
    c, s = np.cos(theta_mid), np.sin(theta_mid)
    x = np.concatenate([[0.0], np.cumsum(GRID * (c * mid[:, 0] - s * mid[:, 1]))])
    y = np.concatenate([[0.0], np.cumsum(GRID * (s * mid[:, 0] + c * mid[:, 1]))])
    return PlanTrajectory(name, duration, parameters, False, tuple(segments),
                          np.stack([x, y, theta], -1))


class _Builder:
    """Appends segments one after the other."""

    def __init__(self) -> None:
        self.segments: list[Segment] = []
        self.ticks = 0  # the time so far, in TICKs

    def add(self, name: str, text: str, kind: str, duration: float,
            identifies: tuple[str, ...] = (), **kwargs) -> None:
        """Append a segment of ``duration`` s (a whole number of TICKs: ``whole``)."""
        ticks = int(round(duration / TICK))
        self.segments.append(Segment(name, text, kind, self.ticks * TICK, ticks * TICK,
                                     identifies, **kwargs))
        self.ticks += ticks

    def move(self, name: str, text: str, direction: tuple[float, float, float],
             amount: float, peak: float, identifies: tuple[str, ...]) -> None:
        """A stop-and-go move of ``amount`` (m or rad) along the unit ``direction``."""
        self.add(name, text, "move", whole(PEAK * amount / peak), identifies,
                 direction=direction, amount=amount)

    def rest(self, seconds: float) -> None:
        if seconds > 0:
            self.add("rest", f"stand still {seconds:g} s", "rest", seconds)


@dataclass(frozen=True)
class _Kinds:
    """The model's parameters by what they scale: the wheel radii, the other geometry (track,
    wheelbase), the mounting misalignments."""

    radii: tuple[str, ...]
    geometry: tuple[str, ...]
    misalignments: tuple[str, ...]


def _kinds(model: KinematicModel) -> _Kinds:
    """The calibration's unknowns (``unknowns.default_unknowns``, time offset aside): each
    driven wheel's ``radius_<wheel>``, the lengths and the misalignments the forward
    kinematics depends on."""
    from symkin.calibration.unknowns import default_unknowns

    radii, geometry, misalignments = [], [], []
    for u in default_unknowns(model, offset=False):
        {"radius": radii, "parameter": geometry, "misalignment": misalignments}[u.kind].append(
            u.name)
    return _Kinds(tuple(radii), tuple(geometry), tuple(misalignments))


def umbmark_square(side: float = 4.0, clockwise: bool = True, runs: int = 1,
                   speed: float = SPEED, turn_rate: float = TURN_RATE, rest: float = 1.0,
                   kinds: _Kinds | None = None) -> PlanTrajectory:
    """UMBmark's square of ``side`` m, clockwise (turning right) or not, ``runs`` times: per
    corner a straight leg, a rest of ``rest`` s, a 90 deg turn on the spot, a rest."""
    builder = _Builder()
    _square(builder, side, clockwise, runs, speed, turn_rate, rest, kinds or _Kinds((), (), ()))
    direction = "cw" if clockwise else "ccw"
    return _trajectory(f"umbmark_{direction}", builder.segments,
                       {"side": side, "runs": float(runs)})


def _square(builder: _Builder, side: float, clockwise: bool, runs: int, speed: float,
            turn_rate: float, rest: float, kinds: _Kinds) -> None:
    sign = -1.0 if clockwise else 1.0
    way = "clockwise" if clockwise else "counter-clockwise"
    legs = kinds.radii + kinds.misalignments
    turns = kinds.geometry + kinds.radii
    for run in range(1, runs + 1):
        for corner in range(1, 5):
            builder.move(f"{way} run {run}, leg {corner}",
                         f"straight {side:g} m forward (the UMBmark square, {way})",
                         (1.0, 0.0, 0.0), side, speed, legs)
            builder.rest(rest)
            builder.move(f"{way} run {run}, corner {corner}",
                         f"turn 90 deg {'right' if clockwise else 'left'} on the spot",
                         (0.0, 0.0, sign), math.pi / 2, turn_rate, turns)
            builder.rest(rest)


@dataclass(frozen=True, eq=False)
class Plan:
    """An excitation run: the reference ``trajectory`` (from q0 = 0, ``PlanTrajectory``),
    its ``segments`` and the ``parameters`` it is meant to identify. ``module`` is the
    model's generated NumPy module (its ``ik_global`` gives the inputs)."""

    model: KinematicModel
    module: ModuleType
    trajectory: PlanTrajectory
    parameters: tuple[str, ...]
    kind: str  # "umbmark" | "holonomic" | "steered"

    @property
    def segments(self) -> tuple[Segment, ...]:
        return self.trajectory.segments

    @property
    def duration(self) -> float:
        return self.trajectory.duration

    def inputs(self, t: np.ndarray) -> np.ndarray:
        """The IK's inputs (K, N) at times t (K,) s: wheel speeds (m/s or rad/s), steering
        inputs (rad), at the nominal parameters."""
        q, qdot = self.trajectory.state(np.asarray(t, dtype=float))
        with warnings.catch_warnings():  # the steering limits hold: checked by the plan
            warnings.simplefilter("ignore")
            u = np.asarray(self.module.ik_global(q, qdot, None), dtype=float)
        return u.reshape(len(q), -1)

    def table(self, dt: float = 0.01) -> tuple[list[str], np.ndarray]:
        """Column names and rows (K, 4 + N) at t = k dt: t, x, y, theta, the inputs."""
        steps = int(round(self.duration / dt))
        t = np.arange(steps + 1) * dt
        q, _ = self.trajectory.state(t)
        names = ["t", "x", "y", "theta"] + [str(s) for s in self.model.inputs]
        return names, np.column_stack([t, q, self.inputs(t)])

    def csv_text(self, dt: float = 0.01) -> str:
        """``t,x,y,theta,<inputs>`` every ``dt`` s (m, rad, the inputs' units), values with
        10 significant digits (the same bytes every time)."""
        names, rows = self.table(dt)
        lines = [",".join(names)]
        lines += [",".join(f"{v + 0.0:.10g}" for v in row) for row in rows]
        return "\n".join(lines) + "\n"

    def to_csv(self, path: str | Path, dt: float = 0.01) -> None:
        """Write ``csv_text(dt)`` to ``path`` (atomically)."""
        from symkin.files import write_set

        write_set([(Path(path), self.csv_text(dt))])

    def describe(self) -> str:
        """The plan in words: one line per segment (rests folded into the previous one)."""
        robot = self.model.robot
        title = {"umbmark": "UMBmark (Borenstein & Feng 1996): the square clockwise and "
                            "counter-clockwise",
                 "holonomic": "translations along every axis and diagonal, turns in place",
                 "steered": "circles left and right at several steering angles, straights"}
        lines = [f"{robot.name}: excitation plan, {title[self.kind]}; "
                 f"{self.duration:.1f} s in all",
                 f"parameters: {', '.join(self.parameters) or '(none)'}"]
        chosen = set(self.parameters)
        for i, seg in enumerate(s for s in self.segments if s.kind != "rest"):
            ids = [p for p in seg.identifies if p in chosen]
            after = self._rest_after(seg)
            rest = f" + {after:g} s rest" if after else ""
            lines.append(f"{i + 1:3d}. {seg.start:7.1f} s  {seg.duration:5.1f} s{rest}  "
                         f"{seg.name}: {seg.text}"
                         + (f"  [excites {', '.join(ids)}]" if ids else ""))
        return "\n".join(lines) + "\n"

    def _rest_after(self, segment: Segment) -> float:
        segments = list(self.segments)
        i = segments.index(segment)
        return segments[i + 1].duration if i + 1 < len(segments) and \
            segments[i + 1].kind == "rest" else 0.0


def _numpy_module(model: KinematicModel) -> ModuleType:
    from symkin.runtime import numpy_module as numpy_target

    return numpy_target(model, None)


def excitation_plan(model: KinematicModel, params: list[str] | None = None, *,
                    side: float = 4.0, runs: int = 5, speed: float = SPEED,
                    turn_rate: float = TURN_RATE, rest: float = 1.0,
                    module: ModuleType | None = None) -> Plan:
    """The excitation run for ``model`` (see the module docstring) meant to identify
    ``params`` (parameter names; default every radius, geometry and misalignment parameter).
    ``side`` m: the square's side, the translations' and straights' length; ``runs``: the
    UMBmark squares per direction (the other plans are driven once: repeat the log for
    more); ``speed`` m/s and ``turn_rate`` rad/s: the peak speeds; ``rest`` s at every stop.
    ``module``: the model's generated NumPy module (default: rendered here). A parameter that
    no segment excites is refused (SymkinError)."""
    if not (side > 0 and speed > 0 and turn_rate > 0 and rest >= 0 and runs >= 1):
        raise ValueError(f"side, speed, turn_rate and runs must be positive, rest not negative"
                         f" (got {side}, {speed}, {turn_rate}, {runs}, {rest})")
    robot = model.robot
    kinds = _kinds(model)
    known = kinds.radii + kinds.geometry + kinds.misalignments
    chosen = tuple(known) if params is None else tuple(params)
    for name in chosen:
        if name not in known:
            raise SymkinError(f"--params: {robot.name} has no parameter {name!r} that a "
                              f"calibration estimates (these: {', '.join(known)})")
    module = _numpy_module(model) if module is None else module
    builder = _Builder()
    if robot.steer_inputs:
        kind = "steered"
        _steered(builder, model, module, kinds, side, speed, turn_rate)
    elif model.structure.holonomic:
        kind = "holonomic"
        _holonomic(builder, kinds, side, speed, turn_rate, rest)
    else:
        kind = "umbmark"
        for clockwise in (True, False):
            _square(builder, side, clockwise, runs, speed, turn_rate, rest, kinds)
    excited = set().union(*(s.identifies for s in builder.segments))
    missing = [name for name in chosen if name not in excited]
    if missing:
        raise SymkinError(f"{robot.name}: the {kind} plan does not excite "
                          f"{', '.join(missing)}")
    trajectory = _trajectory(f"{robot.name}_excitation", builder.segments,
                             {"side": side, "speed": speed, "turn_rate": turn_rate})
    return Plan(model, module, trajectory, chosen, kind)


def _holonomic(builder: _Builder, kinds: _Kinds, side: float, speed: float,
               turn_rate: float, rest: float) -> None:
    """Out and back along x, y and both diagonals, then a full turn each way."""
    translate = kinds.radii + kinds.geometry + kinds.misalignments
    turn = kinds.radii + kinds.geometry
    h = math.sqrt(0.5)
    for name, text, (dx, dy) in (
            ("forward", "forward", (1.0, 0.0)), ("left", "sideways to the left", (0.0, 1.0)),
            ("diagonal front-left", "diagonally, front-left", (h, h)),
            ("diagonal front-right", "diagonally, front-right", (h, -h))):
        builder.move(name, f"{text} {side:g} m, heading held", (dx, dy, 0.0), side, speed,
                     translate)
        builder.rest(rest)
        builder.move(f"{name}, back", f"back {side:g} m to the start", (-dx, -dy, 0.0), side,
                     speed, translate)
        builder.rest(rest)
    for name, sign in (("turn counter-clockwise", 1.0), ("turn clockwise", -1.0)):
        builder.move(name, f"{name.split()[1]} 360 deg in place", (0.0, 0.0, sign),
                     2 * math.pi, turn_rate, turn)
        builder.rest(rest)


def _steered(builder: _Builder, model: KinematicModel, module: ModuleType, kinds: _Kinds,
             side: float, speed: float, turn_rate: float) -> None:
    """A straight run, then full circles left and right at STEER_FRACTIONS of the steering
    limit, at a constant speed with smooth curvature changes."""
    c1f = fixed_rows(model)
    translations = admissible_translations(c1f)
    rotation = admissible_rotation(c1f)
    if rotation is None or not len(translations):
        raise SymkinError(f"{model.robot.name}: no forward motion and turn to drive circles")
    forward = np.append(translations[0], 0.0)
    limits = steering_limits(model).values()
    top = min(min(limits, default=math.inf), MAX_CAR_STEER)
    direction = tuple(float(v) for v in forward)
    turn = tuple(float(v) for v in rotation)
    common = {"direction": direction, "rotation": turn}
    everything = kinds.radii + kinds.geometry + kinds.misalignments
    ramp = whole(2.0 * 2.0 / speed)  # s: from rest to speed over about 2 m
    builder.add("start", f"accelerate straight ahead to {speed:g} m/s", "cruise", ramp,
                kinds.radii + kinds.misalignments, speed0=0.0, speed1=speed, **common)
    builder.add("straight", f"straight {side:g} m at {speed:g} m/s", "cruise", whole(side / speed),
                kinds.radii + kinds.misalignments, speed0=speed, speed1=speed, **common)
    for fraction in STEER_FRACTIONS:
        angle = fraction * top
        k = arc_curvature(model, module, forward, rotation, angle)
        if k is None:
            continue
        # the yaw rate v k at most turn_rate: slower on tight circles
        v = min(speed, turn_rate / k)
        blend = whole(max(2.0, 0.25 * math.pi / (v * k)))  # s of steering in (1/8 turn)
        # the turn in the ramps: v k blend / 2 each; the rest of 2 pi at constant k, whose
        # duration rounded up takes k down a little (the steering then stays within angle)
        hold = whole((2 * math.pi - v * k * blend) / (v * k))
        k = 2 * math.pi / (v * (blend + hold))
        degrees = math.degrees(angle)
        for side_name, sign in (("left", 1.0), ("right", -1.0)):
            kk = sign * k
            name = f"circle {side_name} {degrees:.3g} deg"
            radius = 1.0 / k
            if v < speed:
                builder.add(f"{name}, slow down", f"slow to {v:.3g} m/s", "cruise", 2.0,
                            everything, speed0=speed, speed1=v, **common)
            builder.add(f"{name}, steer in", f"steer to {sign * degrees:+.3g} deg while "
                        "rolling", "cruise", blend, everything, speed0=v, speed1=v, k0=0.0,
                        k1=kk, **common)
            builder.add(name, f"full circle {side_name}, radius about {radius:.3g} m at "
                        f"{v:.3g} m/s", "cruise", hold, everything, speed0=v, speed1=v, k0=kk,
                        k1=kk, **common)
            builder.add(f"{name}, steer out", "steer back to straight ahead", "cruise", blend,
                        everything, speed0=v, speed1=v, k0=kk, k1=0.0, **common)
            if v < speed:
                builder.add(f"{name}, speed up", f"back to {speed:g} m/s", "cruise", 2.0,
                            kinds.radii + kinds.misalignments, speed0=v, speed1=speed,
                            **common)
            builder.add(f"{name}, straight", f"straight {side / 2:g} m", "cruise",
                        whole(0.5 * side / speed), kinds.radii + kinds.misalignments, speed0=speed,
                        speed1=speed, **common)
    builder.add("stop", "slow to a stop straight ahead", "cruise", ramp,
                kinds.radii + kinds.misalignments, speed0=speed, speed1=0.0, **common)
