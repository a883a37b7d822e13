"""What the importer found: the wheels (in the base frame), and the decisions and warnings
that go with them. Shared by the classification steps (``classify``, ``steering``,
``castors``, ``mimic``, ``inputs``, ``account``) and by ``describe``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from symkin.wheels import WheelKind, WheelType, kind_of

__all__ = ["FoundWheel", "Classified", "STEER_OFFSET", "deg", "SteeringInput"]

STEER_OFFSET = 1e-3  # m: a wheel farther than this from its steering axis is reported


@dataclass(frozen=True)
class SteeringInput:
    """A steering input that wheels follow through their steer_angle: the angle of the joint
    ``joint`` (a wheel's steering joint, or a virtual wheel's), at ``center`` (m, base frame),
    with its limit (rad; None: none)."""

    joint: str
    wheel: str | None  # the kept wheel this joint steers (None: a virtual wheel's joint)
    center: np.ndarray
    limit: float | None


def deg(angle: float) -> str:
    """An angle (rad) in degrees, three significant digits, for messages."""
    return f"{math.degrees(angle):.3g} deg"


@dataclass
class FoundWheel:
    """A wheel of the imported robot, in the base frame (m, rad)."""

    name: str  # the URDF joint: its spin joint, its steering joint if it has no spin joint,
    # or a castor's fixed joint
    type: WheelType
    joint: str | None  # the spin joint (None: a castor on a fixed joint, or no spin joint)
    center: np.ndarray
    radius: float
    psi: float  # nominal rolling direction, a multiple of STEP
    misalignment: float  # rolling direction - psi
    index: int  # document position of its joint
    driven: bool = False
    why: str = ""  # why it is (not) driven, or what it is, for messages
    steer_joint: str | None = None
    swivel_joint: str | None = None  # a castor's vertical-axis joint
    pivot: np.ndarray | None = None  # an off-centred steered wheel's steering axis (m)
    steer_sign: int = 1  # +1: the steering joint turns about +z (counter-clockwise)
    steer_limit: float | None = None
    steer_velocity: float | None = None  # rad/s, the steering joint's <limit velocity>
    spin_velocity: float | None = None  # rad/s, the spin joint's <limit velocity>
    castor_offset: float = 0.0
    gamma: str | None = None  # roller angle (description grammar), Swedish wheels
    # (steering joint whose input it follows, multiplier, offset rad): steer_angle =
    # multiplier * input + offset (a <mimic>); None: its own input
    coupling: tuple[str, float, float] | None = None

    @property
    def kind(self) -> WheelKind:
        return kind_of(self.type)


@dataclass
class Classified:
    """The wheels found, in the order of u, and what the importer decided and warns about."""

    base: str
    wheels: list[FoundWheel]
    notes: list[str] = field(default_factory=list)  # every decision, for the description
    warnings: list[str] = field(default_factory=list)  # what the user must know
    inputs: list[SteeringInput] = field(default_factory=list)  # coupled steering inputs
