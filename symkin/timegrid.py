"""The time grid of a run, t_k = k dt for k = 0, ..., K: shared by the kinematic integrators
(``symkin.sim``) and the physics engine (``symkin.physics``), which import neither each
other nor anything above them."""

from __future__ import annotations

import math

__all__ = ["MAX_STEPS", "step_count"]

MAX_STEPS = 10_000_000


def step_count(dt: float, duration: float) -> int:
    """The number of steps of ``duration`` s with ``dt`` s (a whole number, at most MAX_STEPS)."""
    if not (math.isfinite(dt) and math.isfinite(duration) and dt > 0 and duration > 0):
        raise ValueError(f"dt and duration must be finite and positive, got {dt}, {duration}")
    steps = int(round(duration / dt))
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * duration:
        raise ValueError(f"the duration {duration} s is not a whole number of steps of {dt} s")
    if steps > MAX_STEPS:
        raise ValueError(f"{steps} steps is more than {MAX_STEPS}")
    return steps
