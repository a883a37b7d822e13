"""The numeric layout of a robot at given parameter values: where each wheel touches the
ground, which way it rolls (misalignment included) and, for a robot whose wheels alone do not
stand (a differential drive's two wheels on one axle), where frictionless supports go.

Conventions (Siegwart et al.; the model's rows): a wheel's plane angle is
psi = alpha + beta + delta (+ its steering angle); it rolls along d = (sin psi, -cos psi) for a
positive wheel speed and spins about n = (cos psi, sin psi) (n = z x d: positive spin about n
rolls it along d). A Swedish wheel's rollers do not slip along cos(gamma) d + sin(gamma) n at
the contact: that is the direction of the bottom roller's axis.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from symkin.derivation.wheels import plane_angle
from symkin.description.schema import Robot, WheelType

__all__ = ["WheelLayout", "Layout", "robot_layout", "SUPPORT_RADIUS"]

SUPPORT_RADIUS = 0.02  # m, frictionless ball supports
MIN_SUPPORT_ARM = 0.05  # m, a support's least distance from the centre


@dataclass(frozen=True)
class WheelLayout:
    name: str
    type: WheelType
    position: tuple[float, float]  # contact point (steering axis of a steered wheel), m
    radius: float  # m
    psi: float  # plane angle with misalignment, steering angle 0, rad
    gamma: float  # roller angle, rad (0 unless Swedish)
    driven: bool
    steer_limit: float | None  # rad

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
            psi=_value(plane_angle(w) + w.delta, values),
            gamma=_value(w.gamma, values),
            driven=w.driven,
            steer_limit=None if w.steer_limit is None else _value(w.steer_limit, values),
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
