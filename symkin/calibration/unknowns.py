"""What a calibration can estimate: the model's misalignments and lengths, each driven wheel's
radius, and the time offset between the wheel and pose streams.

``radius_<wheel>`` is the wheel's actual radius (m). The log's wheel travel is at the
nominal radius, so the radius enters the fit as the ratio actual / nominal that multiplies
the wheel's speed (ROS 2's ``*_wheel_radius_multiplier``). In the written ``[calibration]``
table it keeps that name, or takes the name of the wheel's own radius parameter when the
description gives the wheel one (a parameter no other wheel uses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import LATERAL_WEIGHT, Robot
from symkin.errors import SymkinError

__all__ = ["Unknown", "TIME_OFFSET", "BODY", "default_unknowns", "resolve_unknowns",
           "nominal_radii", "calibration_key", "far_from_nominal", "ABSURD", "LIKELY_CAUSES"]

TIME_OFFSET = "time_offset"
ANGLE_SCALE = math.radians(1.0)  # the size of a misalignment worth finding, rad
LENGTH_SCALE = 0.01  # ... of a length or radius error, as a fraction of its nominal value
OFFSET_SCALE = 0.01  # ... of a time offset, s

# the order in which unknowns are admitted: when two cannot be separated, the later one is
# held at its nominal value (a radius is what a user measures and fixes; a misalignment
# that acts only as a radius change is better reported as one)
_PRECEDENCE = {"time_offset": 0, "radius": 1, "parameter": 2, "misalignment": 3,
               "extrinsic": 4}
# the tracked body's pose in the base frame (motion capture rarely marks the base exactly):
# what the log's poses are of, not a property of the robot's kinematics
BODY = ("body_x", "body_y", "body_yaw")
BODY_SCALE = 0.01  # m: the size of a marker offset worth finding
# a length or radius beyond this factor of its nominal value (or not positive), a tracked body
# farther from the base than this factor of the robot's largest length: no tolerance, an error
ABSURD = 2.0
LIKELY_CAUSES = ("are the wheel columns in the robot's wheel order (swapped wheels turn the "
                 "robot the other way), the wheel angles in radians at the right counts per "
                 "revolution, and the wheel and pose streams on one clock?")


@dataclass(frozen=True)
class Unknown:
    """One estimated quantity: ``kind`` is "parameter", "misalignment", "radius" or
    "time_offset"; ``nominal`` its value before calibration (SI units); ``scale`` the size
    of an error worth finding (1 deg, 1 % of a length, 10 ms), by which identifiability is
    judged; ``wheel`` the driven wheel's index for a radius."""

    name: str
    kind: str
    unit: str
    nominal: float
    scale: float
    description: str
    wheel: int | None = None

    @property
    def precedence(self) -> int:
        return _PRECEDENCE[self.kind]


def nominal_radii(robot: Robot) -> list[float]:
    """The driven wheels' radii (m) as the description gives them (its ``[calibration]``
    values included), in ``robot.driven`` order: the radius a log's wheel angles and joint
    velocities are turned into travel with, and the start of the fit."""
    values = robot.defaults()
    return [float(sp.sympify(w.radius).xreplace(values).evalf(30)) for w in robot.driven]


def _fk_symbols(model: KinematicModel) -> set[sp.Symbol]:
    return set(sp.Matrix(model.jsharp.expanded()).free_symbols)


def _all_unknowns(model: KinematicModel) -> dict[str, Unknown]:
    robot = model.robot
    values = robot.defaults()
    out: dict[str, Unknown] = {}
    for p in robot.parameters:
        value = float(sp.sympify(values[p.symbol]).evalf(30))
        if p.misalignment_of is not None:
            out[p.name] = Unknown(p.name, "misalignment", "rad", value, ANGLE_SCALE,
                                  p.description)
        elif p.name != LATERAL_WEIGHT and p.radius_of is None:
            scale = LENGTH_SCALE * abs(value) if p.unit == "m" and value else ANGLE_SCALE
            out[p.name] = Unknown(p.name, "parameter", p.unit, value, scale, p.description)
    for i, (w, r) in enumerate(zip(robot.driven, nominal_radii(robot))):
        out[f"radius_{w.name}"] = Unknown(f"radius_{w.name}", "radius", "m", r,
                                          LENGTH_SCALE * r, f"radius of wheel {w.name}", i)
    out[TIME_OFFSET] = Unknown(TIME_OFFSET, "time_offset", "s", 0.0, OFFSET_SCALE,
                               "time offset of the pose stream behind the wheel stream")
    for name, unit, scale, what in (
            ("body_x", "m", BODY_SCALE, "x of the tracked body in the base frame"),
            ("body_y", "m", BODY_SCALE, "y of the tracked body in the base frame"),
            ("body_yaw", "rad", ANGLE_SCALE, "yaw of the tracked body from the base frame")):
        out[name] = Unknown(name, "extrinsic", unit, 0.0, scale, what)
    return out


def default_unknowns(model: KinematicModel, offset: bool, body: bool = False
                     ) -> list[Unknown]:
    """Every misalignment the forward kinematics depends on, each driven wheel's radius, the
    lengths (unit m) the forward kinematics depends on, the time offset if ``offset``, the
    tracked body's pose (``BODY``) if ``body``; in order of precedence."""
    used = _fk_symbols(model)
    robot = model.robot
    symbol = {p.name: p.symbol for p in robot.parameters}
    chosen = []
    for u in _all_unknowns(model).values():
        if u.kind in ("misalignment", "parameter"):
            if symbol[u.name] not in used or (u.kind == "parameter" and u.unit != "m"):
                continue
        if (u.kind == "time_offset" and not offset) or (u.kind == "extrinsic" and not body):
            continue
        chosen.append(u)
    return sorted(chosen, key=lambda u: u.precedence)


def resolve_unknowns(model: KinematicModel, names: list[str], offset: bool,
                     body: bool = False) -> list[Unknown]:
    """The unknowns named by ``--params`` (the time offset added if ``offset``), in order of
    precedence; names with a leading ``-`` are taken from the defaults (with ``BODY`` if
    ``body``), and when every name has one the rest of the defaults are the unknowns
    (``-body_x,-body_y,-body_yaw``: the defaults without the tracked body). An unknown name
    is an error that lists the known ones."""
    known = _all_unknowns(model)
    radius_params = {calibration_key(model.robot, u): u.name
                     for u in known.values() if u.kind == "radius"}
    removed = {radius_params.get(n[1:], n[1:]) for n in names if n.startswith("-")}
    for name in removed:
        if name not in known:
            listing = ", ".join(n for n in known if n != TIME_OFFSET)
            raise SymkinError(f"--params: -{name}: {name!r} is not a parameter, misalignment, "
                              f"wheel radius or body pose of {model.robot.name} (known: "
                              f"{listing})")
    names = [n for n in names if not n.startswith("-")]
    chosen: list[Unknown] = []
    if not names:
        chosen = [u for u in default_unknowns(model, False, body) if u.name not in removed]
    for name in names:
        name = radius_params.get(name, name)
        if name not in known:
            listing = ", ".join(n for n in known if n != TIME_OFFSET)
            raise SymkinError(f"--params: {name!r} is not a parameter, misalignment, wheel "
                              f"radius or body pose of {model.robot.name} (known: {listing})")
        if name == TIME_OFFSET:
            raise SymkinError("--params: the time offset is chosen with --time-offset "
                              "(auto estimates it)")
        if known[name] not in chosen and name not in removed:
            chosen.append(known[name])
    if offset:
        chosen.append(known[TIME_OFFSET])
    return sorted(chosen, key=lambda u: u.precedence)


def calibration_key(robot: Robot, unknown: Unknown) -> str:
    """The ``[calibration]`` key of an estimate: a radius takes the name of its wheel's own
    radius parameter when it has one (a bare parameter no other wheel uses)."""
    if unknown.kind != "radius":
        return unknown.name
    wheel = robot.driven[unknown.wheel]
    radius = sp.sympify(wheel.radius)
    if radius.is_Symbol and any(p.symbol == radius for p in robot.parameters):
        users = [w for w in robot.wheels if sp.sympify(w.radius).has(radius)]
        others = [p for p in robot.parameters if p.symbol != radius]
        in_geometry = any(sp.sympify(e).has(radius) for w in robot.wheels
                          for e in (w.x, w.y, w.l, w.alpha, w.beta)) or any(
            sp.sympify(p.value).has(radius) for p in others)
        if len(users) == 1 and not in_geometry:
            return radius.name
    return unknown.name


def far_from_nominal(unknowns: list[Unknown], estimate: dict[str, float],
                     keys: dict[str, str] | None = None) -> list[str]:
    """The estimates no tolerance explains, each as "name value m (nominal value m)": a radius
    or length not positive or beyond ``ABSURD`` times its nominal value, a tracked body
    (``BODY``) farther from the base than ``ABSURD`` times the largest nominal length."""
    keys = keys or {}
    lengths = [u.nominal for u in unknowns if u.unit == "m" and u.kind in ("radius",
                                                                            "parameter")]
    size = max(lengths, default=0.0)
    out = []
    for u in unknowns:
        value = estimate[u.name]
        if u.unit != "m" or not math.isfinite(value):
            continue
        if u.kind in ("radius", "parameter") and u.nominal > 0:
            far = not (u.nominal / ABSURD <= value <= ABSURD * u.nominal)
        elif u.kind == "extrinsic" and size > 0:
            far = abs(value) > ABSURD * size
        else:
            far = False
        if far:
            out.append(f"{keys.get(u.name, u.name)} {value:.6g} m (nominal {u.nominal:g} m)")
    return out
