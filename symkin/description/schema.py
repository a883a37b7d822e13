"""The validated, symbolic form of a robot description.

All geometry is exact SymPy expressions over the declared parameter symbols. Conventions are
those of Siegwart et al. (Introduction to Autonomous Mobile Robots, ch. 3): a wheel sits at
polar position (l, alpha) in the body frame, beta is the wheel-plane angle relative to the line
from the body origin to the wheel, gamma the roller angle of a Swedish wheel. The body frame has
x forward, y left, angles counter-clockwise (REP-103).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import sympy as sp

__all__ = ["WheelType", "ForwardRule", "Parameter", "Wheel", "Robot", "TYPESETTABLE"]

# the characters a text field (title, summary, descriptions) may contain: those pdflatex
# typesets with [T1]{fontenc} and [utf8]{inputenc} (printable ASCII, Latin-1, a few
# typographic marks); the loader also refuses what would end a string or comment in generated
# code, and the LaTeX target prints each as written
TYPESETTABLE: frozenset[str] = frozenset(
    [chr(c) for c in range(0x20, 0x7F)] + [chr(c) for c in range(0xA0, 0x100)]
    + list("\u2013\u2014\u2018\u2019\u201c\u201d\u2026")
)


class WheelType(StrEnum):
    FIXED = "fixed"
    STEERED = "steered"
    CASTOR = "castor"
    SWEDISH = "swedish"


class ForwardRule(StrEnum):
    """How the forward kinematics resolves more wheel equations than admissible motions.

    ``least-squares``: eta = argmin |J Sigma eta - u|  (exact inverse when J Sigma is square).
    ``mean``: one admissible motion (delta_m = 1) whose coordinate is estimated from the
    unweighted sum of the driven wheels' equations; for the Ackermann bicycle this is the
    paper's eq. (60), x_dot_m = (v_L + v_R) / 2.
    """

    LEAST_SQUARES = "least-squares"
    MEAN = "mean"


@dataclass(frozen=True)
class Parameter:
    """A named model parameter. ``value`` is the exact nominal value in SI units."""

    name: str
    symbol: sp.Symbol
    value: sp.Expr
    unit: str
    latex: str
    description: str
    misalignment_of: str | None = None  # wheel name, for the automatic delta parameters
    written: str | int | float | None = None  # the value as the description wrote it


@dataclass(frozen=True)
class Wheel:
    """One wheel. Lengths in m, angles in rad, all expressions over parameter symbols."""

    name: str
    type: WheelType
    label: str  # LaTeX subscript used for this wheel's speed, misalignment and angles
    x: sp.Expr
    y: sp.Expr
    alpha: sp.Expr
    l: sp.Expr  # noqa: E741 - the literature's name for the wheel's distance from the origin
    beta: sp.Expr  # nominal mounting angle (steering angle 0)
    radius: sp.Expr
    gamma: sp.Expr  # roller angle (0 unless Swedish)
    offset: sp.Expr  # castor offset d (0 unless castor)
    driven: bool
    delta: sp.Symbol  # mounting misalignment parameter: beta -> beta + delta
    steer: sp.Symbol | None  # steering-angle input of a steered wheel
    steer_limit: sp.Expr | None  # |steer| <= steer_limit, rad (None: unlimited)
    position_form: str  # "polar" or "cartesian": how the description gave the position
    physics: dict[str, sp.Expr] = field(default_factory=dict)


@dataclass(frozen=True)
class Robot:
    """A validated robot description: parameters and wheels in their declared order."""

    name: str
    title: str
    summary: str
    reference: str
    source: str  # file path, or "preset <name>"
    parameters: tuple[Parameter, ...]
    wheels: tuple[Wheel, ...]
    forward: ForwardRule
    physics: dict[str, sp.Expr] = field(default_factory=dict)
    calibration: dict[str, sp.Expr] = field(default_factory=dict)

    @property
    def driven(self) -> tuple[Wheel, ...]:
        return tuple(w for w in self.wheels if w.driven)

    @property
    def steered(self) -> tuple[Wheel, ...]:
        return tuple(w for w in self.wheels if w.type is WheelType.STEERED)

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(p.symbol for p in self.parameters)

    @property
    def misalignments(self) -> tuple[sp.Symbol, ...]:
        return tuple(w.delta for w in self.wheels)

    def nominal(self, misaligned: bool = False) -> dict[sp.Symbol, sp.Expr]:
        """Parameter symbol -> nominal value (misalignments at 0 unless ``misaligned``)."""
        values = {p.symbol: p.value for p in self.parameters}
        if not misaligned:
            values.update({d: sp.Integer(0) for d in self.misalignments})
        return values

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)
