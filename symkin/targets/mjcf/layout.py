"""The numeric layout of a robot at given parameter values: where each wheel touches the
ground, which way it rolls (misalignment included) and, for a robot whose wheels alone do not
stand (a differential drive's two wheels on one axle), where frictionless supports go.

Conventions (Siegwart et al.; the model's rows): a wheel's axle direction is
psi = alpha + beta + delta (+ its steering angle); it rolls along d = (sin psi, -cos psi) for a
positive wheel speed and spins about n = (cos psi, sin psi) (n = z x d: positive spin about n
rolls it along d). A Swedish wheel's rollers do not slip along cos(gamma) d + sin(gamma) n at
the contact: that is the direction of the bottom roller's axis.

Steering: every steered wheel has its own steering hinge, whose angle is the wheel's steering
expression ``w.steering`` at the commanded steering inputs (``Steering``): its own input, or,
for a coupled wheel, its coupling (e.g. exact Ackermann geometry) evaluated numerically at the
physical robot's parameters. The hinge's range is the input's limit, or for a coupled wheel
the largest |angle| its coupling reaches within its inputs' limits (pi if one is unlimited).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from symkin.derivation.evaluate import FloatProgram, evaluate_exprs
from symkin.derivation.wheels import axle_angle
from symkin.description.schema import Robot, Wheel, WheelType
from symkin.errors import SymkinError
from symkin.wheels import WheelKind, kind_of

__all__ = ["WheelLayout", "Layout", "robot_layout", "SUPPORT_RADIUS", "Steering",
           "steer_range"]

SUPPORT_RADIUS = 0.02  # m, frictionless ball supports
MIN_SUPPORT_ARM = 0.05  # m, a support's least distance from the centre


@dataclass(frozen=True)
class WheelLayout:
    name: str
    type: WheelType
    position: tuple[float, float]  # contact point (steering axis of a steered wheel), m
    radius: float  # m
    psi: float  # axle direction with misalignment, steering angle 0, rad
    gamma: float  # roller angle, rad (0 unless Swedish)
    driven: bool
    steer_limit: float | None  # the steering hinge's range |angle| <= steer_limit, rad

    @property
    def kind(self) -> WheelKind:
        """What its type has (``symkin.wheels``): ``kind.body`` is what the model builds."""
        return kind_of(self.type)

    @property
    def rolling(self) -> tuple[float, float]:
        """Unit direction d the wheel rolls along for a positive speed (body frame)."""
        return math.sin(self.psi), -math.cos(self.psi)

    @property
    def axle(self) -> tuple[float, float]:
        """Unit spin axis n = z x d (body frame)."""
        return math.cos(self.psi), math.sin(self.psi)


@dataclass(frozen=True)
class Layout:
    wheels: tuple[WheelLayout, ...]
    centre: tuple[float, float]  # centre of the contacts' bounding box, m
    supports: tuple[tuple[float, float], ...]  # frictionless ball supports, m
    normal: tuple[float, float] = (1.0, 0.0)  # the supports' direction from the centre

    def contacts(self) -> list[tuple[float, float]]:
        return [w.position for w in self.wheels]


def _value(expr: sp.Expr, values: Mapping[sp.Symbol, float]) -> float:
    return float(sp.sympify(expr).xreplace(values))


REACH_SAMPLES = 121  # samples of a coupling over its input's range (then refined)
REACH_GRID = 11  # samples per input of a coupling of several inputs


class Steering:
    """The steered wheels' angles (rad, in ``robot.steered``'s order) from the steering
    inputs (rad, in ``robot.steer_inputs``' order) at parameter ``values`` (symbol -> float):
    an independently steered wheel's angle is its input, a coupled wheel's its coupling
    expression, evaluated numerically (``derivation.evaluate``: in float64 by a
    ``FloatProgram``, else in mpmath; no code is generated from the description's text)."""

    def __init__(self, robot: Robot, values: Mapping[sp.Symbol, float]) -> None:
        self.inputs = robot.steer_inputs
        self._names = [w.name for w in robot.steered]
        index = {s: i for i, s in enumerate(self.inputs)}
        numbers = {k: sp.Float(v, 20) for k, v in values.items() if k not in index}
        self._direct: list[int | None] = []
        self._exprs: list[sp.Expr | None] = []
        for w in robot.steered:
            if w.steer is not None:
                self._direct.append(index[w.steer])
                self._exprs.append(None)
            else:
                self._direct.append(None)
                self._exprs.append(sp.sympify(w.coupling).xreplace(numbers))
        self._cache: tuple[tuple[float, ...], np.ndarray] | None = None
        # float64 programs of the couplings (a servo's angle at every physics tick); None:
        # one has a node they do not know, so mpmath evaluates them all
        programs = [FloatProgram.of(e, list(self.inputs)) for e in self._exprs if e is not None]
        self._programs = programs if all(p is not None for p in programs) else None

    def angles(self, inputs) -> np.ndarray:
        """The wheels' steering angles (n_steered,) at the steering inputs (rad)."""
        key = tuple(float(v) for v in np.ravel(inputs))
        if len(key) != len(self.inputs):
            raise ValueError(f"{len(key)} steering inputs given, the robot has "
                             f"{len(self.inputs)}")
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1].copy()
        env = dict(zip(self.inputs, key))
        if self._programs is not None:
            values = iter([program(key) for program in self._programs])
        else:
            coupled = [(None, e) for e in self._exprs if e is not None]
            values = iter([_real(v) for v in evaluate_exprs(coupled, env, 17)])
        out = np.array([key[i] if i is not None else next(values)
                        for i in self._direct], dtype=float)
        if not np.all(np.isfinite(out)):
            wheel = self._names[int(np.flatnonzero(~np.isfinite(out))[0])]
            given = ", ".join(f"{s} = {v:g}" for s, v in env.items())
            raise SymkinError(f"wheel {wheel}: its steering angle has no real value at "
                              f"{given} rad")
        self._cache = (key, out)
        return out.copy()


def _real(value) -> float:
    """An mpmath value as a float (NaN where it is not real)."""
    imag = getattr(value, "imag", 0)
    return float(value.real) if imag == 0 else math.nan


def _reach(expr: sp.Expr, inputs: list[sp.Symbol], limits: list[float]) -> float:
    """The largest |expr| over the box |input_i| <= limit_i: a grid over the box (its
    corners included), refined around the best sample by golden sections for one input."""
    program = FloatProgram.of(expr, list(inputs))

    def value(point) -> float:
        v = program(tuple(point)) if program is not None else _real(
            evaluate_exprs([(None, expr)], dict(zip(inputs, point)), 17)[0])
        return abs(v) if math.isfinite(v) else -math.inf

    if len(inputs) == 1:
        grid = np.linspace(-limits[0], limits[0], REACH_SAMPLES)
        samples = [value((float(t),)) for t in grid]
        k = int(np.argmax(samples))
        best = samples[k]
        lo, hi = float(grid[max(k - 1, 0)]), float(grid[min(k + 1, len(grid) - 1)])
        ratio = (math.sqrt(5) - 1) / 2
        for _ in range(40):  # golden sections in the bracket around the best sample
            a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
            fa, fb = value((a,)), value((b,))
            best = max(best, fa, fb)
            if fa >= fb:
                hi = b
            else:
                lo = a
        return best
    axes = [np.linspace(-lim, lim, REACH_GRID) for lim in limits]
    mesh = np.meshgrid(*axes, indexing="ij")
    return max(value(tuple(float(m.flat[i]) for m in mesh)) for i in range(mesh[0].size))


def steer_range(robot: Robot, wheel: Wheel, values: Mapping[sp.Symbol, float]
                ) -> float | None:
    """The range R of ``wheel``'s steering hinge, |angle| <= R (rad; None: unlimited, and
    None for a wheel that is not steered): its input's limit, or for a coupled wheel the
    largest |angle| its coupling reaches within its inputs' limits at parameter ``values``
    (None when an input is unlimited or the reach is pi or more)."""
    if not wheel.kind.steers:
        return None
    if wheel.steer is not None:
        return None if wheel.steer_limit is None else _value(wheel.steer_limit, values)
    limits = robot.steer_limits
    inputs = [s for s in robot.steer_inputs if wheel.coupling.has(s)]
    if any(limits[s] is None for s in inputs):
        return None
    numbers = {k: sp.Float(v, 20) for k, v in values.items() if k not in inputs}
    expr = sp.sympify(wheel.coupling).xreplace(numbers)
    reach = _reach(expr, inputs, [_value(limits[s], values) for s in inputs])
    return reach if math.isfinite(reach) and 0 < reach < math.pi else None


def robot_layout(robot: Robot, values: Mapping[sp.Symbol, float], length: float | None = None
                 ) -> Layout:
    """The layout at parameter ``values`` (symbol -> float, misalignments included). When
    the contacts lie on one line, two supports are placed on its normal, ``length / 2`` (the
    chassis' extent along the normal; default: the line's length) less a ball's radius either
    side of the centre, and at least 0.05 m from it."""
    wheels = []
    for w in robot.wheels:
        wheels.append(WheelLayout(
            name=w.name, type=w.type,
            position=(_value(w.x, values), _value(w.y, values)),
            radius=_value(w.radius, values),
            psi=_value(axle_angle(w) + w.delta, values),
            gamma=_value(w.gamma, values),
            driven=w.driven,
            steer_limit=steer_range(robot, w, values),
        ))
    points = np.array([w.position for w in wheels])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2)
    supports: tuple[tuple[float, float], ...] = ()
    spread = points - points.mean(axis=0)
    singular = np.linalg.svd(spread, compute_uv=False) if len(points) > 1 else np.zeros(1)
    extent = float(np.max(np.linalg.norm(spread, axis=1))) if len(points) > 1 else 0.0
    if len(points) < 3 or singular[-1] < 1e-3 * max(extent, 1e-9) or len(singular) < 2:
        # one line (or one point): a ball either side of it carries the chassis
        if len(points) > 1 and extent > 0:
            direction = np.linalg.svd(spread)[2][0]
            normal = np.array([-direction[1], direction[0]])
        else:
            normal = np.array([1.0, 0.0])
        half = (length if length is not None else max(2 * extent, 0.2)) / 2 - SUPPORT_RADIUS
        half = max(half, MIN_SUPPORT_ARM)
        c = np.array(centre)
        supports = tuple((float(p[0]), float(p[1])) for p in (c + half * normal,
                                                              c - half * normal))
        return Layout(tuple(wheels), centre, supports, (float(normal[0]), float(normal[1])))
    return Layout(tuple(wheels), centre, supports)
