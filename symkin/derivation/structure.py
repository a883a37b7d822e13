"""Structural class of a wheeled robot (Campion, Bastin, d'Andrea-Novel 1996).

delta_m = 3 - rank C1(beta_s) is the degree of mobility, delta_s = rank C1s(beta_s) the degree
of steerability, taken at steering angles that admit motion: steered wheels beyond what the
fixed wheels leave free must be coordinated, so delta_s <= 2 - rank C1f.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import sympy as sp

from symkin.derivation import numeric
from symkin.derivation.evaluate import numeric_rows

__all__ = ["StructuralClass", "classify", "numeric_rank", "generic_values"]

CAMPION_TYPES = {(3, 0), (2, 0), (2, 1), (1, 1), (1, 2)}


@dataclass(frozen=True)
class StructuralClass:
    r"""The degrees of mobility :math:`\delta_m` and steerability :math:`\delta_s`, and what
    follows from them."""

    mobility: int
    steerability: int
    fixed_rank: int  # rank C1f
    steered_rank: int  # generic rank of C1s with independent steering

    @property
    def campion_type(self) -> tuple[int, int]:
        return (self.mobility, self.steerability)

    @property
    def is_campion(self) -> bool:
        return self.campion_type in CAMPION_TYPES

    @property
    def holonomic(self) -> bool:
        r"""Omnidirectional: every body twist is admissible (:math:`\delta_m = 3`)."""
        return self.mobility == 3

    def describe(self, latex: bool = False) -> str:
        """The class in words: ``type (2,0): delta_m = 2, delta_s = 0, non-holonomic``; with
        ``latex``, the type and the degrees in math mode."""
        kind = "holonomic (omnidirectional)" if self.holonomic else "non-holonomic"
        campion = "" if self.is_campion else ", not one of Campion's five types"
        m, s = self.mobility, self.steerability
        if latex:
            return f"type $({m},{s})$: $\\delta_m = {m}$, $\\delta_s = {s}$, {kind}{campion}"
        return f"type ({m},{s}): delta_m = {m}, delta_s = {s}, {kind}{campion}"

    def describe_latex(self) -> str:
        """``describe()`` as LaTeX text."""
        return self.describe(latex=True)


def generic_values(symbols: list[sp.Symbol], nominal: dict, seed: int = 7) -> dict:
    """Nominal parameter values plus reproducible random steering angles (generic position)."""
    rng = random.Random(seed)
    values = {k: float(v) for k, v in nominal.items()}
    for s in symbols:
        values[s] = rng.uniform(-1.2, 1.2)
    return values


def numeric_rank(rows: sp.Matrix, values: dict) -> int:
    if rows.shape[0] == 0:
        return 0
    m = numeric_rows(rows, values)
    if not numeric.isfinite(m):  # the description's domain checks make this unreachable
        raise ValueError("constraint rows are not finite at the nominal parameter values")
    return numeric.rank(m, tol=1e-9)


def classify(c1_fixed: sp.Matrix, c1_steered: sp.Matrix, values: dict) -> StructuralClass:
    """Classify from the fixed and steered sliding rows, at generic ``values``."""
    rf = numeric_rank(c1_fixed, values)
    rs = numeric_rank(c1_steered, values)
    steer = max(0, min(rs, 2 - rf))
    return StructuralClass(
        mobility=3 - rf - steer, steerability=steer, fixed_rank=rf, steered_rank=rs
    )
