r"""Reference trajectories of the paper's Section 5.2, with their derivatives, and the
open-loop wheel commands the global IK gives along them.

Circle: radius :math:`R`, centre :math:`(0, R)`, one revolution in :math:`[0, T]`: it starts
at the origin heading +x. Gerono lemniscate, the paper's form
:math:`x = a \sin(w t + \varphi)`,
:math:`y = b \sin(w t + \varphi) \cos(w t + \varphi) = \tfrac{b}{2} \sin(2 (w t + \varphi))`,
:math:`w = 2\pi / T`, shifted by its value at :math:`t = 0` so that it starts at the origin.
The paper introduces the phase :math:`\varphi` "to ensure a well-defined initial motion
direction" (its value was lost). symkin's default :math:`\varphi = \pi/4`
(``LEMNISCATE_PHASE``) starts at the top of the right lobe, where the tangent is +x
(:math:`y' = b w \cos 2\varphi = 0`, :math:`x' = a w \cos\varphi > 0`): every reference
starts at :math:`q_0 = (0, 0, 0)`, as the primitives do, so a robot that starts at rest at
:math:`q_0` is on the reference and faces its direction of motion. (:math:`\varphi = 0`
starts at the crossing point heading :math:`\operatorname{atan2}(b, a)`, 33.7° for
:math:`a = 3` m, :math:`b = 2` m.) The phase moves only the starting point: the path, and with
it the curvature a car must steer, is the same.

Heading: along the tangent (non-holonomic robots must), or held at 0 (an option for holonomic
robots), or offset from the tangent by the crab angle of a robot whose achievable body twists
are a plane :math:`n \cdot \xi = 0` other than the ideal :math:`v_y = 0`
(``Trajectory.crabbing``): a misaligned axle under the contact model moves at an angle
:math:`\beta` to its x axis, so its heading must be :math:`\theta = \psi - \beta`
(:math:`\psi` the tangent angle) for the reference twist to be achievable. ``crab_angle``
gives the quasi-static :math:`\beta`, the root nearest 0 of
:math:`n_x s \cos\beta + n_y s \sin\beta + n_\omega \dot\psi = 0` at the path's speed
:math:`s` and turn rate :math:`\dot\psi`: constant along a circle, where the reference twist
is then exactly achievable. (The exact heading ODE :math:`\dot\theta = \omega(\theta)` is
unstable forward for the Table 6 robot, see docs/guide/simulation.md.)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Trajectory", "Planes", "circle", "lemniscate", "TRAJECTORIES",
           "LEMNISCATE_PHASE", "crab_angle", "plane_crab", "plane_crab_rate"]

LEMNISCATE_PHASE = math.pi / 4  # rad: the lemniscate starts heading +x (see the docstring)


@runtime_checkable
class Planes(Protocol):
    """Achievable twist planes that a steering chooses from (``sim.crab.SteeredPlanes``)."""

    def angle(self, speed, turn, speed_dot, turn_dot, what: str
              ) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class Trajectory:
    r"""A reference path over [0, ``duration``] s with its parameters (m, rad), whether
    the heading follows the tangent, and ``crab``: None, or the unit normal
    :math:`n = (n_x, n_y, n_\omega)` of the plane :math:`n \cdot (v_x, v_y, \omega) = 0` of the
    robot's achievable body twists, whose crab angle then offsets the tangent heading
    (``crabbing``)."""

    name: str
    duration: float  # s
    parameters: dict[str, float]
    tangent_heading: bool
    # keyword-only: subclasses (calibration.plan.PlanTrajectory) add positional fields
    crab: tuple[float, float, float] | Planes | None = dataclasses.field(default=None,
                                                                         kw_only=True)

    def position(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                   np.ndarray, np.ndarray]:
        """x, y and their first and second time derivatives at times t (m, m/s, m/s^2)."""
        raise NotImplementedError

    def third_derivative(self, t) -> tuple[np.ndarray, np.ndarray]:
        """The third time derivatives of x and y at times t (m/s^3), for the crab angle's
        rate."""
        raise NotImplementedError

    def crabbing(self, normal: np.ndarray | Planes | None) -> Trajectory:
        r"""This reference with its tangent heading offset by the crab angle of the twist plane
        :math:`n \cdot \xi = 0` (``normal`` (3,)), or of the planes a steering chooses from
        (``Planes``: sim.crab); None: the tangent heading itself."""
        crab = normal if normal is None or isinstance(normal, Planes) else \
            tuple(float(v) for v in normal)
        return dataclasses.replace(self, crab=crab)

    def state(self, t) -> tuple[np.ndarray, np.ndarray]:
        r"""Reference pose :math:`q(t)` and velocity :math:`\dot q(t)`, each (..., 3). With
        ``crab``, the heading is :math:`\psi - \beta` and its rate
        :math:`\dot\psi - \dot\beta` (``crab_angle``)."""
        t = np.asarray(t, dtype=float)
        x, y, dx, dy, ddx, ddy = self.position(t)
        if self.tangent_heading:
            theta = np.unwrap(np.arctan2(dy, dx)) if t.ndim else np.arctan2(dy, dx)
            dtheta = (dx * ddy - dy * ddx) / (dx**2 + dy**2)
            if self.crab is not None:
                beta, dbeta = self._crab_angle(dx, dy, ddx, ddy, *self.third_derivative(t))
                theta, dtheta = theta - beta, dtheta - dbeta
        else:
            theta, dtheta = np.zeros_like(x), np.zeros_like(x)
        return np.stack([x, y, theta], -1), np.stack([dx, dy, dtheta], -1)

    def _crab_angle(self, dx, dy, ddx, ddy, dddx, dddy) -> tuple[np.ndarray, np.ndarray]:
        """beta (rad) and beta_dot (rad/s) from the path's derivatives."""
        s2 = dx**2 + dy**2
        speed = np.sqrt(s2)
        cross = dx * ddy - dy * ddx
        turn = cross / s2  # psi_dot
        speed_dot = (dx * ddx + dy * ddy) / speed
        turn_dot = (dx * dddy - dy * dddx) / s2 - 2 * cross * (dx * ddx + dy * ddy) / s2**2
        if isinstance(self.crab, tuple):
            return crab_angle(self.crab, speed, turn, speed_dot, turn_dot, self.name)
        return self.crab.angle(speed, turn, speed_dot, turn_dot, self.name)

    def initial_twist(self) -> np.ndarray:
        r"""The body twist :math:`(v_x, v_y, \omega)` (m/s, m/s, rad/s; body frame) at
        :math:`t = 0`: what a run that starts on the reference moves with."""
        q0, qdot0 = self.state(0.0)
        c, s = math.cos(q0[2]), math.sin(q0[2])
        return np.array([c * qdot0[0] + s * qdot0[1], -s * qdot0[0] + c * qdot0[1], qdot0[2]])


@dataclass(frozen=True)
class _Circle(Trajectory):
    def position(self, t):
        R, w = self.parameters["radius"], 2 * np.pi / self.duration
        s, c = np.sin(w * t), np.cos(w * t)
        return (R * s, R * (1 - c), R * w * c, R * w * s, -R * w**2 * s, R * w**2 * c)

    def third_derivative(self, t):
        R, w = self.parameters["radius"], 2 * np.pi / self.duration
        return -R * w**3 * np.cos(w * t), -R * w**3 * np.sin(w * t)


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

    def third_derivative(self, t):
        a, b, phi = (self.parameters[k] for k in ("a", "b", "phase"))
        w = 2 * np.pi / self.duration
        arg = w * t + phi
        return -a * w**3 * np.cos(arg), -4 * b * w**3 * np.cos(2 * arg)


def crab_angle(normal, speed, turn, speed_dot=0.0, turn_dot=0.0, what: str = "the path"
               ) -> tuple[np.ndarray, np.ndarray]:
    r"""The quasi-static crab angle :math:`\beta` (rad) of a robot whose achievable body
    twists satisfy :math:`n \cdot (v_x, v_y, \omega) = 0` (``normal`` (3,)), moving at
    ``speed`` :math:`s > 0` (m/s) along a path turning at ``turn`` :math:`= \dot\psi` (rad/s):
    the root nearest 0 of :math:`n_x s \cos\beta + n_y s \sin\beta + n_\omega \dot\psi = 0`,
    so that the body velocity :math:`(v_x, v_y) = s (\cos\beta, \sin\beta)` with
    :math:`\omega = \dot\psi` is achievable; and :math:`\dot\beta` (rad/s) from
    ``speed_dot`` (m/s²) and ``turn_dot`` (rad/s²) by implicit differentiation. Arrays
    broadcast. Refused (ValueError) where no :math:`\beta` exists (a turn too tight for the
    speed)."""
    normal = np.array([float(v) for v in normal])
    beta = plane_crab(normal, speed, turn)
    if np.any(np.isnan(beta)):
        raise ValueError(f"{what} turns too tightly for its speed: no heading makes the "
                         "robot's velocity achievable (n . xi = 0)")
    return beta, plane_crab_rate(normal, beta, speed, speed_dot, turn_dot)


def plane_crab(normal: np.ndarray, speed, turn) -> np.ndarray:
    r"""The root :math:`\beta` nearest 0 of
    :math:`n_x s \cos\beta + n_y s \sin\beta + n_\omega \dot\psi = 0` (rad; NaN where there
    is none); ``normal`` (..., 3) broadcasts with ``speed`` and ``turn``."""
    normal = np.asarray(normal, dtype=float)
    nx, ny, nw = normal[..., 0], normal[..., 1], normal[..., 2]
    speed = np.asarray(speed, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        cosine = -nw * np.asarray(turn, dtype=float) / (np.hypot(nx, ny) * speed)
    phi, gap = np.arctan2(ny, nx), np.arccos(np.clip(cosine, -1.0, 1.0))
    roots = [np.angle(np.exp(1j * (phi + sign * gap))) for sign in (1.0, -1.0)]
    beta = np.where(np.abs(roots[0]) <= np.abs(roots[1]), roots[0], roots[1])
    return np.where(np.abs(cosine) <= 1.0, beta, np.nan)


def plane_crab_rate(normal: np.ndarray, beta, speed, speed_dot, turn_dot) -> np.ndarray:
    r""":math:`\dot\beta` (rad/s) keeping :math:`n \cdot \xi(\beta) = 0` as the speed and the
    turn change (the plane held): :math:`F(\beta, s, \dot\psi) = 0`, so
    :math:`\dot\beta = -(F_s \dot s + F_{\dot\psi} \ddot\psi) / F_\beta`."""
    normal = np.asarray(normal, dtype=float)
    nx, ny, nw = normal[..., 0], normal[..., 1], normal[..., 2]
    f_beta = speed * (-nx * np.sin(beta) + ny * np.cos(beta))
    f_speed = nx * np.cos(beta) + ny * np.sin(beta)
    return -(f_speed * speed_dot + nw * turn_dot) / f_beta


def circle(radius: float = 1.0, duration: float = 10.0, tangent_heading: bool = True
           ) -> Trajectory:
    """Circle of ``radius`` m about (0, radius), once round in ``duration`` s."""
    return _Circle("circle", duration, {"radius": radius}, tangent_heading)


def lemniscate(a: float = 3.0, b: float = 2.0, phase: float = LEMNISCATE_PHASE,
               duration: float = 40.0, tangent_heading: bool = True) -> Trajectory:
    """Gerono lemniscate of half-width ``a`` m and height ``b`` m (y spans ±b/2), phase
    ``phase`` rad, once round in ``duration`` s, starting at the origin."""
    return _Lemniscate("lemniscate", duration, {"a": a, "b": b, "phase": phase},
                       tangent_heading)


TRAJECTORIES = {"circle": circle, "lemniscate": lemniscate}
