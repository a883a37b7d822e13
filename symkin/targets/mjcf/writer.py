"""The MJCF model (MuJoCo's XML) of a robot description, through ``templates/mjcf``.

Bodies: a chassis on a free joint whose frame is the model's body frame at ground level
(x forward, y left, z up), so the free joint's position and yaw are the pose q = (x, y,
theta). Each wheel body sits above its contact point at its radius, oriented with x along its
rolling direction d and y along its spin axis n (see ``layout``), misalignment included;
driven wheels carry velocity servos with armature, steered wheels a knuckle (vertical hinge
under a position servo, one per wheel, also for wheels coupled to a shared steering input:
the engine sets each one's target from the coupling) between chassis and wheel, castors and
the supports of a robot whose wheels stand on one line are frictionless balls, and Swedish
wheels carry passive rollers: chains of spheres with a barrel profile, so that the wheel's
envelope is a cylinder of its radius. Only robot-floor contacts exist (robot geoms
``contype=1 conaffinity=0``, floor ``conaffinity=1``): overlapping rollers never touch each
other.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.targets.mjcf.layout import SUPPORT_RADIUS, Layout, WheelLayout, robot_layout
from symkin.targets.mjcf.rollers import ROLLER_OVERLAP, ROLLER_SPHERES, roller_geometry
from symkin.targets.mjcf.settings import (
    KNUCKLE_MASS,
    Changes,
    PhysicsSettings,
    WheelPhysics,
    physics_settings,
    vary,
)
from symkin.targets.render import provenance, render_template
from symkin.wheels import WheelBody

__all__ = ["mjcf_xml", "physical_model", "ROLLER_SPHERES", "ROLLER_OVERLAP",
           "drive_actuator", "steer_actuator", "ideal_swedish", "spin_ratio", "FREE_FRICTION"]

CHASSIS_HEIGHT = 0.08  # m, drawn box (the inertia is the settings')
KNUCKLE_INERTIA = 1e-4  # kg m^2 about each axis (mass: settings.KNUCKLE_MASS)
KNUCKLE_ARMATURE = 1e-3  # kg m^2, the steering motor's rotor
# MuJoCo refuses a moving body whose mass or an inertia is below mjMINVAL (1e-15), and a
# principal inertia larger than the other two's sum: a 1 um wheel's m r^2 / 2 is 7e-13 kg m^2,
# a 10 km robot's chassis has A + B = C within 1e-11; a geom's size must be positive. Masses,
# inertias and the sizes of what only has looks or inertia (the chassis box, a wheel's width;
# the kinematics, positions, axes and radii, are written as they are) are raised to these
# floors, inertias balanced after rounding: every value the description's checks accept loads.
MIN_MASS = 1e-9  # kg
MIN_INERTIA = 1e-12  # kg m^2
MIN_SIZE = 1e-9  # m
# an ideal Swedish wheel's friction along its rollers' free direction: MuJoCo's least (mjMINMU)
FREE_FRICTION = 1e-5


def _f(value: float) -> str:
    """A number as MJCF text: 9 significant digits, no negative zero (byte-stable)."""
    text = f"{value:.9g}" if abs(value) > 1e-12 else "0"  # cos(pi/2) is 6e-17: 0
    return "0" if text == "-0" else text


def _vec(values) -> str:
    return " ".join(_f(float(v)) for v in values)


def _sizes(values) -> str:
    """Geom sizes as MJCF text, each at least ``MIN_SIZE`` (9 significant digits)."""
    return " ".join(f"{max(float(v), MIN_SIZE):.9g}" for v in values)


def _mass(value: float) -> str:
    """A body's mass as MJCF text, at least ``MIN_MASS`` (9 significant digits)."""
    return f"{max(value, MIN_MASS):.9g}"


def _inertia(values: tuple[float, float, float]) -> str:
    """Principal inertias as MJCF text: each at least ``MIN_INERTIA``, and as written (rounded
    to 9 digits) each at most the sum of the other two, as MuJoCo checks (the two smaller ones
    raised by the shortfall plus 1e-8 of the largest where rounding or a given yaw inertia
    breaks it)."""
    inertia = [max(float(v), MIN_INERTIA) for v in values]
    for _ in range(3):
        written = [float(f"{v:.9g}") for v in inertia]
        k = written.index(max(written))
        a, b = (v for i, v in enumerate(written) if i != k)
        shortfall = written[k] - (a + b)  # in doubles, as MuJoCo adds them
        if shortfall <= 0:
            break
        inertia = [v if i == k else v + (shortfall + 1e-8 * written[k]) / 2
                   for i, v in enumerate(inertia)]
    return " ".join(f"{v:.9g}" for v in inertia)


def _comment(text: str) -> str:
    """Text safe inside an XML comment, which may not contain '--' nor end with '-'."""
    while "--" in text:
        text = text.replace("--", "- -")
    return text + " " if text.endswith("-") else text


def drive_actuator(wheel_name: str) -> str:
    return f"drive_{wheel_name}"


def steer_actuator(wheel_name: str) -> str:
    return f"steer_{wheel_name}"


def _rollers(wheel: WheelLayout, phys: WheelPhysics) -> list[dict]:
    """Roller bodies of a Swedish wheel, in the hub frame (x along d, y the spin axis)."""
    n = phys.rollers
    mass = max(0.5 * phys.mass / n, MIN_MASS)
    inertia = max(0.4 * mass * phys.roller_radius**2, MIN_INERTIA)
    out = []
    for k, roller in enumerate(roller_geometry(wheel.radius, wheel.gamma, n,
                                               phys.roller_radius)):
        spheres = [{"pos": _vec(s * roller.axis), "radius": _f(float(r))}
                   for s, r in zip(roller.offsets, roller.radii)]
        out.append({"name": f"roller{k}_{wheel.name}", "pos": _vec(roller.centre),
                    "axis": _vec(roller.axis), "mass": _mass(mass),
                    "inertia": f"{inertia:.9g}", "spheres": spheres,
                    # a passive roller's rotor terms stay small against its own inertia
                    "armature": _f(0.01 * inertia), "damping": _f(0.01 * inertia)})
    return out


def ideal_swedish(wheel: WheelLayout, settings: PhysicsSettings) -> bool:
    """Whether ``wheel`` is built as an ideal Swedish wheel (``swedish_contact = "ideal"``).

    Its bottom roller's axis a = cos(gamma) d + sin(gamma) n takes friction; the roller rolls
    freely along f = -sin(gamma) d + cos(gamma) n. The wheel is then the omni wheel that
    spins about f: a capsule along f of the wheel's radius, on a hinge about f, touching the
    floor through one contact pair whose friction is ``settings.friction`` across the capsule
    (along a) and ``FREE_FRICTION`` along it (MuJoCo aligns a capsule-plane contact's first
    tangent with the capsule's axis; google-deepmind/mujoco#67). Its contact point moves along
    a at radius x hinge rate, so the hinge turns at cos(gamma) times the wheel's rate: the
    drive actuator's gear is 1 / cos(gamma) (``spin_ratio``), so that it commands and reads
    the wheel's own rate, and the spin inertia and armature are divided by cos^2(gamma), so
    that the motor feels the wheel's."""
    return wheel.kind.body is WheelBody.ROLLERS and \
        settings.swedish_contact is SwedishContact.IDEAL


def spin_ratio(wheel: WheelLayout, settings: PhysicsSettings) -> float:
    """The spin hinge's rate over the wheel's spin rate: cos(gamma) for an ideal Swedish
    wheel (``ideal_swedish``), 1 for every other."""
    return math.cos(wheel.gamma) if ideal_swedish(wheel, settings) else 1.0


def _wheel_context(wheel: WheelLayout, phys: WheelPhysics, settings: PhysicsSettings,
                   coupling: sp.Expr | None = None) -> dict:
    d, n = wheel.rolling, wheel.axle
    ideal = ideal_swedish(wheel, settings)
    ratio = spin_ratio(wheel, settings)
    if ideal:  # x along the roller axis a, y (the hinge) along the free direction f
        cos_g, sin_g = math.cos(wheel.gamma), math.sin(wheel.gamma)
        d, n = ((cos_g * d[0] + sin_g * n[0], cos_g * d[1] + sin_g * n[1]),
                (cos_g * n[0] - sin_g * d[0], cos_g * n[1] - sin_g * d[1]))
    rollers = wheel.kind.body is WheelBody.ROLLERS and not ideal
    hub_mass = phys.mass * (0.5 if rollers else 1.0)
    transverse = phys.inertia / 2 + phys.mass * phys.width**2 / 12
    # the steering servo critically damped for what it turns: knuckle, armature, wheel
    steer_inertia = KNUCKLE_INERTIA + KNUCKLE_ARMATURE + transverse
    return {
        "name": wheel.name,
        "type": wheel.type.value,
        "pos": _vec((wheel.position[0], wheel.position[1], wheel.radius)),
        "xyaxes": _vec((d[0], d[1], 0.0, n[0], n[1], 0.0)),
        "radius": _f(wheel.radius),
        "size": _sizes((wheel.radius, phys.width / 2, wheel.radius)),
        "mass": _mass(hub_mass),
        # spin inertia about the axle (y); about the other axes a disc's of the wheel's width
        "inertia": _inertia((transverse, phys.inertia / ratio**2, transverse)),
        "driven": wheel.driven,
        "armature": _f((settings.armature if wheel.driven else 1e-4) / ratio**2),
        "gear": _f(1.0 / ratio),
        "ideal": ideal,
        # the contact pair of an ideal Swedish wheel: friction across the capsule only
        "capsule": _sizes((wheel.radius, phys.width / 2)),
        "pair_friction": _vec((FREE_FRICTION, settings.friction, 0.005, 0.0001, 0.0001)),
        "steered": wheel.kind.steers,
        "steer_damping": _f(2 * math.sqrt(settings.steer_gain * steer_inertia)),
        "steer_range": _f(wheel.steer_limit if wheel.steer_limit is not None else math.pi),
        # a coupled wheel's angle over the steering inputs (for the reader: the engine
        # evaluates the description's expression, not this text)
        "coupling": None if coupling is None else _comment(sp.sstr(coupling)),
        "rollers": _rollers(wheel, phys) if rollers else [],
        "hub": _sizes((0.3 * wheel.radius, phys.width / 4)),  # drawn only
    }


def physical_model(model: KinematicModel, values: Mapping[sp.Symbol, float],
                   swedish_contact: SwedishContact | None = None, changes: Changes = ()
                   ) -> tuple[Layout, PhysicsSettings]:
    """The layout and the physical settings of ``model``'s robot at parameter ``values``
    (symbol -> float, misalignments included); ``swedish_contact`` replaces the
    description's; ``changes`` are made to the settings (``settings.vary``: a sensitivity
    study's)."""
    robot = model.robot
    layout = robot_layout(robot, values)
    settings = vary(physics_settings(robot, values, layout.contacts(),
                                     [w.radius for w in layout.wheels], swedish_contact),
                    changes)
    if layout.supports:  # supports at the chassis' edge along the normal to the wheels
        nx, ny = layout.normal
        length, width = settings.footprint
        layout = robot_layout(robot, values, length=abs(nx) * length + abs(ny) * width)
    return layout, settings


def mjcf_xml(model: KinematicModel, values: Mapping[sp.Symbol, float] | None = None,
             label: str | None = None, swedish_contact: SwedishContact | None = None,
             changes: Changes = ()) -> str:
    """The MJCF text of ``model``'s robot at parameter ``values`` (SI units; default: the
    defaults, ``Robot.defaults``: the nominal values, misalignments included, calibrated
    ones where [calibration] gives them); ``label`` says in the preamble which values
    (default: "nominal parameters", or "calibrated parameters" for a calibrated robot's);
    ``swedish_contact`` replaces the description's ``[physics] swedish_contact``; ``changes``
    are made to its settings (``settings.vary``)."""
    robot = model.robot
    if values is None:
        values = {k: float(v) for k, v in robot.defaults().items()}
        if label is None and robot.calibration:
            label = "calibrated parameters"
    label = label or "nominal parameters"
    layout, settings = physical_model(model, values, swedish_contact, changes)
    wheels = [w for w in layout.wheels if w.kind.body is not WheelBody.BALL]
    castors = [w for w in layout.wheels if w.kind.body is WheelBody.BALL]
    phys = dict(zip((w.name for w in robot.wheels), settings.wheels))
    coupling = {w.name: w.coupling for w in robot.wheels}
    length, width = settings.footprint
    chassis = settings.chassis_mass
    ix = chassis * (width**2 + CHASSIS_HEIGHT**2) / 12
    iy = chassis * (length**2 + CHASSIS_HEIGHT**2) / 12
    # a given yaw inertia larger than the box's: roll and pitch grow with it (MuJoCo needs
    # every two principal inertias to sum to at least the third; _inertia checks it rounded)
    spare = settings.inertia_z - (ix + iy)
    if spare > 0:
        ix, iy = ix + spare / 2 + 1e-9, iy + spare / 2 + 1e-9
    top = max(w.radius for w in layout.wheels)
    balls = [{"name": f"castor_{w.name}", "pos": _vec((*w.position, w.radius)),
              "radius": _f(w.radius)} for w in castors]
    balls += [{"name": f"support{i}", "pos": _vec((*p, SUPPORT_RADIUS)),
               "radius": _f(SUPPORT_RADIUS)} for i, p in enumerate(layout.supports, 1)]
    info = provenance(model)
    _, text = render_template(
        "mjcf", "ROBOT.xml.jinja", robot.name,
        robot=robot, info=info, label=label, calibration=_comment(info["calibration"]),
        title=_comment(robot.title), source=_comment(info["source"]),
        settings=settings,
        timestep=_f(settings.timestep), solref=_vec(settings.solref),
        solimp=_vec(settings.solimp), impratio=_f(settings.impratio),
        margin=_f(settings.margin), pair_margin=_f(2 * settings.margin),
        free_friction=_f(FREE_FRICTION),
        friction=_vec((settings.friction, 0.005, 0.0001)),
        chassis={"pos": _vec((*layout.centre, top + CHASSIS_HEIGHT / 2)),
                 "size": _sizes((length / 2, width / 2, CHASSIS_HEIGHT / 2)),
                 "com": _vec((*layout.centre, settings.com_height)),
                 "mass": _mass(chassis),
                 "inertia": _inertia((ix, iy, settings.inertia_z))},
        start_height=_f(0.002),
        wheels=[_wheel_context(w, phys[w.name], settings, coupling[w.name]) for w in wheels],
        balls=balls,
        drive=drive_actuator, steer=steer_actuator,
        servo_gain=_f(settings.servo_gain), steer_gain=_f(settings.steer_gain),
        knuckle_mass=_f(KNUCKLE_MASS), knuckle_inertia=_f(KNUCKLE_INERTIA),
        knuckle_armature=_f(KNUCKLE_ARMATURE),
        torque=_f(settings.torque_limit),
        parameters=[(p.name, _f(values[p.symbol]), _comment(p.unit))
                    for p in robot.parameters],
    )
    return text
