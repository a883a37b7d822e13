"""Seeded random samples and the high-precision reference values of every function.

Samples: parameters with lengths within +-20 % of nominal, misalignments within +-10 deg and
the contact model's lateral weight within x0.5..x2 of nominal;
poses in [-2, 2] m x [-pi, pi]; twists and wheel speeds in [-1, 1]; steering angles in
[-0.6, 0.6] rad (within 90 % of a steering limit). Parameter samples lie in the description's
domain (description.domain). The reference is the SymPy model evaluated with 30 significant
digits (mpmath).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import LATERAL_WEIGHT
from symkin.errors import SymkinError
from symkin.printing.spec import FunctionSpec

__all__ = ["Sample", "draw_samples", "reference_output", "relative_error", "call_args",
           "call_numpy"]

MISALIGNMENT_SPREAD = math.radians(10.0)
LENGTH_SPREAD = 0.20


@dataclass(frozen=True)
class Sample:
    params: dict[str, float]
    arrays: dict[str, np.ndarray]  # argument name -> vector


def _draw_parameters(robot, rng: np.random.Generator) -> dict[str, float]:
    """Parameters around the defaults (the nominal values, calibrated ones where the
    description's [calibration] gives them), redrawn until they lie in the description's
    domain (every wheel with a valid geometry: see description.domain)."""
    from symkin.description.domain import domain_problems

    defaults = robot.defaults()
    for _ in range(100):
        params = {}
        for p in robot.parameters:
            nominal = float(defaults[p.symbol])
            if p.misalignment_of is not None:
                params[p.name] = nominal + rng.uniform(-MISALIGNMENT_SPREAD, MISALIGNMENT_SPREAD)
            elif p.name == LATERAL_WEIGHT:  # the contact model's: any positive ratio
                params[p.name] = nominal * rng.uniform(0.5, 2.0)
            elif p.unit == "m":
                params[p.name] = nominal * rng.uniform(1 - LENGTH_SPREAD, 1 + LENGTH_SPREAD)
            else:
                params[p.name] = nominal
        if not domain_problems(robot, {p.symbol: params[p.name] for p in robot.parameters}):
            return params
    raise SymkinError(f"{robot.source}: no parameter sample within ±20 % of the nominal "
                      "lengths and ±10 deg of misalignment gives a valid geometry")


def draw_samples(model: KinematicModel, n: int, seed: int) -> list[Sample]:
    """``n`` seeded samples inside the model's domain; steering angles stay within 90 % of a
    wheel's steering limit."""
    rng = np.random.default_rng(seed)
    # the wheels' angular rates from a stream of their own: the other draws stay as they were
    rates_rng = np.random.default_rng([seed, 1])
    robot = model.robot
    n_speeds = len(model.speeds)
    steer_bound = np.array([min(0.6, 0.9 * float(limit)) if limit is not None else 0.6
                            for limit in robot.steer_limits.values()])
    samples = []
    for _ in range(n):
        params = _draw_parameters(robot, rng)
        steering = rng.uniform(-1.0, 1.0, len(steer_bound)) * steer_bound
        arrays = {
            "twist": rng.uniform(-1, 1, 3),
            "pose": np.r_[rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi)],
            "pose_dot": rng.uniform(-1, 1, 3),
            "u": np.r_[rng.uniform(-1, 1, n_speeds), steering],
            "steering": steering,
            "rates": rates_rng.uniform(-30, 30, n_speeds),  # rad/s, encoder rates
        }
        samples.append(Sample(params, arrays))
    return samples


def call_args(spec: FunctionSpec, sample: Sample) -> list[np.ndarray]:
    """The argument arrays of ``spec`` at ``sample``, in the spec's (and C's) order."""
    return [sample.arrays[a.name] for a in spec.arguments]


def call_numpy(fn, spec: FunctionSpec, args: list, params: dict | None):
    """Call a generated NumPy function with its arguments by name (steering is keyword-only
    after ``params`` in the NumPy signature)."""
    return fn(**{a.name: v for a, v in zip(spec.arguments, args)}, params=params)


def reference_output(model: KinematicModel, spec: FunctionSpec, sample: Sample,
                     digits: int = 30) -> np.ndarray:
    """The exact model quantity of ``spec`` at ``sample``, to ``digits`` digits, as float64
    (shape of the function's output)."""
    values: dict[sp.Symbol, object] = {}
    for p in model.robot.parameters:
        values[p.symbol] = sp.Float(repr(sample.params[p.name]), digits)
    for arg in spec.arguments:
        for sym, v in zip(arg.components, sample.arrays[arg.name]):
            values[sym] = sp.Float(repr(float(v)), digits)
    # the matrix functions of steered robots read the steering angles from `steering`
    matrix = spec.reference.evaluate(values, digits)
    out = np.array(matrix.tolist(), dtype=float)
    return out.reshape(spec.output.shape)


def relative_error(value: np.ndarray, reference: np.ndarray) -> float:
    """Norm-wise relative error max|value - reference| / max(max|reference|, 1e-300)."""
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    if value.shape != reference.shape or not np.all(np.isfinite(value)):
        return math.inf  # a NaN must fail a comparison, never pass it
    scale = max(float(np.max(np.abs(reference))), 1e-300)
    return float(np.max(np.abs(value - reference))) / scale
