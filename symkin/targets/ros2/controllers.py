"""ROS 2 target: ``<robot>_ros2_controllers.yaml``, the parameters of the ros2_controllers
controller that drives the robot, for ROS 2 Jazzy, in the layout of controller_manager's
configuration files (``<controller>: ros__parameters: ...``).

The controller is chosen by the robot's structure, never by its name, and only where the
controller's kinematics are the robot's (at zero misalignment, checked numerically at the
nominal values):

* diff_drive_controller: the driven wheels are fixed, roll along the body x axis, as many on
  each side, one radius; one wheel a side on one axle (a differential drive), or several (a
  skid-steer, ``forward = "contact"``: ``wheel_separation`` is the geometric track T and
  ``wheel_separation_multiplier`` the contact model's effective-track factor chi of
  ``derivation.contact.effective_track``);
* mecanum_drive_controller: four driven Swedish wheels whose rolling rows are the controller's
  (v_FL = vx - vy - (lx + ly) omega, ...), one radius;
* omni_wheel_drive_controller: three or more driven omniwheels (gamma 0) on a circle about the
  origin, equally spaced, each rolling clockwise about the centre at positive speed (the
  controller's rows [sin t, -cos t, -R]);
* ackermann_steering_controller, tricycle_steering_controller, bicycle_steering_controller
  (steering_controllers_library): 2 / 1 / 1 steered wheels ahead of a fixed axle with 2 / 2 / 1
  driven fixed wheels; two steered wheels either independent or coupled by
  exact Ackermann geometry (the controller steers each to its exact-Ackermann angle);
* tricycle_controller: one steered wheel that is also the driven one, ahead of a passive fixed
  axle (the steering library drives only fixed traction wheels in Jazzy).

An axle off the origin along x is fine (the values are relative to it); the file then says
that the controller's odometry is the axle centre's motion, not the origin's.

Anything else raises ``TargetNotApplicable`` with the reason in one line. Values are the
nominal ones; a ``[calibration]`` value goes into the controller's multiplier (calibrated /
nominal) where it has one, else into the value itself; what no parameter can express (a
mounting misalignment) is stated in a comment. Parameter names and semantics were read from
ros2_controllers' generate_parameter_library files and sources (jazzy branch, 4.x), cited in the
output.
"""

from __future__ import annotations

import json
import math
import textwrap
from dataclasses import dataclass, field

import sympy as sp

from symkin.derivation.contact import effective_track
from symkin.derivation.model import KinematicModel
from symkin.derivation.wheels import rolling_row
from symkin.description.schema import ForwardRule, Robot, Wheel, WheelType
from symkin.targets.base import TargetNotApplicable
from symkin.targets.render import provenance, render_template

__all__ = ["render", "controller_for", "Controller", "DISTRIBUTION"]

DISTRIBUTION = "Jazzy"
REPOSITORY = "ros-controls/ros2_controllers"
WIDTH = 96  # comment lines are wrapped to this many columns
_EPS = 1e-9


# ---------------------------------------------------------------------------------------------
# what the file says


@dataclass(frozen=True)
class Line:
    """One line of the ``ros__parameters`` block: ``key: value  # comment`` at a depth below
    ``ros__parameters`` (0 = its direct children); a key without a value opens a mapping."""

    depth: int
    key: str
    value: str = ""
    comment: str = ""

    def text(self) -> str:
        out = "  " * (self.depth + 2) + self.key + ":" + (f" {self.value}" if self.value else "")
        return out + (f"  # {self.comment}" if self.comment else "")


@dataclass
class Controller:
    """The controller that drives a robot and the parameters symkin writes for it."""

    name: str  # the controller's name in controller_manager (its package's name)
    plugin: str  # pluginlib class, controller_manager's ``type``
    why: str  # the structure that matched, in words
    source: str  # the parameter definition file(s) in ros2_controllers
    since: str  # the ros2_controllers release for Jazzy that has these names
    added: bool = False  # ``since`` is the release that added the controller to Jazzy
    lines: list[Line] = field(default_factory=list)
    joints: list[str] = field(default_factory=list)  # every joint name written, in order
    notes: list[str] = field(default_factory=list)
    humble: str = ""  # how Humble's parameters differ, if they do


def _refuse(robot: Robot, why: str) -> TargetNotApplicable:
    return TargetNotApplicable(f"no ROS 2 controller drives {robot.name}: {why}")


def _number(value: float) -> str:
    """A float as YAML reads it back exactly (always with a '.', so every YAML 1.1 and 1.2
    loader takes it for a float)."""
    if value == 0:
        return "0.0"
    text = repr(float(value))
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return mantissa + (f"e{int(exponent):+03d}" if e else "")


def _string(text: str) -> str:
    return json.dumps(text)  # a JSON string is a YAML double-quoted scalar


def _strings(items: list[str]) -> str:
    return "[" + ", ".join(_string(t) for t in items) + "]"


def _g(value: float) -> str:
    return format(value, ".6g")


def _deg(angle: float) -> str:
    return f"{math.degrees(angle):.6g} deg"


# ---------------------------------------------------------------------------------------------
# values: nominal, calibrated, and where they come from


class _Values:
    """The robot's expressions at the nominal values (misalignments 0, for the structure), and
    with the calibration applied (nominal misalignments included); which calibrated parameters a
    written value used."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.nominal = robot.nominal()
        self.calibrated = robot.defaults()
        self.used: set[str] = set()

    def nom(self, expr: sp.Expr) -> float:
        return float(sp.sympify(expr).xreplace(self.nominal).evalf(30))

    def cal(self, expr: sp.Expr) -> float:
        return float(sp.sympify(expr).xreplace(self.calibrated).evalf(30))

    def calibrated_names(self, expr: sp.Expr) -> list[str]:
        names = sorted(s.name for s in sp.sympify(expr).free_symbols)
        self.used.update(names)
        return [n for n in names if n in self.robot.calibration]

    def source(self, expr: sp.Expr) -> str:
        """Which description parameters a value is: ``parameter L``, ``L + W``, ``0.13``."""
        expr = sp.expand(sp.sympify(expr))
        self.calibrated_names(expr)
        if expr.is_Symbol:
            return f"parameter {expr}"
        if not expr.free_symbols:
            shown = _g(float(expr)) if expr.is_Float or expr.is_Rational else sp.sstr(expr)
            return f"{shown} as written"
        return f"{sp.sstr(expr)} (parameters {', '.join(sorted(map(str, expr.free_symbols)))})"

    def value(self, expr: sp.Expr) -> tuple[float, str]:
        """The calibrated value of an expression and its comment's provenance."""
        cal = self.calibrated_names(expr)
        text = self.source(expr)
        if not cal:
            return self.nom(expr), f"{text}, nominal"
        given = ", ".join(f"{n} = {_g(self.cal(self.robot.parameter(n).symbol))}" for n in cal)
        return self.cal(expr), f"{text}, calibrated ({given}; nominal {_g(self.nom(expr))})"

    def ratio(self, expr: sp.Expr, what: str) -> tuple[float, str]:
        """calibrated / nominal of an expression, as a multiplier and its comment."""
        cal = self.calibrated_names(expr)
        text = f"1; calibrated / nominal {what}, {self.source(expr)}"
        if not cal:
            return 1.0, f"{text}: not calibrated"
        return (self.cal(expr) / self.nom(expr),
                f"{text}: {_g(self.cal(expr))} / {_g(self.nom(expr))} ({', '.join(cal)} "
                "calibrated)")


@dataclass(frozen=True)
class _Geometry:
    """A wheel at the nominal values, misalignment 0, steering 0: position, plane angle psi
    (positive speed moves the contact point along (sin psi, -cos psi)), radius, roller angle."""

    wheel: Wheel
    x: float
    y: float
    psi: float
    radius: float
    gamma: float


def _geometry(values: _Values, wheel: Wheel) -> _Geometry:
    return _Geometry(wheel, values.nom(wheel.x), values.nom(wheel.y),
                     values.nom(wheel.alpha + wheel.beta) % (2 * math.pi),
                     values.nom(wheel.radius), values.nom(wheel.gamma))


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= _EPS * max(1.0, abs(a), abs(b))


def _same_angle(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, 2 * math.pi)) <= _EPS


def _rolls_forward(robot: Robot, g: _Geometry, what: str) -> None:
    """A fixed or (at zero steering) steered wheel whose positive speed drives the robot along
    +x, as every ROS 2 drive controller assumes of a wheel joint."""
    if _same_angle(g.psi, math.pi / 2):
        return
    if _same_angle(g.psi, -math.pi / 2):
        raise _refuse(robot, f"wheel {g.wheel.name}'s positive speed drives the robot backward "
                      f"(its plane at {_deg(g.psi)}): {what} expects every wheel joint to drive "
                      "it forward (add pi to its beta, and turn its URDF joint axis round)")
    at = " at zero steering" if g.wheel.type is WheelType.STEERED else ""
    raise _refuse(robot, f"wheel {g.wheel.name} does not roll along the body x axis{at} (its "
                  f"plane at {_deg(g.psi)}, not 90 deg): not what {what} assumes")


def _joint(wheel: Wheel) -> str:
    return wheel.joint or f"{wheel.name}_joint"


def _steer_joint(wheel: Wheel) -> str:
    return wheel.steer_joint or f"{wheel.name}_steer_joint"


def _joint_comment(wheels: list[Wheel], steering: bool = False) -> str:
    given = [w.steer_joint if steering else w.joint for w in wheels]
    names = ", ".join(w.name for w in wheels)
    return f"wheel{'s' * (len(wheels) > 1)} {names}" + ("" if all(given) else ", ASSUMED names")


def _assumed_note(robot: Robot, controller: Controller) -> list[str]:
    """The joint names symkin made up, and how to give the real ones."""
    spin = [w.name for w in robot.wheels if w.joint is None and _joint(w) in controller.joints]
    steer = [w.name for w in robot.wheels
             if w.steer_joint is None and _steer_joint(w) in controller.joints]
    if not spin and not steer:
        return []
    parts = []
    if spin:
        parts.append(f"<wheel>_joint for {', '.join(spin)}")
    if steer:
        parts.append(f"<wheel>_steer_joint for {', '.join(steer)}")
    keys = 'joint = "..." (the spin joint)' + (' and steer_joint = "..."' if steer else "")
    return [f"Joint names ASSUMED ({'; '.join(parts)}): the description does not name these "
            f"URDF joints. Give them as {keys} in each [[wheels]] table; symkin import writes "
            "them from a URDF."]


# ---------------------------------------------------------------------------------------------
# matching


def controller_for(robot: Robot) -> Controller:
    """The controller of ros2_controllers (Jazzy) that drives ``robot``, with its parameters;
    raises TargetNotApplicable (one line: why none does)."""
    values = _Values(robot)
    swedish = [w for w in robot.driven if w.type is WheelType.SWEDISH]
    if robot.steered:
        controller = _steering(robot, values)
    elif swedish:
        controller = _swedish(robot, values)
    elif robot.driven:
        controller = _differential(robot, values)
    else:
        raise _refuse(robot, "it has no driven wheel")
    _check_joint_names(robot, controller)
    controller.notes[:0] = _assumed_note(robot, controller)
    controller.notes += _misalignment_notes(robot, values, controller)
    controller.notes += _passive_notes(robot, controller)
    unused = [k for k in robot.calibration
              if k not in values.used and robot.parameter(k).misalignment_of is None]
    if unused:
        controller.notes.append(
            f"Calibrated {', '.join(unused)} enter{'s' * (len(unused) == 1)} no parameter of "
            f"{controller.name}.")
    return controller


def _check_joint_names(robot: Robot, controller: Controller) -> None:
    """The joint names written (given or assumed) name distinct joints."""
    seen: dict[str, str] = {}
    for line in controller.lines:
        if not line.key.endswith(("_names", "_name")):
            continue
        for name in json.loads(line.value if line.value.startswith("[") else f"[{line.value}]"):
            if name in seen:
                raise _refuse(robot, f"the joint name {name!r} stands for two joints ("
                              f"{seen[name]} and {line.key}): name the wheels' URDF joints "
                              "with joint = \"...\" and steer_joint = \"...\"")
            seen[name] = line.key
    controller.joints = list(seen)


def _passive_notes(robot: Robot, controller: Controller) -> list[str]:
    passive = [w.name for w in robot.wheels if not w.driven and w.type in (WheelType.CASTOR,
                                                                           WheelType.SWEDISH)]
    if not passive:
        return []
    return [f"Passive wheels {', '.join(passive)} (castor or free Swedish) constrain nothing: "
            f"{controller.name} has no parameter for them."]


def _misalignment_notes(robot: Robot, values: _Values, controller: Controller) -> list[str]:
    """A mounting misalignment (nominal or calibrated) no controller parameter expresses."""
    notes = []
    for w in robot.wheels:
        if not w.driven and w.type in (WheelType.CASTOR, WheelType.SWEDISH):
            continue
        delta = values.cal(w.delta)
        if delta == 0:
            continue
        kind = "calibrated" if w.delta.name in robot.calibration else "nominal"
        if w.type is WheelType.STEERED:
            effect = (f"a steering offset of {w.name}: zero its steering joint at the wheel's "
                      "actual straight-ahead angle (hardware or URDF calibration) instead")
        else:
            effect = (f"the controller commands and integrates odometry as if wheel {w.name} "
                      "were aligned (symkin simulate --model contact shows the drift)")
        notes.append(f"Misalignment {w.delta.name} = {_deg(delta)} ({kind}): no parameter of "
                     f"{controller.name} expresses it; {effect}.")
    return notes


def _differential(robot: Robot, values: _Values) -> Controller:
    what = "diff_drive_controller"
    for w in robot.wheels:
        if not w.driven and w.type is WheelType.FIXED:
            raise _refuse(robot, f"wheel {w.name} is a passive fixed wheel: {what} drives robots "
                          "whose fixed wheels are all driven")
    driven = [_geometry(values, w) for w in robot.driven]
    for g in driven:
        _rolls_forward(robot, g, what)
        if _close(g.y, 0):
            raise _refuse(robot, f"wheel {g.wheel.name} is on the centre line (y = 0), on "
                          f"neither side of what {what} drives")
    left = [g for g in driven if g.y > 0]
    right = [g for g in driven if g.y < 0]
    if len(left) != len(right):
        raise _refuse(robot, f"{len(left)} driven wheel(s) on the left, {len(right)} on the "
                      f"right: {what} drives as many on each side")
    if any(not _close(g.radius, driven[0].radius) for g in driven):
        radii = ", ".join(_g(g.radius) for g in driven)
        raise _refuse(robot, f"the driven wheels' radii differ ({radii} m): {what} takes one "
                      "wheel_radius")
    n = len(left)
    offset_x = 0.0
    if n == 1:
        a, b = left[0], right[0]
        if not _close(a.x, b.x):
            raise _refuse(robot, f"wheels {a.wheel.name} and {b.wheel.name} are not on one axle "
                          f"(x = {_g(a.x)} and {_g(b.x)} m)")
        offset_x = a.x
        if not _close(a.y, -b.y):
            raise _refuse(robot, f"the axle centre is at y = {_g((a.y + b.y) / 2)} m: {what}'s "
                          "base frame is the axle centre; put the description's origin there")
        track, chi = sp.expand(a.wheel.y - b.wheel.y), sp.Integer(1)
        track_text = f"track, left wheel y - right wheel y = {values.source(track)}"
        kind = "a differential drive: two driven fixed wheels on one axle"
    else:
        found = effective_track(robot)
        if found is None:
            if robot.forward is not ForwardRule.CONTACT:
                raise _refuse(robot, f"{n} driven wheels a side turn by slipping, and {what}'s "
                              "wheel_separation_multiplier is the contact model's effective-track "
                              "factor chi: set forward = \"contact\" in [robot]")
            raise _refuse(robot, f"{n} driven wheels a side, but not the skid-steer layout whose "
                          "effective track the contact model gives (every wheel fixed and "
                          "driven, centred on the origin)")
        track, chi = found
        track_text = f"geometric track T = {values.source(track)} (effective_track)"
        kind = (f"a skid-steer: {n} driven fixed wheels on each side, every one rolling along x, "
                "the contact model's effective track")
    radius = driven[0].wheel.radius
    c = Controller(
        name=what, plugin="diff_drive_controller/DiffDriveController", why=kind,
        source="diff_drive_controller/src/diff_drive_controller_parameter.yaml",
        since="4.0.0",
        humble=("Humble: the same names; Humble also declares wheels_per_side (unused there, "
                f"removed for Jazzy by ros2_controllers #958), which would be {n}: the "
                "controller counts each side's names."))
    if not _close(offset_x, 0):
        c.notes.append(_axle_note(offset_x, "the axle's centre"))
    for side, wheels in (("left", left), ("right", right)):
        c.lines.append(Line(0, f"{side}_wheel_names", _strings([_joint(g.wheel) for g in wheels]),
                            "URDF joints, " + _joint_comment([g.wheel for g in wheels])))
    cal_track = values.calibrated_names(chi * track)
    c.lines.append(Line(0, "wheel_separation", _number(values.nom(track)),
                        f"m; {track_text}, nominal"
                        + (" (the calibration is in the multiplier)" if cal_track else "")))
    c.lines.append(Line(0, "wheel_radius", _number(values.nom(radius)),
                        f"m; {values.source(radius)}, nominal"))
    if n == 1:
        multiplier, text = values.ratio(track, "track")
    else:
        multiplier = values.cal(chi * track) / values.nom(track)
        text = (f"1; chi = {sp.sstr(chi)}, the contact model's effective-track factor "
                "(omega = (v_right - v_left) / (chi T), symkin show)")
        if cal_track:
            text += (f", x calibrated / nominal T: chi T / T_nominal = "
                     f"{_g(values.cal(chi * track))} / {_g(values.nom(track))} m "
                     f"({', '.join(cal_track)} calibrated; nominal chi {_g(values.nom(chi))})")
        else:
            text += ", nominal"
    c.lines.append(Line(0, "wheel_separation_multiplier", _number(multiplier), text))
    for side, wheels in (("left", left), ("right", right)):
        ratios = [values.cal(g.wheel.radius) / values.nom(g.wheel.radius) for g in wheels]
        names = values.calibrated_names(sum((g.wheel.radius for g in wheels), sp.Integer(0)))
        src = values.source(wheels[0].wheel.radius)
        if not names:
            text = f"1; calibrated / nominal radius of the {side} wheels, {src}: not calibrated"
        else:
            first = wheels[0].wheel.radius
            text = (f"1; calibrated / nominal radius of the {side} wheels, {src}: "
                    f"{_g(values.cal(first))} / {_g(values.nom(first))} ({', '.join(names)} "
                    "calibrated)")
            if len(set(ratios)) > 1:
                text += " (the mean: their calibrated radii differ)"
        c.lines.append(Line(0, f"{side}_wheel_radius_multiplier",
                            _number(sum(ratios) / len(ratios)), text))
    return c


def _swedish(robot: Robot, values: _Values) -> Controller:
    driven = [_geometry(values, w) for w in robot.driven]
    others = [g.wheel.name for g in driven if g.wheel.type is not WheelType.SWEDISH]
    if others:
        raise _refuse(robot, f"it mixes driven Swedish wheels with driven {', '.join(others)}")
    for w in robot.wheels:
        if not w.driven and w.type is WheelType.FIXED:
            raise _refuse(robot, f"wheel {w.name} is a passive fixed wheel beside Swedish ones")
    if any(not _close(g.radius, driven[0].radius) for g in driven):
        raise _refuse(robot, "the driven wheels' radii differ "
                      f"({', '.join(_g(g.radius) for g in driven)} m): the Swedish-wheel "
                      "controllers take one wheel radius")
    if len(driven) == 4 and all(_close(abs(g.gamma), math.pi / 4) for g in driven):
        return _mecanum(robot, values, driven)
    if len(driven) >= 3 and all(_close(g.gamma, 0) for g in driven):
        return _omni(robot, values, driven)
    rollers = ", ".join(_deg(g.gamma) for g in driven)
    raise _refuse(robot, f"{len(driven)} driven Swedish wheels with rollers at {rollers}: neither "
                  "mecanum_drive_controller (four wheels, rollers at 45 deg) nor "
                  "omni_wheel_drive_controller (three or more omniwheels, rollers at 0) fits")


def _row_text(a: float, b: float, c: float) -> str:
    def term(k: float, s: str, first: bool) -> str:
        sign = "-" if k < 0 else ("" if first else "+")
        mag = abs(k)
        return f"{sign}{'' if _close(mag, 1) else _g(mag) + ' '}{s}"
    return " ".join([term(a, "vx", True), term(b, "vy", False), term(c, "omega", False)])


# mecanum_drive_controller's wheels, in its order (front left, front right, rear right, rear
# left), by the signs of their position, and its rows [vx, vy, omega / (lx + ly)] times r
# (mecanum_drive_controller.cpp, update_and_write_commands)
_MECANUM = (("front_left", 1, 1, (1, -1, -1)), ("front_right", 1, -1, (1, 1, 1)),
            ("rear_right", -1, -1, (1, -1, 1)), ("rear_left", -1, 1, (1, 1, -1)))


def _mecanum(robot: Robot, values: _Values, driven: list[_Geometry]) -> Controller:
    what = "mecanum_drive_controller"
    corners: dict[str, _Geometry] = {}
    for g in driven:
        if _close(g.x, 0) or _close(g.y, 0):
            raise _refuse(robot, f"wheel {g.wheel.name} is on an axis of the body frame, not at "
                          f"a corner as {what} assumes")
        corner = next(name for name, sx, sy, _ in _MECANUM
                      if math.copysign(1, g.x) == sx and math.copysign(1, g.y) == sy)
        if corner in corners:
            raise _refuse(robot, f"wheels {corners[corner].wheel.name} and {g.wheel.name} are "
                          f"both at the {corner.replace('_', ' ')} corner")
        corners[corner] = g
    front_left = corners["front_left"]
    k_expr = sp.expand(front_left.wheel.x + front_left.wheel.y)
    k = values.nom(k_expr)
    for name, _, _, row in _MECANUM:
        g = corners[name]
        got = [values.nom(e) for e in rolling_row(g.wheel, misaligned=False)]
        want = [row[0], row[1], row[2] * k]
        if not all(_close(a, b) for a, b in zip(got, want)):
            raise _refuse(robot, f"wheel {g.wheel.name} gives v = {_row_text(*got)}, where {what}"
                          f"'s {name.replace('_', ' ')} wheel gives v = {_row_text(*want)} "
                          "(lx + ly from the front-left wheel): its rollers or its spin "
                          "direction are the other way round")
    c = Controller(
        name=what, plugin="mecanum_drive_controller/MecanumDriveController",
        why=("four driven mecanum wheels (rollers at 45 deg), one at each corner, whose rolling "
             "rows are the controller's (v_front_left = vx - vy - (lx + ly) omega and so on)"),
        source="mecanum_drive_controller/src/mecanum_drive_controller.yaml",
        since="4.17.0", added=True)
    for name, _, _, _ in _MECANUM:
        w = corners[name].wheel
        c.lines.append(Line(0, f"{name}_wheel_command_joint_name", _string(_joint(w)),
                            f"URDF joint, {_joint_comment([w])}"))
    c.lines.append(Line(0, "kinematics"))
    c.lines.append(Line(1, "base_frame_offset"))
    for key, unit in (("x", "m"), ("y", "m"), ("theta", "rad")):
        c.lines.append(Line(2, key, "0.0", f"{unit}; none: the rows above are about the "
                            "description's origin, at the nominal values"))
    radius, text = values.value(front_left.wheel.radius)
    c.lines.append(Line(1, "wheels_radius", _number(radius), f"m; {text}"))
    value, text = values.value(k_expr)
    c.lines.append(Line(1, "sum_of_robot_center_projection_on_X_Y_axis", _number(value),
                        f"m; lx + ly, x + y of the front-left wheel = {text}"))
    return c


def _omni(robot: Robot, values: _Values, driven: list[_Geometry]) -> Controller:
    what = "omni_wheel_drive_controller"
    first = driven[0]
    radius = math.hypot(first.x, first.y)
    for g in driven:
        if not _close(math.hypot(g.x, g.y), radius):
            raise _refuse(robot, f"the omniwheels are not on one circle about the origin ("
                          f"{', '.join(_g(math.hypot(h.x, h.y)) for h in driven)} m): {what} "
                          "takes one robot_radius")
        angle = math.atan2(g.y, g.x)
        if _same_angle(g.psi, angle + math.pi):
            raise _refuse(robot, f"wheel {g.wheel.name} turns the robot counter-clockwise at "
                          f"positive speed (beta = pi), where {what}'s wheels turn it clockwise "
                          "(its rows [sin t, -cos t, -R]): describe the wheels with beta = 0 and "
                          "turn their URDF joint axes round")
        if not _same_angle(g.psi, angle):
            raise _refuse(robot, f"wheel {g.wheel.name} is not tangential to the circle of the "
                          f"wheels (beta = {_deg(g.psi - angle)}, not 0): not what {what} "
                          "assumes")
    offset = math.atan2(first.y, first.x)
    step = 2 * math.pi / len(driven)
    ordered = sorted(driven, key=lambda g: (math.atan2(g.y, g.x) - offset) % (2 * math.pi))
    for i, g in enumerate(ordered):
        if not _same_angle(math.atan2(g.y, g.x), offset + i * step):
            angles = ", ".join(_deg(math.atan2(h.y, h.x)) for h in ordered)
            raise _refuse(robot, f"the omniwheels are not equally spaced ({angles}): {what} "
                          f"assumes {_deg(step)} between neighbours")
    c = Controller(
        name=what, plugin="omni_wheel_drive_controller/OmniWheelDriveController",
        why=(f"{len(driven)} driven omniwheels (rollers at 0) equally spaced on a circle about "
             "the origin, each rolling clockwise about the centre at positive speed"),
        source="omni_wheel_drive_controller/src/omni_wheel_drive_controller_parameters.yaml",
        since="4.30.0", added=True)
    c.lines.append(Line(0, "wheel_names", _strings([_joint(g.wheel) for g in ordered]),
                        "URDF joints anticlockwise from the wheel at wheel_offset, "
                        + _joint_comment([g.wheel for g in ordered])))
    alpha = sp.expand(first.wheel.alpha)
    c.lines.append(Line(0, "wheel_offset", _number(math.remainder(offset, 2 * math.pi)),
                        f"rad; polar angle of wheel {first.wheel.name} = {values.source(alpha)}, "
                        "nominal"))
    value, text = values.value(first.wheel.l)
    c.lines.append(Line(0, "robot_radius", _number(value), f"m; the wheels' distance from the "
                        f"origin, {text}"))
    value, text = values.value(first.wheel.radius)
    c.lines.append(Line(0, "wheel_radius", _number(value), f"m; {text}"))
    return c


_STEERING_HUMBLE = ("Jazzy before ros2_controllers 4.24.0 and Humble: rear_wheels_names and "
                    "front_wheels_names with front_steering: true in place of "
                    "traction_joints_names and steering_joints_names{extra} (renamed by "
                    "ros2_controllers #1166; the old names still work, deprecated, in Jazzy "
                    "4.24 and later).")


def _steering(robot: Robot, values: _Values) -> Controller:
    steered = [_geometry(values, w) for w in robot.steered]
    fixed = [_geometry(values, w) for w in robot.wheels if w.type is WheelType.FIXED]
    swedish = [w.name for w in robot.driven if w.type is WheelType.SWEDISH]
    if swedish:
        raise _refuse(robot, f"it mixes steered wheels with driven Swedish {', '.join(swedish)}")
    reversed_ = [g.wheel.steer_joint for g in steered if g.wheel.steer_joint_reversed]
    if reversed_:
        raise _refuse(robot, f"its steering joint {reversed_[0]} turns about -z (a positive "
                      "position turns the wheel clockwise), and the steering controllers "
                      "command counter-clockwise positive angles (REP-103) with no parameter to "
                      "flip a joint: turn the joint's axis round in the URDF")
    if not fixed:
        kind = "a swerve drive" if all(g.wheel.driven for g in steered) else "no fixed axle"
        raise _refuse(robot, f"every wheel is steered ({len(steered)} steered, "
                      f"{sum(g.wheel.driven for g in steered)} driven: {kind}): the steering "
                      "controllers of ros2_controllers (Jazzy) need a fixed axle, and it has no "
                      "controller for independently steered wheels")
    what = "the steering controllers"
    for g in fixed:
        _rolls_forward(robot, g, what)
        if not _close(g.x, fixed[0].x):
            raise _refuse(robot, f"the fixed wheels are not on one axle (x = "
                          f"{', '.join(_g(h.x) for h in fixed)} m): {what} take one fixed axle")
    axle = fixed[0].wheel.x  # the controllers' base frame is the centre of the fixed axle
    ys = sorted(g.y for g in fixed)
    if not ((len(fixed) == 1 and _close(ys[0], 0))
            or (len(fixed) == 2 and _close(ys[0], -ys[1]) and not _close(ys[1], 0))):
        raise _refuse(robot, f"{len(fixed)} fixed wheel(s) at y = "
                      f"{', '.join(_g(y) for y in ys)} m: {what} take one fixed wheel on the "
                      "centre line or two, one each side of it")
    for g in steered:
        if g.wheel.coupling is not None:
            zero = {s: sp.Integer(0) for s in g.wheel.coupling.free_symbols
                    if s in robot.steer_inputs}
            if not _close(values.nom(g.wheel.coupling.xreplace(zero)), 0):
                raise _refuse(robot, f"wheel {g.wheel.name} is not straight when its steering "
                              "input is 0")
        _rolls_forward(robot, g, what)
        if not (g.x > fixed[0].x and _close(g.x, steered[0].x)):
            raise _refuse(robot, f"the steered wheels are not on one axle ahead of the fixed "
                          f"one (x = {', '.join(_g(h.x) for h in steered)} m)")
    traction_steered = [g for g in steered if g.wheel.driven]
    traction_fixed = [g for g in fixed if g.wheel.driven]
    found = None
    if len(steered) == 1 and traction_steered and not traction_fixed:
        found = _tricycle_controller(robot, values, steered[0], axle)
    elif not traction_steered and len(traction_fixed) == len(fixed):
        if len(steered) == 1 and _close(steered[0].y, 0):
            found = (_tricycle_steering(robot, values, steered[0], fixed, axle)
                     if len(fixed) == 2 else
                     _bicycle_steering(robot, values, steered[0], fixed[0], axle))
        elif len(steered) == 2 and len(fixed) == 2:
            found = _ackermann_steering(robot, values, steered, fixed, axle)
    if found is not None:
        if not _close(fixed[0].x, 0):
            found.notes.append(_axle_note(fixed[0].x, "the fixed axle's centre"))
        return found
    layout = (f"{len(steered)} steered wheel(s) ({len(traction_steered)} driven, at y = "
              f"{', '.join(_g(g.y) for g in steered)} m) and {len(fixed)} fixed "
              f"({len(traction_fixed)} driven)")
    raise _refuse(robot, f"{layout}: not the joint layout of a steering controller (bicycle: 1 "
                  "steered + 1 traction, tricycle: 1 steered + 2 traction, ackermann: 2 steered + "
                  "2 traction, on the centre line and axles; tricycle_controller: 1 steered "
                  "traction wheel)")


def _sides(fixed: list[_Geometry]) -> tuple[_Geometry, _Geometry]:
    """(right, left) of two fixed wheels: the order the steering controllers expect."""
    right, left = sorted(fixed, key=lambda g: g.y)
    return right, left


def _traction_radius(robot: Robot, values: _Values, wheels: list[_Geometry]) -> tuple[float, str]:
    if any(not _close(g.radius, wheels[0].radius) for g in wheels):
        raise _refuse(robot, f"the traction wheels' radii differ "
                      f"({', '.join(_g(g.radius) for g in wheels)} m): the steering controllers "
                      "take one traction wheel radius")
    return values.value(wheels[0].wheel.radius)


def _steering_lines(c: Controller, traction: list[Wheel], steering: list[Wheel],
                    order: str) -> None:
    c.lines.append(Line(0, "traction_joints_names", _strings([_joint(w) for w in traction]),
                        f"URDF joints of the driven fixed wheels{order}, "
                        + _joint_comment(traction)))
    c.lines.append(Line(0, "steering_joints_names",
                        _strings([_steer_joint(w) for w in steering]),
                        f"URDF steering joints{order if len(steering) > 1 else ''}, "
                        + _joint_comment(steering, steering=True)))


def _axle_note(x: float, what: str) -> str:
    return (f"The controller's odometry is the motion of {what}, {_g(abs(x))} m "
            f"{'ahead of' if x > 0 else 'behind'} this description's origin: a base frame "
            "there (or a static transform to it) is what the controller reports.")


def _wheelbase(c: Controller, values: _Values, front: Wheel, axle: sp.Expr) -> None:
    value, text = values.value(sp.expand(front.x - axle))
    c.lines.append(Line(0, "wheelbase", _number(value), f"m; from the fixed axle to the "
                        f"steered wheel{'s' if c.name.startswith('ackermann') else ''}: x "
                        f"difference = {text}"))


def _limit_note(robot: Robot, values: _Values, c: Controller) -> None:
    limits = [f"{s.name} +-{_deg(values.nom(limit))}" for s, limit in robot.steer_limits.items()
              if limit is not None]
    if limits:
        c.notes.append(f"Steering limits (input {', '.join(limits)}): {c.name} has no "
                       "parameter for them; set them as the steering joints' limits.")


def _library_controller(kind: str, why: str, humble: str) -> Controller:
    """A controller of steering_controllers_library (``kind``: ackermann, tricycle, bicycle)."""
    name = f"{kind}_steering_controller"
    return Controller(
        name=name, plugin=f"{name}/{kind.capitalize()}SteeringController", why=why,
        source=("steering_controllers_library/src/steering_controllers_library.yaml and "
                f"{name}/src/{name}.yaml"),
        since="4.24.0", humble=_STEERING_HUMBLE.format(extra=humble))


def _library_notes(robot: Robot, values: _Values, c: Controller) -> Controller:
    c.notes.append("Steering joints: a positive position turns the robot towards +z (REP-103), "
                   "as symkin's steering angles do; the controller commands traction joints in "
                   "rad/s (speed / radius).")
    _limit_note(robot, values, c)
    return c


def _radius(c: Controller, key: str, value_text: tuple[float, str]) -> None:
    c.lines.append(Line(0, key, _number(value_text[0]), f"m; {value_text[1]}"))


def _tricycle_steering(robot: Robot, values: _Values, front: _Geometry,
                       fixed: list[_Geometry], axle: sp.Expr) -> Controller:
    right, left = _sides(fixed)
    c = _library_controller(
        "tricycle", ("one steered, not driven, wheel on the centre line ahead of two driven fixed "
                     "wheels on one axle: two traction joints and one steering "
                     "joint"),
        ", wheel_track for traction_track_width and rear_wheels_radius for "
        "traction_wheels_radius")
    _steering_lines(c, [right.wheel, left.wheel], [front.wheel], ", right then left")
    _wheelbase(c, values, front.wheel, axle)
    value, text = values.value(sp.expand(left.wheel.y - right.wheel.y))
    c.lines.append(Line(0, "traction_track_width", _number(value),
                        f"m; left wheel y - right wheel y = {text}"))
    _radius(c, "traction_wheels_radius", _traction_radius(robot, values, fixed))
    return _library_notes(robot, values, c)


def _bicycle_steering(robot: Robot, values: _Values, front: _Geometry,
                      rear: _Geometry, axle: sp.Expr) -> Controller:
    c = _library_controller(
        "bicycle", ("one steered, not driven, wheel on the centre line ahead of one driven fixed "
                    "wheel: one traction joint and one steering joint"),
        ", and rear_wheel_radius for traction_wheel_radius")
    _steering_lines(c, [rear.wheel], [front.wheel], "")
    _wheelbase(c, values, front.wheel, axle)
    _radius(c, "traction_wheel_radius", values.value(rear.wheel.radius))
    return _library_notes(robot, values, c)


def _ackermann_steering(robot: Robot, values: _Values, steered: list[_Geometry],
                        fixed: list[_Geometry], axle: sp.Expr) -> Controller:
    right, left = _sides(fixed)
    front_right, front_left = _sides(steered)
    if not (_close(front_left.y, -front_right.y) and front_left.y > 0):
        raise _refuse(robot, f"the steered wheels are not one each side of the centre line, "
                      f"symmetric (y = {_g(front_left.y)}, {_g(front_right.y)} m)")
    couplings = [g.wheel.coupling for g in steered]
    if all(cp is not None for cp in couplings):
        _require_exact_ackermann(robot, values, front_left, front_right, fixed[0].x)
        how = "coupled to one steering input by exact Ackermann geometry (verified)"
    elif all(cp is None for cp in couplings):
        how = "each on its own steering input"
    else:
        raise _refuse(robot, "one steered wheel follows a coupling and the other its own input")
    c = _library_controller(
        "ackermann", (f"two steered, not driven, wheels on a front axle, {how}, ahead of two "
                      "driven fixed wheels on one axle: two traction and two "
                      "steering joints"),
        ", rear_wheel_track and front_wheel_track for traction_track_width and "
        "steering_track_width, and rear_wheels_radius for traction_wheels_radius")
    _steering_lines(c, [right.wheel, left.wheel], [front_right.wheel, front_left.wheel],
                    ", right then left")
    _wheelbase(c, values, front_left.wheel, axle)
    value, text = values.value(sp.expand(left.wheel.y - right.wheel.y))
    c.lines.append(Line(0, "traction_track_width", _number(value),
                        f"m; rear left wheel y - rear right wheel y = {text}"))
    value, text = values.value(sp.expand(front_left.wheel.y - front_right.wheel.y))
    c.lines.append(Line(0, "steering_track_width", _number(value),
                        f"m; front left wheel y - front right wheel y = {text}"))
    _radius(c, "traction_wheels_radius", _traction_radius(robot, values, fixed))
    c.notes.append("The controller steers each front wheel to its exact-Ackermann angle "
                   "(steering_odometry.cpp, get_commands), which is this description's "
                   "geometry.")
    return _library_notes(robot, values, c)


def _require_exact_ackermann(robot: Robot, values: _Values, left: _Geometry,
                             right: _Geometry, axle_x: float) -> None:
    """Both coupled wheels' axles meet the fixed axle's line (x = axle_x) at one point, for
    steering inputs across their range: the geometry ackermann_steering_controller commands."""
    inputs = [s for s in robot.steering
              if all(g.wheel.coupling.has(s.symbol) for g in (left, right))]
    if len(inputs) != 1 or any(len(g.wheel.coupling.free_symbols & set(robot.steer_inputs)) != 1
                               for g in (left, right)):
        raise _refuse(robot, "its steered wheels do not follow one common steering input")
    (steer,) = inputs
    limit = values.nom(steer.limit) if steer.limit is not None else math.radians(30)
    for fraction in (-0.9, -0.5, -0.2, 0.2, 0.5, 0.9):
        sigma = fraction * limit
        crossings = []
        for g in (left, right):
            angle = values.nom(g.wheel.coupling.xreplace({steer.symbol: sp.Float(sigma, 30)}))
            tangent = math.tan(angle)
            crossings.append(g.y + (g.x - axle_x) / tangent if abs(tangent) > _EPS
                             else math.inf)
        if not (math.isfinite(crossings[0]) and _close(crossings[0], crossings[1])):
            raise _refuse(robot, f"its steered wheels' coupling is not exact Ackermann (at "
                          f"{steer.name} = {_deg(sigma)} their axles cross the fixed axle's line "
                          f"{_g(abs(crossings[0] - crossings[1]))} m apart): "
                          "ackermann_steering_controller steers each wheel to its "
                          "exact-Ackermann angle")


def _tricycle_controller(robot: Robot, values: _Values, front: _Geometry,
                         axle: sp.Expr) -> Controller:
    if not _close(front.y, 0):
        raise _refuse(robot, f"the steered driven wheel is off the centre line (y = "
                      f"{_g(front.y)} m): tricycle_controller assumes it on the centre line")
    c = Controller(
        name="tricycle_controller", plugin="tricycle_controller/TricycleController",
        why=("one steered wheel that is also the driven one, on the centre line ahead of a "
             "passive fixed axle (a front-drive bicycle); "
             "bicycle_steering_controller and tricycle_steering_controller drive fixed traction "
             "wheels only in Jazzy (their traction speed v / r is a rear wheel's)"),
        source="tricycle_controller/src/tricycle_controller_parameter.yaml",
        since="4.0.0")
    w = front.wheel
    c.lines.append(Line(0, "traction_joint_name", _string(_joint(w)),
                        f"URDF joint that drives the steered wheel, {_joint_comment([w])}"))
    c.lines.append(Line(0, "steering_joint_name", _string(_steer_joint(w)),
                        "URDF joint that steers it, " + _joint_comment([w], steering=True)))
    value, text = values.value(sp.expand(w.x - axle))
    c.lines.append(Line(0, "wheelbase", _number(value),
                        f"m; from the fixed axle to the steered wheel: x difference = {text}"))
    value, text = values.value(w.radius)
    c.lines.append(Line(0, "wheel_radius", _number(value),
                        f"m; radius of the steered driven wheel = {text}"))
    if w.steer_limit is not None and w.steer is not None:
        c.lines.append(Line(0, "steering"))
        value, text = values.value(w.steer_limit)
        c.lines.append(Line(1, "max_position", _number(value), f"rad; steer_limit of wheel "
                            f"{w.name}, {_deg(value)} = {text}; both directions"))
    c.notes.append("The controller commands the traction joint at v / (r cos(steering)) rad/s "
                   "and the steering joint at atan(omega wheelbase / v), positive towards +z "
                   "(REP-103), as symkin's steering angle (tricycle_controller.cpp, "
                   "twist_to_ackermann).")
    return c


# ---------------------------------------------------------------------------------------------
# the file


def _header(model: KinematicModel, c: Controller) -> list[str]:
    """The preamble's comment lines after the provenance: paragraphs wrapped, snippets as is."""
    robot = model.robot
    added = ", the release that added it" if c.added else ""
    paragraphs: list[str | list[str]] = [
        f"Controller: {c.plugin}, chosen by the robot's structure: {c.why}.",
        f"Parameter names, units and joint order as in {c.source} of ros2_controllers "
        f"(github.com/{REPOSITORY}, branch jazzy): ROS 2 {DISTRIBUTION}, ros2_controllers "
        f"{c.since} or later{added}.",
    ]
    if c.humble:
        paragraphs.append(c.humble)
    paragraphs.append("Register the controller in controller_manager's parameters:")
    paragraphs.append(["  controller_manager:", "    ros__parameters:", f"      {c.name}:",
                       f"        type: {c.plugin}"])
    if robot.calibration:
        given = ", ".join(f"{k} = " + (_deg(float(v)) if robot.parameter(k).unit == "rad"
                                        else f"{_g(float(v))} {robot.parameter(k).unit}")
                          for k, v in robot.calibration.items())
        paragraphs.append(f"Calibration applied: {given}. Calibrated from "
                          f"{robot.calibrated_from}.")
    paragraphs += c.notes
    lines: list[str] = []
    for i, text in enumerate(paragraphs):
        if isinstance(text, list):
            lines += text
            continue
        if i:
            lines.append("")
        lines += textwrap.wrap(text, WIDTH - 2, break_long_words=False, break_on_hyphens=False)
    return lines


def render(model: KinematicModel) -> list[tuple[str, str]]:
    """[(file name, text)] of the controller's parameters; TargetNotApplicable if no
    controller of ros2_controllers drives the robot."""
    controller = controller_for(model.robot)
    info = provenance(model)
    return [render_template(
        "ros2", "ROBOT_ros2_controllers.yaml.jinja", model.robot.name,
        info=info, title=model.robot.title, robot=model.robot.name, source=info["source"],
        distribution=DISTRIBUTION, controller=controller, header=_header(model, controller),
        lines=[line.text() for line in controller.lines],
    )]

