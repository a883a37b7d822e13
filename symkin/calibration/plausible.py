"""Whether a calibration's result is believable, and the likely cause when it is not: a
wrong ``--counts-per-rev`` (the radii come out scaled by the ratio of the true to the given
counts), angles in degrees read as radians, wheels in the wrong order or turning the wrong
way (a radius that is not positive), a length or tracked body beyond any tolerance (the wheel
order, the angles' units, the streams' clocks), or a calibrated model that fits the log worse
than the nominal one; and whether its standard errors mean what they say: not from a handful of
windows, not from residuals far below any sensor's noise (a noise-free log), not from a log
sampled more coarsely than its windows, not from speeds held between updates. Each finding
is one line; ``calibrate`` prints them as warnings."""

from __future__ import annotations

import math

import numpy as np

from symkin.calibration.fit import Calibration
from symkin.calibration.log import Log
from symkin.calibration.unknowns import LIKELY_CAUSES, far_from_nominal

__all__ = ["implausible", "FAR"]

FAR = 0.2  # an estimate this far (relative) from nominal is no manufacturing tolerance
MIN_WINDOWS = 20  # fewer windows carry standard errors that mean little
NOISE_FLOOR = (1e-5, 1e-5)  # m, rad per window: below any motion capture's noise
COARSE = 0.25  # a sample interval beyond this fraction of the window is too coarse
HELD = 0.3  # more than this fraction of moving samples repeating: speeds held, not sampled


def _near(ratio: float, target: float, within: float = 0.05) -> bool:
    return abs(ratio / target - 1) <= within


def _scale_cause(ratio: float, counts_per_rev: float | None) -> str:
    """The likely cause of radii scaled by ``ratio`` (estimate / nominal)."""
    for k in range(1, 7):
        for q, word in ((2.0**k, "fewer"), (2.0**-k, "more")):
            if _near(ratio, q):
                if counts_per_rev is not None:
                    true = counts_per_rev / q
                    return (f"a ratio near {q:g}, as a log of {true:.0f} counts per revolution "
                            f"read with --counts-per-rev {counts_per_rev:g} gives (the "
                            f"encoder has {word} counts than given)")
                return (f"a ratio near {q:g}: are the wheel angles scaled (encoder counts per "
                        "revolution, a gear ratio)?")
    if _near(ratio, math.pi / 180) or _near(ratio, 180 / math.pi):
        return "a ratio near 180/pi: are the wheel angles in degrees, not radians?"
    return "check the wheel angles' units and scale"


def _uncertainty(cal: Calibration, log: Log | None) -> list[str]:
    out = []
    if cal.run is not None:  # the whole run's standard errors: its keyframes carry them
        if cal.run.keyframes < MIN_WINDOWS:
            out.append(f"the standard errors come from {cal.run.keyframes} keyframes of the "
                       f"whole-run fit (at least {MIN_WINDOWS} carry them): record longer")
    elif cal.windows < MIN_WINDOWS:
        out.append(f"the standard errors come from {cal.windows} windows of {cal.window:g} s "
                   f"(at least {MIN_WINDOWS} carry them): record longer, or give a shorter "
                   "--window")
    if cal.sigma[0] < NOISE_FLOOR[0] and cal.sigma[1] < NOISE_FLOOR[1]:
        out.append(f"the residuals are {cal.sigma[0] * 1e6:.3g} um and "
                   f"{math.degrees(cal.sigma[1]) * 3600:.3g} arcsec per window, below any "
                   "sensor's noise (a noise-free or simulated log?): the standard errors are "
                   "not a measurement's")
    if log is not None and log.wheels.kind == "speed":
        held = _held_fraction(log.wheels.values)
        if held > HELD:
            out.append(f"the wheel speeds repeat the previous sample in {held:.0%} of the "
                       "samples while the robot moves: speeds held between updates (a "
                       "slower controller loop, or a log resampled by holding); the fit "
                       "takes each sample as fresh, so its standard errors are too small: "
                       "log the encoder angles, or at the controller's own rate")
    if log is not None:
        for what, time in (("wheel", log.wheels.time), ("pose", log.pose.time)):
            step = float(np.median(np.diff(time)))
            if step > COARSE * cal.window:
                out.append(f"the {what} samples are {step:.3g} s apart under windows of "
                           f"{cal.window:g} s: each window sees {cal.window / step:.2g} "
                           "samples; give a --window of several sample intervals")
    return out


def _held_fraction(speeds: np.ndarray) -> float:
    """The fraction of samples (N, n) in which every wheel moving (|v| above 1 % of the
    log's largest) repeats its previous value exactly."""
    top = float(np.max(np.abs(speeds))) if speeds.size else 0.0
    if top == 0.0 or speeds.shape[0] < 2:
        return 0.0
    moving = np.all(np.abs(speeds[1:]) > 0.01 * top, axis=1)
    if not moving.any():
        return 0.0
    same = np.all(speeds[1:] == speeds[:-1], axis=1)
    return float(np.mean(same[moving]))


def implausible(cal: Calibration, counts_per_rev: float | None = None,
                log: Log | None = None) -> list[str]:
    """One line per finding (empty: nothing looks wrong); ``log``: the log ``cal`` came from
    (for its sampling)."""
    out = _uncertainty(cal, log)
    radii = [u for u in cal.unknowns if u.kind == "radius" and u.nominal > 0]
    bad = [u for u in radii if not cal.estimate[u.name] > 0]
    if bad:
        out.append(f"{', '.join(cal.keys.get(u.name, u.name) for u in bad)} came out "
                   "zero or negative: are the wheel columns in the robot's wheel order, and "
                   "do their angles grow when the robot drives forward?")
    elif radii:
        ratios = [cal.estimate[u.name] / u.nominal for u in radii]
        ratio = sum(ratios) / len(ratios)
        if abs(ratio - 1) > FAR:
            names = ", ".join(cal.keys.get(u.name, u.name) for u in radii)
            out.append(f"the radii came out {ratio:.3g} x nominal ({names}): "
                       f"{_scale_cause(ratio, counts_per_rev)}")
    # radii scaled alike have their own cause above
    scaled = bool(radii) and not bad and abs(sum(cal.estimate[u.name] / u.nominal
                                                for u in radii) / len(radii) - 1) > FAR
    far = far_from_nominal([u for u in cal.unknowns if not (scaled and u.kind == "radius")],
                           cal.estimate, cal.keys)
    if far and not bad:
        out.append(f"{', '.join(far)}: far beyond any tolerance: {LIKELY_CAUSES}")
    before, after = cal.before.path_error(cal.reference), cal.after.path_error(cal.reference)
    if after[0] > before[0] * 1.05:
        out.append(f"the calibrated model dead-reckons the log worse than the nominal one (RMS "
                   f"{before[0]:.4g} -> {after[0]:.4g} m): the log may not identify what was "
                   "estimated (a shorter --params list, a longer --window)")
    return out
