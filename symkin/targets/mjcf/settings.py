"""Physical settings of a robot for the physics simulation: the description's ``[physics]``
and ``[wheels.physics]`` tables over documented defaults.

Robot (``[physics]``), SI units:

==================  ==========================================================  ===========
key                 meaning                                                     default
==================  ==========================================================  ===========
``mass``            total mass, kg (chassis = mass - wheels)                    10
``inertia_z``       chassis yaw inertia about the body origin, kg m^2           box
``com_height``      height of the chassis' centre of mass above the ground, m   mean radius
``friction``        wheel-ground sliding friction coefficient                   1.0
``footprint_*``     chassis box length (x) and width (y), m                     wheels + 20 %
                                                                                + 0.1 m, at
                                                                                least a wheel
                                                                                diameter + 0.1
``timestep``        simulator step, s                                           0.002 (0.001
                                                                                with rollers
                                                                                or scrubbing)
``servo_gain``      wheel velocity servo gain kv, N m s / rad                   20 (see below)
``steer_gain``      steering position servo gain kp, N m / rad (its damping     200
                    kv = 2 sqrt(kp I) is critical for the knuckle's inertia I)
``armature``        rotor inertia of each driven wheel joint, kg m^2            0.005
``torque_limit``    wheel and steering motor torque limit, N m                  see below
``swedish_contact`` Swedish wheels: "rollers" or "ideal" (``writer.ideal_swedish``)  rollers
==================  ==========================================================  ===========

The default torque limit is a quarter of what friction can transmit, 0.25 friction mass g r /
(driven wheels), with r the mean wheel radius: enough for 2.5 m/s^2, not enough to lift the
chassis. A step in the commands (the study's trajectories start at full speed) is then
followed within about 0.3 s, with the wheels slipping meanwhile: a physical effect the study
reports, not an artefact.

A robot that turns by scrubbing (its fixed wheels' sliding constraints, at their nominal
mounting, leave it no rotation: rank >= 2, e.g. a skid-steer's two or three axles) must make
its wheels slide sideways to turn, against friction: its motors get the full friction torque,
friction mass g r / (driven wheels), and a servo that reaches it at 1 % of 1 m/s of speed
error, kv = torque_limit r / (0.01 m/s) (a quarter of the torque cannot turn a skid-steer at
all, and kv = 20 would let the wheels lag their commands by 10 %); its timestep is 0.001 s
(the wheels slide fast against each other).

Wheel (``[wheels.physics]``): ``mass`` (kg; default a fifth of the robot's mass shared by its
wheels), ``width`` (m, 0.25 radius; the contact is
an ellipsoid so the width changes inertia and looks, not the contact point), ``inertia`` (spin
inertia, kg m^2, m r^2 / 2), ``rollers`` (Swedish wheels: passive rollers per wheel, 12) and
``roller_radius`` (their largest radius, m, 0.4 wheel radius: roller axes at 0.6 R).

The contact (every robot): ``solref = 0.005 1`` (MuJoCo's default 0.02 lets a wheel sink
more), ``solimp = 0 0.95 0.001`` (a tyre's: soft at first touch, 0.95 from 1 mm of
penetration), an elliptic friction cone with ``impratio = 10`` and a ``margin`` of 0.22 mm on
every geom (the floor's and the wheel's add up to 0.44 mm); the floor and the wheels share
``friction``. Why: with MuJoCo's default ``solimp`` (0.9 at zero penetration) the solver
raises a sliding contact's normal force to get the friction it wants, so wheels that slide
sideways (a skid-steer turning, a toe-in axle) hop off the floor, losing contact a third to
half of the time, and the measured motion is that artefact's. Soft at first touch, the normal
force comes from the penetration alone, and every wheel stays on the floor; ``impratio``
keeps the friction as stiff as before (a rolling wheel does not creep sideways). A loaded
wheel then sinks 0.42-0.52 mm (the soft start; MuJoCo's sink does not depend on the load,
it differs between robots by their mass distribution over the contacts), and the margin moves
the contact's zero up by about as much: a wheel's effective rolling radius (to the contact
point, half way through the penetration) is its radius within +0.01/-0.04 mm (0.03 % of a
0.15 m wheel; the differential drive's straight 5 m end 0.5 mm long).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.structure import numeric_rank
from symkin.derivation.wheels import sliding_row
from symkin.description.schema import Robot, SwedishContact, Wheel
from symkin.errors import SymkinError
from symkin.wheels import WheelBody

__all__ = ["PhysicsSettings", "WheelPhysics", "physics_settings", "vary", "VARIABLE",
           "Changes", "ROBOT_DEFAULTS", "WHEEL_DEFAULTS"]

ROBOT_DEFAULTS = {"mass": 10.0, "friction": 1.0, "servo_gain": 20.0, "steer_gain": 200.0,
                  "armature": 0.005}
GRAVITY = 9.81  # m/s^2
TRACTION = 0.25  # default motor torque: a quarter of what friction can transmit
SCRUB_TRACTION = 1.0  # a robot that turns by scrubbing: all that friction can transmit
SCRUB_SPEED_ERROR = 0.01  # m/s: its wheel servos reach the torque limit at this speed error
WHEEL_DEFAULTS = {"rollers": 12}
WIDTH_OF_RADIUS = 0.25  # default wheel width / radius
KNUCKLE_MASS = 0.1  # kg, each steered wheel's knuckle (part of the total mass)
WHEELS_SHARE = 0.2  # default: the wheels together are a fifth of the robot's mass
TIMESTEP = 0.002  # s; 0.001 for robots with rollers
ROLLER_TIMESTEP = 0.001  # also for robots that turn by scrubbing
SOLREF = (0.005, 1.0)
SOLIMP = (0.0, 0.95, 0.001)  # soft at first touch: no normal force from friction alone
IMPRATIO = 10.0  # friction as stiff as with MuJoCo's default solimp
MARGIN = 0.00022  # m, every geom's: the floor's and the wheel's add up to the sink

# the settings a sensitivity study changes one at a time (``vary``), with their units
VARIABLE = {"friction": "", "solref": "s", "margin": "m", "torque_limit": "N m",
            "rollers": ""}
Changes = tuple[tuple[str, float], ...]  # (setting of VARIABLE, its value), hashable


@dataclass(frozen=True)
class WheelPhysics:
    mass: float  # kg
    width: float  # m
    inertia: float  # spin inertia, kg m^2
    rollers: int  # Swedish wheels: passive rollers
    roller_radius: float  # m, largest radius of a roller (Swedish wheels)


@dataclass(frozen=True)
class PhysicsSettings:
    """Every number the MJCF model uses, in SI units (see the module docstring)."""

    mass: float
    chassis_mass: float
    inertia_z: float
    com_height: float
    friction: float
    footprint: tuple[float, float]  # length (x), width (y), m
    timestep: float
    servo_gain: float
    steer_gain: float
    armature: float
    torque_limit: float
    wheels: tuple[WheelPhysics, ...]  # in the description's order
    scrubbing: bool = False  # turns by sliding its fixed wheels sideways (skid-steer)
    swedish_contact: SwedishContact = SwedishContact.ROLLERS  # for its Swedish wheels, if any
    swedish: bool = False  # it has Swedish wheels
    solref: tuple[float, float] = SOLREF
    solimp: tuple[float, float, float] = SOLIMP
    impratio: float = IMPRATIO
    margin: float = MARGIN

    def rows(self) -> list[tuple[str, str]]:
        """(setting, value with unit) for reports."""
        return [
            ("total mass", f"{self.mass:g} kg"),
            ("chassis yaw inertia", f"{self.inertia_z:.4g} kg m^2"),
            ("centre of mass height", f"{self.com_height:g} m"),
            ("wheel-ground friction", f"{self.friction:g}"),
            ("timestep", f"{self.timestep * 1000:g} ms (implicitfast)"),
            ("wheel velocity servo kv", f"{self.servo_gain:g} N m s/rad"),
            ("steering servo kp", f"{self.steer_gain:g} N m/rad, critically damped"),
            ("wheel armature", f"{self.armature:g} kg m^2"),
            ("contact solref", f"{self.solref[0]:g} {self.solref[1]:g}"),
            ("contact solimp", " ".join(f"{v:g}" for v in self.solimp)),
            ("friction cone", f"elliptic, impratio {self.impratio:g}"),
            ("contact margin", f"{self.margin * 1000:g} mm per geom"),
            ("motor torque limit", f"{self.torque_limit:.3g} N m"),
            ("Swedish wheel contact", self.swedish_text()),
        ]

    def swedish_text(self) -> str:
        """The Swedish wheels' contact model in words ("none" without Swedish wheels)."""
        if not self.swedish:
            return "none"
        if self.swedish_contact is SwedishContact.IDEAL:
            return "ideal: one contact per wheel, friction along the roller axis only"
        counts = sorted({w.rollers for w in self.wheels})
        return f"rollers: {'/'.join(str(n) for n in counts)} passive rollers per wheel"


def _number(expr: sp.Expr, values: Mapping[sp.Symbol, float]) -> float:
    return float(sp.sympify(expr).xreplace(values))


def _wheel_physics(wheel: Wheel, radius: float, values: Mapping[sp.Symbol, float],
                   default_mass: float, where: str) -> WheelPhysics:
    given = {k: _number(v, values) for k, v in wheel.physics.items()}
    for key, value in given.items():  # valid at the nominal values: also at these?
        if not (math.isfinite(value) and value > 0):
            raise SymkinError(f"{where}.physics.{key}: {value:g} at these parameter values, "
                              "must be positive")
    if not given.get("roller_radius", 0.0) < 0.9 * radius:
        raise SymkinError(f"{where}.physics.roller_radius: "
                          f"{given['roller_radius']:g} m is not less than 0.9 x the wheel's "
                          f"radius {radius:g} m")
    mass = given.get("mass", default_mass)
    return WheelPhysics(
        mass=mass,
        width=given.get("width", WIDTH_OF_RADIUS * radius),
        inertia=given.get("inertia", 0.5 * mass * radius**2),
        rollers=int(given.get("rollers", WHEEL_DEFAULTS["rollers"])),
        roller_radius=given.get("roller_radius", 0.4 * radius),
    )


def scrubs(robot: Robot, values: Mapping[sp.Symbol, float]) -> bool:
    """Whether ``robot`` turns only by sliding wheels sideways: the sliding rows of its fixed
    standard wheels at their nominal mounting have rank 2 or more (they leave no rotation; a
    differential drive's one axle: rank 1)."""
    rows = [sliding_row(w, misaligned=False) for w in robot.wheels if w.kind.fixed_axle]
    return len(rows) >= 2 and numeric_rank(sp.Matrix.vstack(*rows), values) >= 2


def physics_settings(robot: Robot, values: Mapping[sp.Symbol, float],
                     contacts: list[tuple[float, float]], radii: list[float],
                     swedish_contact: SwedishContact | None = None) -> PhysicsSettings:
    """The settings of ``robot`` at parameter ``values``; ``contacts`` and ``radii`` are the
    wheels' contact points (m, body frame) and radii (m), for the defaults that depend on
    the geometry (footprint, inertia, centre-of-mass height); ``swedish_contact`` replaces
    the description's ``[physics] swedish_contact``."""
    contact = robot.swedish_contact if swedish_contact is None else \
        SwedishContact(swedish_contact)
    given = {k: _number(v, values) for k, v in robot.physics.items()}
    for key, value in given.items():
        if not (math.isfinite(value) and (value > 0 or key == "com_height" and value == 0)):
            raise SymkinError(f"{robot.source}: physics.{key}: {value:g} at these parameter "
                              "values, must be positive")
    mass = given.get("mass", ROBOT_DEFAULTS["mass"])
    # castors are frictionless balls of the chassis: the wheels' share goes to the others
    bodies = [w for w in robot.wheels if w.kind.body is not WheelBody.BALL] or list(robot.wheels)
    wheel_mass = WHEELS_SHARE * mass / len(bodies)
    wheels = tuple(_wheel_physics(w, r, values, wheel_mass,
                                  f"{robot.source}: wheels[{i}] ({w.name})")
                   for i, (w, r) in enumerate(zip(robot.wheels, radii)))
    xs, ys = [p[0] for p in contacts], [p[1] for p in contacts]
    # the wheels' extent + 20 % + 0.1 m, and never shallower than the largest wheel
    deepest = 2 * max(radii) + 0.1
    length = given.get("footprint_length", max(1.2 * (max(xs) - min(xs)) + 0.1, deepest))
    width = given.get("footprint_width", max(1.2 * (max(ys) - min(ys)) + 0.1, deepest))
    moving = sum(w.mass for w, d in zip(wheels, robot.wheels)
                 if d.kind.body is not WheelBody.BALL)
    moving += KNUCKLE_MASS * len(robot.steered)
    chassis = mass - moving
    if chassis <= 0:
        raise SymkinError(f"{robot.source}: physics.mass: {mass:g} kg is not more than the "
                          f"wheels' and knuckles' {moving:g} kg")
    swedish = any(w.kind.body is WheelBody.ROLLERS for w in robot.wheels)
    rollers = swedish and contact is SwedishContact.ROLLERS
    scrubbing = scrubs(robot, values)
    mean_radius = sum(radii) / len(radii)
    friction = given.get("friction", ROBOT_DEFAULTS["friction"])
    traction = SCRUB_TRACTION if scrubbing else TRACTION
    torque = given.get("torque_limit", traction * friction * mass * GRAVITY * mean_radius
                       / max(1, sum(w.driven for w in robot.wheels)))
    gain = torque * mean_radius / SCRUB_SPEED_ERROR if scrubbing else ROBOT_DEFAULTS[
        "servo_gain"]
    return PhysicsSettings(
        mass=mass,
        chassis_mass=chassis,
        inertia_z=given.get("inertia_z", chassis * (length**2 + width**2) / 12),
        com_height=given.get("com_height", mean_radius),
        friction=friction,
        footprint=(length, width),
        timestep=given.get("timestep", ROLLER_TIMESTEP if rollers or scrubbing else TIMESTEP),
        servo_gain=given.get("servo_gain", gain),
        steer_gain=given.get("steer_gain", ROBOT_DEFAULTS["steer_gain"]),
        armature=given.get("armature", ROBOT_DEFAULTS["armature"]),
        torque_limit=torque,
        wheels=wheels,
        scrubbing=scrubbing,
        swedish_contact=contact,
        swedish=swedish,
    )


def vary(settings: PhysicsSettings, changes: Changes) -> PhysicsSettings:
    """``settings`` with the ``changes`` made, everything else as it was (a servo gain
    computed from the torque limit keeps its value): ``friction`` (the coefficient, floor and
    wheels), ``solref`` (the contact's time constant, s; its damping ratio kept),
    ``margin`` (m, every geom's), ``torque_limit`` (N m, wheel and steering motors),
    ``rollers`` (passive rollers per Swedish wheel, a whole number >= 3). A ValueError names
    an unknown setting or a value out of range."""
    fields: dict[str, object] = {}
    for name, value in changes:
        value = float(value)
        if name not in VARIABLE:
            raise ValueError(f"unknown physics setting {name!r} (one of {', '.join(VARIABLE)})")
        if not math.isfinite(value) or value < 0 or (value == 0 and name != "margin"):
            raise ValueError(f"physics setting {name} = {value:g}: must be positive")
        if name == "solref":
            fields["solref"] = (value, settings.solref[1])
        elif name == "rollers":
            if value != int(value) or value < 3:
                raise ValueError(f"rollers = {value:g}: a whole number of at least 3")
            fields["wheels"] = tuple(dataclasses.replace(w, rollers=int(value))
                                     for w in settings.wheels)
        else:
            fields[name] = value
    return dataclasses.replace(settings, **fields)
