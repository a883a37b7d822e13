"""Reference trajectories of the paper's Section 5.2, with their derivatives, and the open-loop
wheel commands the global IK gives along them.

Circle: radius R, centre (0, R), one revolution in [0, T]: it starts at the origin heading +x.
Gerono lemniscate: x = a sin(w t + phi) - a sin(phi), y = (b/2) sin(2 (w t + phi)) - (b/2)
sin(2 phi), w = 2 pi / T: shifted so that it starts at the origin; the phase phi picks the
starting point on the figure eight and with it the initial direction (phi = 0: the crossing
point, heading along (a, b)). Heading: along the tangent (non-holonomic robots must), or held
at 0 (an option for holonomic robots).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Trajectory", "circle", "lemniscate", "TRAJECTORIES"]


@dataclass(frozen=True)
class Trajectory:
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
    return _Circle("circle", duration, {"radius": radius}, tangent_heading)


def lemniscate(a: float = 3.0, b: float = 2.0, phase: float = 0.0, duration: float = 40.0,
               tangent_heading: bool = True) -> Trajectory:
    return _Lemniscate("lemniscate", duration, {"a": a, "b": b, "phase": phase},
                       tangent_heading)


TRAJECTORIES = {"circle": circle, "lemniscate": lemniscate}
