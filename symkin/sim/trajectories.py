"""Reference trajectories of the paper's Section 5.2, with their derivatives, and the open-loop
wheel commands the global IK gives along them.

Circle: radius R, centre (0, R), one revolution in [0, T]: it starts at the origin heading +x.
Gerono lemniscate, the paper's form x = a sin(w t + phi), y = b sin(w t + phi) cos(w t + phi)
= (b/2) sin(2 (w t + phi)), w = 2 pi / T, shifted by its value at t = 0 so that it starts at
the origin. The paper introduces the phase phi "to ensure a well-defined initial motion
direction" (its value was lost). symkin's default phi = pi/4 (``LEMNISCATE_PHASE``) starts at
the top of the right lobe, where the tangent is +x (y' = b w cos(2 phi) = 0, x' = a w cos(phi)
> 0): every reference starts at q0 = (0, 0, 0), as the primitives do, so a robot that starts
at rest at q0 is on the reference and faces its direction of motion. (phi = 0 starts at the
crossing point heading atan2(b, a), 33.7 deg for a = 3 m, b = 2 m.) The phase moves only the
starting point: the path, and with it the curvature a car must steer, is the same.

Heading: along the tangent (non-holonomic robots must), or held at 0 (an option for holonomic
robots).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Trajectory", "circle", "lemniscate", "TRAJECTORIES", "LEMNISCATE_PHASE"]

LEMNISCATE_PHASE = math.pi / 4  # rad: the lemniscate starts heading +x (see the docstring)


@dataclass(frozen=True)
class Trajectory:
    """A reference path over [0, ``duration``] s with its parameters (m, rad) and whether
    the heading follows the tangent."""

    name: str
    duration: float  # s
    parameters: dict[str, float]
    tangent_heading: bool

    def position(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                   np.ndarray, np.ndarray]:
        """x, y and their first and second time derivatives at times t (m, m/s, m/s^2)."""
        raise NotImplementedError

    def state(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Reference pose q(t) and velocity q_dot(t), each (..., 3)."""
        t = np.asarray(t, dtype=float)
        x, y, dx, dy, ddx, ddy = self.position(t)
        if self.tangent_heading:
            theta = np.unwrap(np.arctan2(dy, dx)) if t.ndim else np.arctan2(dy, dx)
            dtheta = (dx * ddy - dy * ddx) / (dx**2 + dy**2)
        else:
            theta, dtheta = np.zeros_like(x), np.zeros_like(x)
        return np.stack([x, y, theta], -1), np.stack([dx, dy, dtheta], -1)

    def initial_twist(self) -> np.ndarray:
        """The body twist (vx, vy, omega) (m/s, m/s, rad/s; body frame) at t = 0: what a
        run that starts on the reference moves with."""
        q0, qdot0 = self.state(0.0)
        c, s = math.cos(q0[2]), math.sin(q0[2])
        return np.array([c * qdot0[0] + s * qdot0[1], -s * qdot0[0] + c * qdot0[1], qdot0[2]])


@dataclass(frozen=True)
class _Circle(Trajectory):
    def position(self, t):
        R, w = self.parameters["radius"], 2 * np.pi / self.duration
        s, c = np.sin(w * t), np.cos(w * t)
        return (R * s, R * (1 - c), R * w * c, R * w * s, -R * w**2 * s, R * w**2 * c)


@dataclass(frozen=True)
class _Lemniscate(Trajectory):
    def position(self, t):
        a, b, phi = (self.parameters[k] for k in ("a", "b", "phase"))
        w = 2 * np.pi / self.duration
        arg = w * t + phi
        x = a * np.sin(arg) - a * np.sin(phi)
        y = b / 2 * np.sin(2 * arg) - b / 2 * np.sin(2 * phi)
        return (x, y, a * w * np.cos(arg), b * w * np.cos(2 * arg),
                -a * w**2 * np.sin(arg), -2 * b * w**2 * np.sin(2 * arg))


def circle(radius: float = 1.0, duration: float = 10.0, tangent_heading: bool = True
           ) -> Trajectory:
    """Circle of ``radius`` m about (0, radius), once round in ``duration`` s."""
    return _Circle("circle", duration, {"radius": radius}, tangent_heading)


def lemniscate(a: float = 3.0, b: float = 2.0, phase: float = LEMNISCATE_PHASE,
               duration: float = 40.0, tangent_heading: bool = True) -> Trajectory:
    """Gerono lemniscate of half-width ``a`` m and height ``b`` m (y spans +-b/2), phase
    ``phase`` rad, once round in ``duration`` s, starting at the origin."""
    return _Lemniscate("lemniscate", duration, {"a": a, "b": b, "phase": phase},
                       tangent_heading)


TRAJECTORIES = {"circle": circle, "lemniscate": lemniscate}
