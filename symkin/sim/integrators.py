r"""Integration of :math:`\dot q = f(q, u)` with the generated model, vectorised over a batch.

``commands(t)`` returns the inputs :math:`u` at time :math:`t`, shape (..., N); every
integrator holds them over a step (zero-order hold at :math:`t_k`, as a controller does), so
the integrators differ only in how they integrate, not in what they are fed. Integrators:

* ``euler``: explicit Euler (ode1, the paper's), :math:`q \mathrel{+}= \Delta t\, f(q, u(t_k))`;
* ``rk4``: classical Runge-Kutta;
* ``exact``: the exact SE(2) update for inputs held over the step (zero-order hold at
  :math:`t_k`): the body twist :math:`\xi = J^{\#} u` is constant, so the robot moves on an
  arc.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from types import ModuleType

import numpy as np

from symkin.timegrid import MAX_STEPS, step_count

__all__ = ["INTEGRATORS", "MAX_STEPS", "step_count", "poses_over_time", "pose_blocks",
           "last_pose", "integrate", "integrate_final", "arc_step"]

INTEGRATORS = ("euler", "rk4", "exact")


def arc_step(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """Pose after moving with the constant body twist for dt (SE(2) exponential), (..., 3)."""
    dx, dy = _arc(pose[..., 2], twist[..., 0], twist[..., 1], twist[..., 2] * dt, dt)
    return np.stack([pose[..., 0] + dx, pose[..., 1] + dy, pose[..., 2] + twist[..., 2] * dt],
                    axis=-1)


def poses_over_time(module: ModuleType, q0: np.ndarray,
                    commands: Callable[[float], np.ndarray], dt: float, steps: int,
                    integrator: str, params: dict | None) -> Iterator[np.ndarray]:
    """The poses (..., 3) at t = 0, dt, ..., steps dt, one at a time (``pose_blocks``'s)."""
    for block in pose_blocks(module, q0, commands, dt, steps, integrator, params):
        yield from block


def pose_blocks(module: ModuleType, q0: np.ndarray, commands: Callable[[float], np.ndarray],
                dt: float, steps: int, integrator: str, params: dict | None,
                last_only: bool = False) -> Iterator[np.ndarray]:
    r"""The poses at t = 0, dt, ..., steps dt in blocks (count, ..., 3) of consecutive steps:
    first the start (1, ..., 3), then blocks of at most ``_BLOCK`` steps (``last_only``: of
    each block its last pose only, (1, ..., 3), the same numbers).

    The global model is :math:`\dot q = R(\theta)\,\xi` with the body twist
    :math:`\xi` = ``fk_local(u)`` independent of the pose, and every integrator here turns the
    heading by exactly :math:`\Delta t\,\omega` per step
    (rk4's stages too, the inputs being held). So the twists of ``_BLOCK`` steps come from
    one ``fk_local`` call (their commands from one ``commands`` call on the block's times,
    when ``commands`` takes an array of times), the headings are a cumulative sum, and the
    positions the cumulative sum of each integrator's rotated increment."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    q0 = np.asarray(q0, dtype=float)
    u0 = np.asarray(commands(0.0), dtype=float)
    q = q0 + 0.0 * module.fk_global(q0, u0, params)  # the batch shape of poses, commands, params
    yield q[None]
    batch = q.shape[:-1]
    block = max(1, min(_BLOCK, _ELEMENTS // max(1, int(np.prod(batch)))))
    for first in range(0, steps, block):
        count = min(block, steps - first)
        times = (first + np.arange(count)) * dt
        u = _block_commands(commands, times, u0.shape)
        # the twists (count, ..., 3): the block's axis first, the batch's after it
        u = u.reshape((count,) + (1,) * max(0, len(batch) - (u.ndim - 2)) + u.shape[1:])
        xi = np.broadcast_to(np.asarray(module.fk_local(u, params), dtype=float),
                             (count,) + batch + (3,))
        poses = _block(q, xi, dt, integrator, last_only)
        yield poses
        q = poses[-1].copy()  # not a view: the block is freed before the next one
        del poses, xi, u


_BLOCK = 256  # steps per fk_local call at most ...
_ELEMENTS = 2**16  # ... and at most this many poses per block (1.5 MB per pose array)


def _block_commands(commands: Callable, times: np.ndarray, shape: tuple[int, ...]
                    ) -> np.ndarray:
    """The commands (count, ...) at ``times``: one call with the array where ``commands``
    takes one (its result has the block's axis first, or is the same at every time), else
    one call per time."""
    try:
        u = np.asarray(commands(times), dtype=float)
    except (TypeError, ValueError):  # a callable of one time only
        u = None
    if u is not None and u.shape == (times.size,) + shape:
        return u
    if u is not None and u.shape == shape and times.size > 1:
        second = np.asarray(commands(float(times[-1])), dtype=float)
        if np.array_equal(second, u):  # constant: the same inputs at every time
            return np.broadcast_to(u, (times.size,) + shape)
    return np.stack([np.asarray(commands(float(t)), dtype=float) for t in times])


def _block(q: np.ndarray, xi: np.ndarray, dt: float, integrator: str,
           last_only: bool = False) -> np.ndarray:
    """The poses (count, ..., 3) after each of ``count`` steps from ``q`` (..., 3) with the
    body twists ``xi`` (count, ..., 3) held over each step of ``dt`` s; ``last_only``: the
    last of them, (1, ..., 3) (the poses of every step are not assembled)."""
    vx, vy, omega = xi[..., 0], xi[..., 1], xi[..., 2]
    turn = dt * omega
    # headings at the steps' starts: theta_0, theta_0 + dt w_0, ... (sequential sums)
    theta = np.cumsum(np.concatenate([q[None, ..., 2], turn]), axis=0)
    start, end = theta[:-1], theta[1:]
    if integrator == "euler":
        dx, dy = _rotated(start, vx, vy, dt)
    elif integrator == "rk4":  # k2 = k3 at the mid-step heading, k4 at the step's end
        mid = start + 0.5 * turn
        k1, k2, k4 = (_rotated(h, vx, vy, 1.0) for h in (start, mid, end))
        dx = dt / 6 * (k1[0] + 4 * k2[0] + k4[0])
        dy = dt / 6 * (k1[1] + 4 * k2[1] + k4[1])
    else:
        dx, dy = _arc(start, vx, vy, turn, dt)
    x = np.cumsum(np.concatenate([q[None, ..., 0], dx]), axis=0)[1:]
    y = np.cumsum(np.concatenate([q[None, ..., 1], dy]), axis=0)[1:]
    if last_only:
        return np.stack([x[-1], y[-1], end[-1]], axis=-1)[None]
    return np.stack([x, y, end], axis=-1)


def _rotated(theta, vx, vy, dt):
    """dt R(theta) (vx, vy): the world-frame displacement of a body velocity."""
    c, s = np.cos(theta), np.sin(theta)
    return dt * (c * vx - s * vy), dt * (s * vx + c * vy)


def _arc(theta, vx, vy, phi, dt):
    """The exact SE(2) displacement (world frame) of the body twist held for dt: an arc."""
    small = np.abs(phi) < 1e-9
    safe = np.where(small, 1.0, phi)
    # sin(phi)/phi and (1 - cos(phi))/phi, with their series where phi -> 0
    a = np.where(small, 1.0 - phi**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, phi / 2.0, (1.0 - np.cos(safe)) / safe)
    return _rotated(theta, a * vx - b * vy, b * vx + a * vy, dt)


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
    return last_pose(pose_blocks(module, q0, commands, dt, step_count(dt, duration),
                                 integrator, params, last_only=True))


def last_pose(blocks: Iterator[np.ndarray]) -> np.ndarray:
    """The last pose (..., 3) of ``pose_blocks``, holding no block while the next is made."""
    for block in blocks:
        last = block[-1].copy()
        del block
    return last
