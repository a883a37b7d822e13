"""Encoder counts as they come off a robot: counters that wrap at a power of two, and values
no encoder gives.

* ``unwrap_counts``: a ``bits``-wide counter (``--counter-bits``) unwrapped, as NumPy's
  ``unwrap`` does for angles with the counter's period 2**bits.
* ``check_wheel_angles``: refuses, in one line naming the file, the wheel and the sample,
  a wheel angle beyond ``MAX_ANGLE`` (no robot turns a wheel 10^9 revolutions in a log) and a
  jump in one sample that is far larger than every other step of that wheel: a counter
  wrapping (said with its likely width when the counts per revolution are known), a position
  normalised to +-pi (a jump of one revolution), or a glitch. A silent result from any of
  them would be a wrong calibration.
"""

from __future__ import annotations

import math

import numpy as np

from symkin.errors import SymkinError

__all__ = ["unwrap_counts", "check_wheel_angles", "MAX_ANGLE", "JUMP_FACTOR", "MAX_BITS"]

MAX_ANGLE = 2 * math.pi * 1e9  # rad: a billion revolutions
JUMP_FACTOR = 50.0  # a step this many times the wheel's 90th-percentile step is a jump
MAX_BITS = 64


def unwrap_counts(counts: np.ndarray, bits: int) -> np.ndarray:
    """(N, n) cumulative counts from (N, n) readings of a ``bits``-wide counter that wraps
    (signed or unsigned: only the steps matter); each step is taken as the one within half a
    period."""
    period = float(2**bits)
    return np.unwrap(np.asarray(counts, dtype=float), period=period, axis=0)


def _width(step_counts: float) -> str:
    """", a 16-bit counter wrapping" when ``step_counts`` is within 1 % of a power of two."""
    size = abs(step_counts)
    if size < 2**7:
        return ""
    bits = round(math.log2(size))
    if abs(size - 2**bits) <= 0.01 * 2**bits:
        return f" ({size:.0f} counts, about 2^{bits}: a {bits}-bit counter wrapping; give " \
            f"--counter-bits {bits})"
    return ""


def check_wheel_angles(source: str, time: np.ndarray, angles: np.ndarray,
                       names: tuple[str, ...], counts_per_rev: float | None = None) -> None:
    """Refuse implausible wheel angles (rad, (N, n)): see the module docstring."""
    for j, name in enumerate(names):
        column = angles[:, j]
        big = np.abs(column) > MAX_ANGLE
        if big.any():
            k = int(np.argmax(big))
            raise SymkinError(f"{source}: wheel sample {k + 1}: {name} is {column[k]:.6g} rad, "
                              f"{abs(column[k]) / (2 * math.pi):.3g} revolutions: not a wheel "
                              "angle (a unit or scale error?)")
        steps = np.abs(np.diff(column))
        if steps.size < 4:
            continue
        # the steps of most samples (a wrap every tenth sample would be a wheel at 10 turns
        # a second at 100 Hz: wraps are rarer than that)
        typical = max(float(np.percentile(steps, 90)), 1e-12)
        k = int(np.argmax(steps))
        largest = float(steps[k])
        # a revolution's jump against steps 10 times smaller: an angle normalised to +-pi
        if abs(largest - 2 * math.pi) <= 0.05 * 2 * math.pi and \
                largest > 10 * max(float(np.median(steps)), 1e-12):
            raise SymkinError(
                f"{source}: wheel sample {k + 2} ({time[k + 1]:.6g} s): {name} jumps by "
                f"{column[k + 1] - column[k]:+.6g} rad, about one revolution, in one sample: "
                "positions that wrap at +-pi (normalised angles); record the joints' "
                "cumulative positions, or their velocities")
        if not (largest > 2 * math.pi and largest > JUMP_FACTOR * typical):
            continue
        why = "" if counts_per_rev is None else _width(largest * counts_per_rev / (2 * math.pi))
        raise SymkinError(
            f"{source}: wheel sample {k + 2} ({time[k + 1]:.6g} s): {name} jumps by "
            f"{column[k + 1] - column[k]:+.6g} rad ({largest / (2 * math.pi):.4g} revolutions) "
            f"in one sample, {largest / typical:.3g} times its 90th-percentile step"
            + (why or ": a counter wrapping (give --counter-bits N) or a glitch"))
