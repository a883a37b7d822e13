"""Integration of q_dot = f(q, u) with the generated model, vectorised over a batch.

``commands(t)`` returns the inputs u at time t, shape (..., N); every integrator holds them
over a step (zero-order hold at t_k, as a controller does), so the integrators differ only in
how they integrate, not in what they are fed. Integrators:

* ``euler``: explicit Euler (ode1, the paper's), q += dt f(q, u(t_k));
* ``rk4``: classical Runge-Kutta;
* ``exact``: the exact SE(2) update for inputs held over the step (zero-order hold at t_k):
  the body twist xi = J# u is constant, so the robot moves on an arc.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from types import ModuleType

import numpy as np

from symkin.timegrid import MAX_STEPS, step_count

__all__ = ["INTEGRATORS", "MAX_STEPS", "step_count", "poses_over_time", "integrate",
           "integrate_final", "arc_step"]

INTEGRATORS = ("euler", "rk4", "exact")


def arc_step(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """Pose after moving with the constant body twist for dt (SE(2) exponential), (..., 3)."""
    x, y, theta = pose[..., 0], pose[..., 1], pose[..., 2]
    vx, vy, omega = twist[..., 0], twist[..., 1], twist[..., 2]
    phi = omega * dt
    small = np.abs(phi) < 1e-9
    safe = np.where(small, 1.0, phi)
    # sin(phi)/phi and (1 - cos(phi))/phi, with their series where phi -> 0
    a = np.where(small, 1.0 - phi**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, phi / 2.0, (1.0 - np.cos(safe)) / safe)
    dx_body = (a * vx - b * vy) * dt
    dy_body = (b * vx + a * vy) * dt
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([x + c * dx_body - s * dy_body, y + s * dx_body + c * dy_body,
                     theta + phi], axis=-1)


def poses_over_time(module: ModuleType, q0: np.ndarray,
                    commands: Callable[[float], np.ndarray], dt: float, steps: int,
                    integrator: str, params: dict | None) -> Iterator[np.ndarray]:
    """The poses (..., 3) at t = 0, dt, ..., steps dt, one at a time."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")

    def f(pose: np.ndarray, t: float) -> np.ndarray:
        return module.fk_global(pose, commands(t), params)

    q0 = np.asarray(q0, dtype=float)
    q = q0 + 0.0 * f(q0, 0.0)  # the batch shape of poses, commands and parameters
    yield q
    for k in range(steps):
        t = k * dt
        if integrator == "euler":
            q = q + dt * f(q, t)
        elif integrator == "rk4":
            u = commands(t)
            k1 = module.fk_global(q, u, params)
            k2 = module.fk_global(q + dt / 2 * k1, u, params)
            k3 = module.fk_global(q + dt / 2 * k2, u, params)
            k4 = module.fk_global(q + dt * k3, u, params)
            q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            q = arc_step(q, module.fk_local(commands(t), params), dt)
        yield q


def integrate(module: ModuleType, q0: np.ndarray, commands: Callable[[float], np.ndarray],
              dt: float, duration: float, integrator: str = "euler",
              params: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Times (steps + 1,) and poses (steps + 1, ..., 3) from q0 (..., 3) over ``duration`` s."""
    steps = step_count(dt, duration)
    times = np.arange(steps + 1) * dt
    poses = poses_over_time(module, q0, commands, dt, steps, integrator, params)
    return times, np.stack(list(poses))


def integrate_final(module: ModuleType, q0: np.ndarray,
                    commands: Callable[[float], np.ndarray], dt: float, duration: float,
                    integrator: str = "euler", params: dict | None = None) -> np.ndarray:
    """The pose (..., 3) after ``duration`` s, as ``integrate`` computes it, without keeping
    the poses of the other steps (memory of a few batches, whatever the number of steps)."""
    steps = step_count(dt, duration)
    poses = poses_over_time(module, q0, commands, dt, steps, integrator, params)
    (final,) = deque(poses, maxlen=1)
    return final
