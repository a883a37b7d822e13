"""Whether a calibration's result is believable, and the likely cause when it is not: a
wrong ``--counts-per-rev`` (the radii come out scaled by the ratio of the true to the given
counts), angles in degrees read as radians, wheels in the wrong order or turning the wrong
way (a radius that is not positive), or a calibrated model that fits the log worse than the
nominal one. Each finding is one line; ``calibrate`` prints them as warnings."""

from __future__ import annotations

import math

from symkin.calibration.fit import Calibration

__all__ = ["implausible", "FAR"]

FAR = 0.2  # an estimate this far (relative) from nominal is no manufacturing tolerance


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


def implausible(cal: Calibration, counts_per_rev: float | None = None) -> list[str]:
    """One line per finding (empty: nothing looks wrong)."""
    out = []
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
    before, after = cal.before.path_error(cal.reference), cal.after.path_error(cal.reference)
    if after[0] > before[0] * 1.05:
        out.append(f"the calibrated model dead-reckons the log worse than the nominal one (RMS "
                   f"{before[0]:.4g} -> {after[0]:.4g} m): the log may not identify what was "
                   "estimated (a shorter --params list, a longer --window)")
    return out
