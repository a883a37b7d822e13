"""A calibration log: the driven wheels' measurements, the steering angles and the reference
poses, each stream with its own timestamps (a CSV shares one ``t`` column; a bag has a clock
per topic).

Every reader (``csv_log``, ``bag_log``) returns a ``Log`` whose arrays are validated here:
finite, times strictly increasing, enough samples. The wheels are either angles (rad: encoder
positions, ticks converted with counts per revolution) or tangential speeds (m/s, the model's
``v_<wheel>`` inputs, computed by the robot with its nominal radius); ``travel`` turns either
into cumulative wheel travel at the nominal radius (m), which is what the fit interpolates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symkin.errors import SymkinError

__all__ = ["WheelStream", "SteeringStream", "PoseStream", "Log", "MIN_SAMPLES",
           "first_not_increasing"]

MIN_SAMPLES = 10  # fewer samples in a stream identify nothing


@dataclass(frozen=True)
class WheelStream:
    """The driven wheels, in ``robot.driven`` order.

    ``time`` (N,) s; ``values`` (N, n_driven): wheel angles in rad when ``kind`` is "angle",
    tangential wheel speeds in m/s when ``kind`` is "speed"; ``names`` the columns or joints
    they were read from (for messages)."""

    time: np.ndarray
    values: np.ndarray
    kind: str  # "angle" | "speed"
    names: tuple[str, ...]


@dataclass(frozen=True)
class SteeringStream:
    """The steering inputs, in ``robot.steer_inputs`` order: ``time`` (N,) s, ``values``
    (N, n_steer) rad (counter-clockwise, the model's convention)."""

    time: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]


@dataclass(frozen=True)
class PoseStream:
    """Reference poses in the world frame: ``time`` (M,) s, ``pose`` (M, 3) = x [m], y [m],
    theta [rad], theta unwrapped (continuous)."""

    time: np.ndarray
    pose: np.ndarray


@dataclass(frozen=True)
class Log:
    """A validated log; ``source`` is the file's path (every message names it)."""

    source: str
    wheels: WheelStream
    pose: PoseStream
    steering: SteeringStream | None = None

    def __post_init__(self) -> None:
        _check_stream(self.source, "wheel", self.wheels.time, self.wheels.values,
                      self.wheels.names)
        _check_stream(self.source, "pose", self.pose.time, self.pose.pose, ("x", "y", "theta"))
        if self.steering is not None:
            _check_stream(self.source, "steering", self.steering.time, self.steering.values,
                          self.steering.names)
        if self.wheels.kind not in ("angle", "speed"):
            raise ValueError(f"wheel kind {self.wheels.kind!r}")
        start = max(self.wheels.time[0], self.pose.time[0])
        end = min(self.wheels.time[-1], self.pose.time[-1])
        if end <= start:
            raise SymkinError(f"{self.source}: the wheel and pose streams do not overlap in time "
                              f"(wheels {_span(self.wheels.time)}, poses {_span(self.pose.time)})")

    @property
    def duration(self) -> float:
        """Seconds during which both wheels and poses were recorded."""
        return float(min(self.wheels.time[-1], self.pose.time[-1])
                     - max(self.wheels.time[0], self.pose.time[0]))

    def travel(self, radii: np.ndarray) -> np.ndarray:
        """(N, n_driven) cumulative wheel travel in m at the nominal ``radii`` (n_driven,) m:
        angle x radius, or the trapezoidal integral of the speeds (0 at the first sample)."""
        w = self.wheels
        if w.kind == "angle":
            return (w.values - w.values[0]) * np.asarray(radii, dtype=float)
        steps = 0.5 * (w.values[1:] + w.values[:-1]) * np.diff(w.time)[:, None]
        return np.vstack([np.zeros((1, w.values.shape[1])), np.cumsum(steps, axis=0)])


def first_not_increasing(time: np.ndarray) -> int | None:
    """The first k with time[k + 1] <= time[k] (None: strictly increasing)."""
    steps = np.diff(time) <= 0
    return int(np.argmax(steps)) if steps.any() else None


def _span(time: np.ndarray) -> str:
    return f"{time[0]:.6g} s to {time[-1]:.6g} s"


def _check_stream(source: str, what: str, time: np.ndarray, values: np.ndarray,
                  names: tuple[str, ...]) -> None:
    """Finite values, strictly increasing times, at least MIN_SAMPLES rows: else one line
    naming the stream, the column and the first bad row (1-based sample index)."""
    if time.ndim != 1 or values.ndim != 2 or values.shape[0] != time.shape[0]:
        raise ValueError(f"{what} stream shapes {time.shape} and {values.shape}")
    if time.shape[0] < MIN_SAMPLES:
        raise SymkinError(f"{source}: the {what} stream has {time.shape[0]} samples, at least "
                          f"{MIN_SAMPLES} are needed")
    bad = ~np.isfinite(time)
    if bad.any():
        raise SymkinError(f"{source}: {what} sample {int(np.argmax(bad)) + 1}: time is not a "
                          "finite number")
    for j, name in enumerate(names):
        bad = ~np.isfinite(values[:, j])
        if bad.any():
            k = int(np.argmax(bad))
            raise SymkinError(f"{source}: {what} sample {k + 1}: {name} is {values[k, j]!r}, "
                              "not a finite number")
    k = first_not_increasing(time)
    if k is not None:
        raise SymkinError(f"{source}: {what} sample {k + 2}: time {time[k + 1]!r} s does not "
                          f"increase (previous {time[k]!r} s): timestamps must be strictly "
                          "increasing")
    if what == "pose":
        jumps = np.abs(np.diff(values[:, 2])) > math.pi
        if jumps.any():
            k = int(np.argmax(jumps))
            raise SymkinError(f"{source}: pose sample {k + 2}: theta jumps by more than pi "
                              "from the previous sample: unwrap theta (the readers do) or "
                              "record faster")
