"""What every wheel kind has: its type name, the fields of its ``[[wheels]]`` table, the checks
of its values, and its constraint rows (Siegwart et al., ch. 3).

With the wheel at (x, y) = l (cos alpha, sin alpha) and its axle at the absolute angle
psi = alpha + beta (+ steering angle) (+ misalignment delta), the table of framework.md reads

    rolling (standard):  [ sin psi, -cos psi, -(x cos psi + y sin psi)] . xi = r phi_dot
    sliding (standard):  [ cos psi,  sin psi,   x sin psi - y cos psi ] . xi = 0
    rolling (Swedish):   [ sin phi, -cos phi, -(x cos phi + y sin phi)] . xi = r phi_dot cos gamma,
                         phi = psi + gamma

since l cos(beta) = x cos psi + y sin psi and l sin(beta) = x sin psi - y cos psi. Working in
(x, y, psi) avoids atan2/sqrt in the rows: for the mecanum wheels alpha cancels exactly.
Misalignment enters as psi0 + delta, expanded with exact sin/cos of the nominal angle.

This package sits below the description: a wheel here is anything with the fields of
``symkin.description.schema.Wheel`` (``WheelGeometry``), and a wheel's table is read through
``WheelTable``, which the description's loader provides.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar, Protocol

import sympy as sp

from symkin.constants import compact_constant, fold_constants
from symkin.errors import SymkinError

__all__ = ["WheelType", "WheelBody", "WheelKind", "WheelTable", "WheelGeometry", "Steering",
           "axle_angle", "sin_cos"]


class WheelType(StrEnum):
    FIXED = "fixed"
    STEERED = "steered"
    CASTOR = "castor"
    SWEDISH = "swedish"


class WheelBody(StrEnum):
    """What a physical model (the MJCF target, the engine, the readback of ``check``) builds
    for a wheel; the targets interpret it."""

    DISC = "disc"  # a hub on a spin hinge, its rim on the ground
    ROLLERS = "rollers"  # a hub on a spin hinge, passive rollers round it on the ground
    BALL = "ball"  # a frictionless ball of the chassis: no joint, no mass of its own


class WheelGeometry(Protocol):
    """The fields of a wheel the rows read (``symkin.description.schema.Wheel``): lengths in
    m, angles in rad, expressions over the parameter symbols."""

    name: str
    type: WheelType
    x: sp.Expr
    y: sp.Expr
    alpha: sp.Expr
    beta: sp.Expr
    gamma: sp.Expr
    offset: sp.Expr
    delta: sp.Symbol

    @property
    def steering(self) -> sp.Expr | None: ...


class WheelTable(Protocol):
    """One ``[[wheels]]`` table as a kind reads it; each problem is raised as the one-line
    error ``<file>: wheels[i] (<name>).<key>: <message>``."""

    name: str  # the wheel's name

    def has(self, key: str) -> bool:
        """Whether the table gives ``key``."""

    def expression(self, key: str) -> sp.Expr:
        """The required field ``key``: an expression over the declared parameters."""

    def number(self, key: str) -> sp.Expr:
        """The field ``key``: a constant expression (no parameter)."""

    def steering_expression(self, key: str) -> sp.Expr:
        """The field ``key``: an expression over the parameters and declared steering
        inputs."""

    def inputs(self) -> tuple[sp.Symbol, ...]:
        """The declared steering inputs ([steering.<name>])."""

    def new_name(self, key: str, default: str) -> str:
        """The name the field ``key`` gives (``default`` if absent): an identifier no
        parameter, wheel or input uses, now taken."""

    def fail(self, key: str, message: str) -> SymkinError:
        """The error for field ``key``."""


@dataclass(frozen=True)
class Steering:
    """How a wheel's plane turns: its own input (with its limit, rad; None: unlimited), or a
    coupling, an expression of declared inputs; all None for a wheel that does not steer."""

    steer: sp.Symbol | None = None
    limit: sp.Expr | None = None
    coupling: sp.Expr | None = None


def axle_angle(wheel: WheelGeometry) -> sp.Expr:
    r"""Nominal absolute angle :math:`\psi_0 = \alpha + \beta` of the axle (steering 0,
    :math:`\delta = 0`), rad."""
    return wheel.alpha + wheel.beta


def sin_cos(angle0: sp.Expr, shift: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(sin, cos) of angle0 + shift, with the trigonometry of angle0 evaluated exactly."""
    s0, c0 = compact_constant(sp.sin(angle0)), compact_constant(sp.cos(angle0))
    if shift == 0:
        return s0, c0
    return s0 * sp.cos(shift) + c0 * sp.sin(shift), c0 * sp.cos(shift) - s0 * sp.sin(shift)


class WheelKind:
    """A wheel type: the defaults are a standard wheel on a fixed axle (no roller, no offset,
    no steering); each kind overrides what it has.

    The class attributes are what the layers above read instead of the type: the kinematics
    (``steers``, ``slides``, ``constrains``, ``has_rollers``, ``fixed_axle``) decide the
    derivation, the document and the ROS 2 controller; ``body`` the physical model."""

    type: ClassVar[WheelType]
    steers: ClassVar[bool] = False  # its plane turns (its own input or a coupling)
    slides: ClassVar[bool] = True  # it has a sliding constraint (no side slip)
    constrains: ClassVar[bool] = True  # it constrains the motion at all (a castor does not)
    # rollers at the angle gamma (a required field) to its plane let it slip along them
    has_rollers: ClassVar[bool] = False
    # why it may not be driven (None: it may)
    not_driven: ClassVar[str | None] = None
    body: ClassVar[WheelBody] = WheelBody.DISC  # what a physical model builds for it

    @property
    def fixed_axle(self) -> bool:
        """A standard wheel whose plane never turns: its sliding row fixes an axle line."""
        return self.slides and not self.steers

    # ---- the description's fields, in the order the loader reads them ----

    def roller_angle(self, table: WheelTable) -> sp.Expr:
        r""":math:`\gamma` (rad): the roller angle of a wheel with rollers (required), 0 for the
        others."""
        if self.has_rollers:
            return table.expression("gamma")
        if table.has("gamma"):
            raise table.fail("gamma", "only Swedish wheels have a roller angle")
        return sp.Integer(0)

    def offset(self, table: WheelTable) -> sp.Expr:
        """:math:`d` (m): a castor's offset, 0 for the others."""
        if table.has("offset"):
            raise table.fail("offset", "only castor wheels have an offset")
        return sp.Integer(0)

    def steering(self, table: WheelTable) -> Steering:
        """The steering of a steered wheel; the others refuse its fields."""
        for key in ("steer_input", "steer_limit", "steer_angle"):
            if table.has(key):
                raise table.fail(key, "only steered wheels have a steering input")
        return Steering()

    def steer_joint(self, table: WheelTable, joint: str | None) -> None:
        """A steering joint belongs to a steered wheel only."""
        if joint is not None and not self.steers:
            raise table.fail("steer_joint", "only steered wheels have a steering joint")

    # ---- the domain: checks of the kind's own values at given parameter values ----

    def own_values(self, wheel: WheelGeometry) -> tuple[tuple[str, sp.Expr, str], ...]:
        """(field, its expression, "angle" or "length") of the kind's own fields."""
        return ()

    def value_problem(self, key: str, value: float) -> str | None:
        """What is wrong with a value of one of ``own_values`` beyond its quantity's bounds."""
        return None

    # ---- the constraint rows ----

    def shift(self, wheel: WheelGeometry, misaligned: bool, steer: sp.Expr | None) -> sp.Expr:
        r"""The turn of the axle from its nominal angle: the misalignment :math:`\delta` (if
        ``misaligned``), plus the steering angle of a steered wheel."""
        return wheel.delta if misaligned else sp.Integer(0)

    def rolling_row(self, wheel: WheelGeometry, misaligned: bool = True,
                    steer: sp.Expr | None = None) -> sp.Matrix:
        r"""Row :math:`a` with :math:`a\,\xi = r\dot\varphi` (the wheel's tangential speed,
        m/s), shape (1, 3).

        ``steer`` overrides the steering symbol of a steered wheel (e.g. 0 for its nominal
        frame)."""
        angle0 = axle_angle(wheel) + wheel.gamma
        s, c = sin_cos(angle0, self.shift(wheel, misaligned, steer))
        a, b = self.rolling_direction(wheel, s, -c)
        # -(x cos phi + y sin phi) / cos gamma, written over a and b so CSE shares them
        return sp.Matrix([[a, b, wheel.x * b - wheel.y * a]]).applyfunc(fold_constants)

    def rolling_direction(self, wheel: WheelGeometry, a: sp.Expr, b: sp.Expr
                          ) -> tuple[sp.Expr, sp.Expr]:
        r"""The rolling row's first two entries from :math:`(\sin\phi, -\cos\phi)`, where
        :math:`\phi = \psi + \gamma`."""
        return a, b

    def sliding_row(self, wheel: WheelGeometry, misaligned: bool = True,
                    steer: sp.Expr | None = None) -> sp.Matrix:
        r"""Row :math:`b` with :math:`b\,\xi = 0` (no side slip), shape (1, 3)."""
        if not self.slides:
            raise ValueError(f"wheel {wheel.name} ({wheel.type.value}) has no sliding "
                             "constraint")
        s, c = sin_cos(axle_angle(wheel), self.shift(wheel, misaligned, steer))
        return sp.Matrix([[c, s, wheel.x * s - wheel.y * c]]).applyfunc(fold_constants)
