"""The odometry drift a calibration's uncertainty predicts: the calibrated model driven
straight ahead at the estimates, its twist's error from the unknowns' covariance.

At the inputs that drive the nominal model straight at 1 m/s (its ``ik_local`` of (1, 0, 0)),
the twist error per metre travelled is G dz (G = d twist / dz, dz the unknowns' error), of
covariance C = G S G^T. After D metres the heading is off by D w and the position by
(D vx, D vy + D^2 w / 2) (the heading error bends the path), so the 1-sigma position error is
sqrt(D^2 C_xx + D^2 C_yy + D^3 C_yw + D^4 C_ww / 4): linear in D while the radii's common
scale dominates, quadratic once their ratio (the heading) does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symkin.calibration.odometry import Odometry

__all__ = ["Drift", "straight_drift", "DISTANCES"]

DISTANCES = (10.0, 100.0)  # m: the straight runs the report predicts the drift of


@dataclass(frozen=True)
class Drift:
    """1-sigma drift of the calibrated odometry on a straight run: heading error per metre
    (rad/m) and the position error (m) after each of ``DISTANCES`` metres."""

    heading: float
    position: dict[float, float]


def straight_drift(odo: Odometry, values: dict[str, float], covariance: np.ndarray,
                   names: list[str]) -> Drift | None:
    """The drift predicted from ``covariance`` (n, n) of the unknowns ``names`` (the time
    offset and the tracked body among them are left out: they move the reference, not the
    odometry); None when the model has no straight motion or nothing was estimated."""
    keep = [k for k, n in enumerate(names) if n in odo.model_unknowns]
    if not keep:
        return None
    module = odo.module
    params = np.array([float(odo.defaults[n]) for n in module.PARAM_NAMES])
    u = np.array(module.functions("SX")["ik_local"](np.array([1.0, 0.0, 0.0]), params)).ravel()
    if not np.all(np.isfinite(u)):
        return None
    _, G = odo.twist_jacobian(values, u)
    S = covariance[np.ix_(keep, keep)]
    C = G @ S @ G.T
    position = {}
    for D in DISTANCES:
        var = D**2 * (C[0, 0] + C[1, 1]) + D**3 * C[1, 2] + D**4 * C[2, 2] / 4
        position[D] = math.sqrt(max(var, 0.0))
    return Drift(math.sqrt(max(C[2, 2], 0.0)), position)
