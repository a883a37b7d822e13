r"""The validated, symbolic form of a robot description.

All geometry is exact SymPy expressions over the declared parameter symbols. Conventions are
those of Siegwart et al. (Introduction to Autonomous Mobile Robots, ch. 3): a wheel sits at
polar position :math:`(l, \alpha)` in the body frame, :math:`\beta` is the angle from the line
(body origin to wheel centre) to the wheel's axle (docs/guide/conventions.md), :math:`\gamma`
the roller angle of a Swedish wheel. The body frame has x forward, y left, angles
counter-clockwise (REP-103).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import sympy as sp

from symkin.wheels import WheelKind, WheelType, kind_of

__all__ = ["WheelType", "ForwardRule", "InverseRule", "Parameter", "Wheel", "Robot",
           "SteeringInput", "TYPESETTABLE", "LATERAL_WEIGHT"]

# the parameter that weighs the sliding rows of the contact model (robot.forward = "contact")
LATERAL_WEIGHT = "lateral_weight"

# the characters a text field (title, summary, descriptions) may contain: those pdflatex
# typesets with [T1]{fontenc} and [utf8]{inputenc} (printable ASCII, Latin-1, a few
# typographic marks); the loader also refuses what would end a string or comment in generated
# code, and the LaTeX target prints each as written
TYPESETTABLE: frozenset[str] = frozenset(
    [chr(c) for c in range(0x20, 0x7F)] + [chr(c) for c in range(0xA0, 0x100)]
    + list("\u2013\u2014\u2018\u2019\u201c\u201d\u2026")
)


class SwedishContact(StrEnum):
    """How the physics simulation models a Swedish wheel's contact (``[physics]
    swedish_contact``): ``rollers``, passive rollers round the hub (the roller count decides a
    geometric speed loss); ``ideal``, one contact per wheel with friction along the roller
    axis only (no roller geometry; what Gazebo's mecanum demo does)."""

    ROLLERS = "rollers"
    IDEAL = "ideal"


class ForwardRule(StrEnum):
    r"""How the forward kinematics resolves more wheel equations than admissible motions.

    * ``least-squares``: :math:`\eta = \arg\min_\eta \lVert J \Sigma \eta - u \rVert` (the
      exact inverse when :math:`J\Sigma` is square).
    * ``mean``: one admissible motion (:math:`\delta_m = 1`) whose coordinate is estimated
      from the unweighted sum of the driven wheels' equations; for the Ackermann bicycle this
      is the paper's eq. (60), :math:`\dot x_m = (v_L + v_R) / 2`.
    * ``contact``: the body twist that minimises the squared contact-point velocity residuals
      of every wheel (rolling rows of the driven wheels, sliding rows of the fixed and steered
      ones weighted by ``lateral_weight``), at the actual (misaligned, coupled) angles: robots
      whose constraints cannot all hold (skid-steer, misaligned axles, parallel steering) slip.
    """

    LEAST_SQUARES = "least-squares"
    MEAN = "mean"
    CONTACT = "contact"


class InverseRule(StrEnum):
    r"""How the inverse kinematics is derived (``[robot] inverse``; default: the forward
    model's kind).

    * ``rolling``: :math:`u = J\xi`, the rolling constraints of the driven wheels as if none
      slipped (steering angles from the sliding constraints).
    * ``contact``: :math:`u = K^{+}\xi`, the Moore-Penrose inverse of the contact FK
      :math:`\xi = K u` (``forward = "contact"`` only):
      :math:`\mathrm{FK}(\mathrm{IK}(\xi)) = \xi` for every achievable twist, the nearest
      achievable twist otherwise (``derivation.contact_inverse``).
    """

    ROLLING = "rolling"
    CONTACT = "contact"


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
    # wheel name, for the automatic per-wheel radius a [calibration] radius_<wheel> key adds
    radius_of: str | None = None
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
    steer: sp.Symbol | None  # steering-angle input of an independently steered wheel
    steer_limit: sp.Expr | None  # |steer| <= steer_limit, rad (None: unlimited)
    position_form: str  # "polar" or "cartesian": how the description gave the position
    physics: dict[str, sp.Expr] = field(default_factory=dict)
    # a coupled steered wheel: its steering angle as an expression of declared steering
    # inputs (and parameters), e.g. exact Ackermann geometry; None for the other wheels
    coupling: sp.Expr | None = None
    # the URDF joints this wheel is (ROS 2 controllers name them): the wheel's spin joint and
    # the joint that steers it; None where the description does not say
    joint: str | None = None
    steer_joint: str | None = None
    # the steering joint turns about -z: its position is minus the steering angle
    steer_joint_reversed: bool = False
    # rad/s: the spin joint's and the steering joint's velocity limits (a URDF's <limit
    # velocity>); None: not given
    spin_rate_limit: float | None = None
    steer_rate_limit: float | None = None
    # actuator turns per turn of the spin joint (a URDF transmission's mechanical reduction;
    # negative: the actuator turns the other way); None: not given
    transmission_reduction: float | None = None

    @property
    def steering(self) -> sp.Expr | None:
        """The wheel's steering angle (rad): its own input, or its coupling expression."""
        return self.steer if self.steer is not None else self.coupling

    @property
    def kind(self) -> WheelKind:
        """What its type has: fields, checks, constraint rows (``symkin.wheels``)."""
        return kind_of(self.type)


@dataclass(frozen=True)
class SteeringInput:
    """A declared steering input that coupled wheels follow: the steering angle of a virtual
    steered wheel at (x, y) in the body frame (m), measured from the body x axis (rad), e.g.
    the bicycle angle at the centre of a car's front axle."""

    name: str
    symbol: sp.Symbol
    x: sp.Expr
    y: sp.Expr
    limit: sp.Expr | None  # |input| <= limit, rad (None: unlimited)
    latex: str
    description: str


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
    # [calibration]: parameter name -> measured value (SI units), and where it was measured
    calibration: dict[str, sp.Expr] = field(default_factory=dict)
    calibration_source: str | None = None
    steering: tuple[SteeringInput, ...] = ()  # declared inputs of coupled wheels
    # the description text when ``source`` is a URDF or xacro file it was imported from
    imported: str | None = None
    inverse: InverseRule = InverseRule.ROLLING  # how the IK is derived ([robot] inverse)
    # whether the description (or the caller: ``simulate --ik``) chose ``inverse``; a
    # default contact inverse that does not apply falls back to the rolling one
    inverse_declared: bool = False
    swedish_contact: SwedishContact = SwedishContact.ROLLERS  # [physics] swedish_contact
    # the frame the description's origin is (a URDF link: ROS 2's base_frame_id); None: not
    # given (ROS 2 then assumes base_link)
    base_frame: str | None = None

    @property
    def steer_inputs(self) -> tuple[sp.Symbol, ...]:
        """The steering inputs, in the order of the wheels that first use them: an
        independently steered wheel's own, or a declared input its coupling follows."""
        declared = {s.symbol: s for s in self.steering}
        out: list[sp.Symbol] = []
        for w in self.steered:
            used = [w.steer] if w.steer is not None else sorted(
                (s for s in declared if w.coupling is not None and w.coupling.has(s)),
                key=lambda s: [d.symbol for d in self.steering].index(s))
            out += [s for s in used if s not in out]
        return tuple(out)

    @property
    def steer_limits(self) -> dict[sp.Symbol, sp.Expr | None]:
        """Steering input -> its limit (rad; None: unlimited)."""
        limits: dict[sp.Symbol, sp.Expr | None] = {s.symbol: s.limit for s in self.steering}
        limits.update({w.steer: w.steer_limit for w in self.steered if w.steer is not None})
        return {s: limits[s] for s in self.steer_inputs}

    @property
    def lateral_weight(self) -> sp.Symbol | None:
        """The contact model's weight of the sliding rows (None unless forward = contact)."""
        if self.forward is not ForwardRule.CONTACT:
            return None
        return self.parameter(LATERAL_WEIGHT).symbol

    @property
    def driven(self) -> tuple[Wheel, ...]:
        return tuple(w for w in self.wheels if w.driven)

    @property
    def steered(self) -> tuple[Wheel, ...]:
        return tuple(w for w in self.wheels if w.kind.steers)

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

    def defaults(self) -> dict[sp.Symbol, sp.Expr]:
        """Parameter symbol -> the value generated code defaults to (SI units): the nominal
        value (misalignments included), or the ``[calibration]`` value where there is one."""
        values = self.nominal(misaligned=True)
        values.update({self.parameter(k).symbol: v for k, v in self.calibration.items()})
        return values

    @property
    def calibrated_from(self) -> str:
        """Where the calibrated values come from: ``[calibration] source``, or the table."""
        return self.calibration_source or "[calibration]"

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)
