"""The crab heading of a robot with steering inputs under the contact inverse.

At the steering sigma its achievable body twists are the plane n(sigma) . xi = 0 of the
range of K(sigma) (K = J#, of rank 2: derivation.steered_inverse; n its left null vector).
On a path at speed s turning at psi_dot, the heading theta = psi - beta makes the reference
twist xi(beta) = (s cos beta, s sin beta, psi_dot) achievable iff n(sigma) . xi(beta) = 0 for
some steering within the limits: a family of (beta, sigma). ``SteeredPlanes.angle`` takes the
least |beta| over a grid of steerings across the limits (``GRID``; the normals computed once),
so that the reference twist is exactly achievable at a grid steering; where beta changes sign
between neighbouring steerings (by less than ``_CROSSING``) a steering between them achieves
the tangent twist, and beta is 0 (exact Ackermann's case). beta_dot is the chosen plane's (the
steering held; 0 where beta is 0: it stays 0 as the turn changes). A robot without steering
inputs has one plane (``sim.study.twist_normal``, ``sim.trajectories.crab_angle``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from symkin.sim.trajectories import plane_crab, plane_crab_rate

__all__ = ["SteeredPlanes", "steered_planes", "GRID"]

GRID = {1: 181, 2: 41}  # steerings per input of the grid (one input: 1/3 deg at +-30 deg)
_CROSSING = 0.01  # rad: a sign change of beta between neighbours smaller than this is a zero


@dataclass(frozen=True, eq=False)
class SteeredPlanes:
    """The twist planes of a steered robot at a grid of steerings: ``normals`` (k, 3) unit
    normals, the grid's points in row-major order, ``shape`` its points per input."""

    normals: np.ndarray
    shape: tuple[int, ...]

    def angle(self, speed, turn, speed_dot=0.0, turn_dot=0.0, what: str = "the path"
              ) -> tuple[np.ndarray, np.ndarray]:
        """The crab angle beta (rad) of least |beta| and beta_dot (rad/s) at each sample;
        arrays broadcast. Refused (ValueError) where no steering within the limits makes
        the velocity achievable."""
        speed, turn, speed_dot, turn_dot = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (speed, turn, speed_dot, turn_dot)))
        shape = speed.shape
        s, w = speed.ravel(), turn.ravel()
        beta = plane_crab(self.normals[:, None, :], s[None, :], w[None, :])  # (k, T)
        size = np.where(np.isnan(beta), np.inf, np.abs(beta))
        if np.any(np.all(np.isinf(size), axis=0)):
            raise ValueError(f"{what} turns too tightly for its speed: no steering within "
                             "the limits makes the robot's velocity achievable")
        best = np.argmin(size, axis=0)  # (T,)
        chosen = beta[best, np.arange(len(s))]
        rate = plane_crab_rate(self.normals[best], chosen, s, speed_dot.ravel(),
                               turn_dot.ravel())
        zero = self._crosses(beta)
        chosen, rate = np.where(zero, 0.0, chosen), np.where(zero, 0.0, rate)
        return chosen.reshape(shape), rate.reshape(shape)

    def _crosses(self, beta: np.ndarray) -> np.ndarray:
        """(T,) whether beta (k, T) changes sign between neighbouring grid steerings."""
        grid = beta.reshape(*self.shape, -1)
        out = np.zeros(beta.shape[1], dtype=bool)
        for axis in range(len(self.shape)):
            a = np.moveaxis(grid, axis, 0)
            low, high = a[:-1], a[1:]
            with np.errstate(invalid="ignore"):
                crossing = (low * high <= 0) & (np.abs(high - low) < _CROSSING)
            out |= crossing.reshape(-1, beta.shape[1]).any(axis=0)
        return out


def steered_planes(module: ModuleType, params: Mapping[str, float] | None,
                   limits: Mapping[str, float | None]) -> SteeredPlanes:
    """The planes of a steered robot's generated NumPy ``module`` at ``params``: n(sigma) the
    left null vector of ``jacobian_fk`` (K) at each steering; ``limits`` (the module's
    STEER_LIMITS) bound the inputs (an unlimited one within +-pi/2, as its IK)."""
    bounds = [math.pi / 2 if b is None else float(b) for b in limits.values()]
    points = GRID.get(len(bounds), 11)
    axes = [np.linspace(-b, b, points) for b in bounds]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], -1)
    with warnings.catch_warnings():  # the grid's ends are the limits themselves
        warnings.simplefilter("ignore")
        k = np.asarray(module.jacobian_fk(params=params, steering=grid), dtype=float)
    return SteeredPlanes(np.linalg.svd(k)[0][..., :, 2], (points,) * len(bounds))
