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

import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.targets.mjcf.layout import SUPPORT_RADIUS, Layout, WheelLayout, robot_layout
from symkin.targets.mjcf.settings import (
    KNUCKLE_MASS,
    PhysicsSettings,
    WheelPhysics,
    physics_settings,
)
from symkin.targets.render import provenance, render_template
from symkin.wheels import WheelBody

__all__ = ["mjcf_xml", "physical_model", "ROLLER_SPHERES", "ROLLER_OVERLAP",
           "drive_actuator", "steer_actuator"]

ROLLER_SPHERES = 5  # spheres per roller
ROLLER_OVERLAP = 1.15  # each roller covers 15 % more than its share of the circumference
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
    big_r, n = wheel.radius, phys.rollers
    rho = big_r - phys.roller_radius  # roller axes' distance from the hub axis
    cos_g, sin_g = math.cos(wheel.gamma), math.sin(wheel.gamma)
    half = ROLLER_OVERLAP * rho * math.tan(math.pi / n) / max(abs(cos_g), 1e-3)
    # keep the end spheres real: their centres stay inside the wheel's radius
    half = min(half, 0.95 * math.sqrt(max(big_r**2 - rho**2, 0.0)) / max(abs(cos_g), 1e-3))
    mass = max(0.5 * phys.mass / n, MIN_MASS)
    inertia = max(0.4 * mass * phys.roller_radius**2, MIN_INERTIA)
    out = []
    for k in range(n):
        phi = 2 * math.pi * k / n
        centre = -rho * np.array([math.sin(phi), 0.0, math.cos(phi)])
        tangent = np.array([math.cos(phi), 0.0, -math.sin(phi)])
        axis = cos_g * tangent + sin_g * np.array([0.0, 1.0, 0.0])
        spheres = []
        for s in np.linspace(-half, half, ROLLER_SPHERES):
            radius = big_r - math.sqrt(rho**2 + (s * cos_g) ** 2)
            spheres.append({"pos": _vec(s * axis), "radius": _f(radius)})
        out.append({"name": f"roller{k}_{wheel.name}", "pos": _vec(centre),
                    "axis": _vec(axis), "mass": _mass(mass),
                    "inertia": f"{inertia:.9g}", "spheres": spheres,
                    # a passive roller's rotor terms stay small against its own inertia
                    "armature": _f(0.01 * inertia), "damping": _f(0.01 * inertia)})
    return out


def _wheel_context(wheel: WheelLayout, phys: WheelPhysics, settings: PhysicsSettings,
                   coupling: sp.Expr | None = None) -> dict:
    d, n = wheel.rolling, wheel.axle
    rollers = wheel.kind.body is WheelBody.ROLLERS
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
        "inertia": _inertia((transverse, phys.inertia, transverse)),
        "driven": wheel.driven,
        "armature": _f(settings.armature if wheel.driven else 1e-4),
        "steered": wheel.kind.steers,
        "steer_damping": _f(2 * math.sqrt(settings.steer_gain * steer_inertia)),
        "steer_range": _f(wheel.steer_limit if wheel.steer_limit is not None else math.pi),
        # a coupled wheel's angle over the steering inputs (for the reader: the engine
        # evaluates the description's expression, not this text)
        "coupling": None if coupling is None else _comment(sp.sstr(coupling)),
        "rollers": _rollers(wheel, phys) if rollers else [],
        "hub": _sizes((0.3 * wheel.radius, phys.width / 4)),  # drawn only
    }


def physical_model(model: KinematicModel, values: Mapping[sp.Symbol, float]
                   ) -> tuple[Layout, PhysicsSettings]:
    """The layout and the physical settings of ``model``'s robot at parameter ``values``
    (symbol -> float, misalignments included)."""
    robot = model.robot
    layout = robot_layout(robot, values)
    settings = physics_settings(robot, values, layout.contacts(),
                                [w.radius for w in layout.wheels])
    if layout.supports:  # supports at the chassis' edge along the normal to the wheels
        nx, ny = layout.normal
        length, width = settings.footprint
        layout = robot_layout(robot, values, length=abs(nx) * length + abs(ny) * width)
    return layout, settings


def mjcf_xml(model: KinematicModel, values: Mapping[sp.Symbol, float] | None = None,
             label: str | None = None) -> str:
    """The MJCF text of ``model``'s robot at parameter ``values`` (SI units; default: the
    defaults, ``Robot.defaults``: the nominal values, misalignments included, calibrated
    ones where [calibration] gives them); ``label`` says in the preamble which values
    (default: "nominal parameters", or "calibrated parameters" for a calibrated robot's)."""
    robot = model.robot
    if values is None:
        values = {k: float(v) for k, v in robot.defaults().items()}
        if label is None and robot.calibration:
            label = "calibrated parameters"
    label = label or "nominal parameters"
    layout, settings = physical_model(model, values)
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
        margin=_f(settings.margin),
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
