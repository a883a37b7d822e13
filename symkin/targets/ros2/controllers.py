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

import sympy as sp

from symkin.derivation.contact import effective_track, layout_centre
from symkin.derivation.wheels import rolling_row
from symkin.description.schema import ForwardRule, Robot, Wheel
from symkin.targets.ros2.steering import _steering
from symkin.targets.ros2.values import (
    Controller,
    Line,
    _axle_note,
    _close,
    _deg,
    _g,
    _Geometry,
    _geometry,
    _joint,
    _joint_comment,
    _number,
    _refuse,
    _rolls_forward,
    _same_angle,
    _steer_joint,
    _string,
    _strings,
    _Values,
)

__all__ = ["controller_for"]


def _assumed_note(robot: Robot, controller: Controller) -> list[str]:
    """The joint names symkin made up, and how to give the real ones."""
    spin = [w.name for w in robot.wheels if w.joint is None and _joint(w) in controller.joints
            and _joint(w) != w.steer_joint]  # a wheel with no spin joint of its own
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
    swedish = [w for w in robot.driven if w.kind.has_rollers]
    if robot.steered:
        controller = _steering(robot, values)
    elif swedish:
        controller = _swedish(robot, values)
    elif robot.driven:
        controller = _differential(robot, values)
    else:
        raise _refuse(robot, "it has no driven wheel")
    _check_joint_names(robot, controller)
    frame = robot.base_frame
    controller.lines += [
        Line(0, "base_frame_id", _string(frame or "base_link"),
             "the description's base_frame (the URDF link of its origin)" if frame else
             "the controller's default: the description names no base_frame"),
        Line(0, "odom_frame_id", _string("odom"), "REP-105's odometry frame")]
    controller.notes[:0] = _assumed_note(robot, controller)
    geared = [f"{_joint(w)} {_g(w.transmission_reduction)}" for w in robot.driven
              if w.transmission_reduction is not None]
    if geared:
        controller.notes.append(
            f"Transmissions (actuator turns per wheel turn, the URDF's; negative: the actuator "
            f"turns the other way): {', '.join(geared)}. The controller commands the joints in "
            "the wheels' own rad/s; ros2_control's transmission interface turns them into "
            "actuator speeds (a hardware interface that ignores transmissions must multiply "
            "by the reduction itself).")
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


def _inert(wheel: Wheel) -> bool:
    """A passive wheel without a sliding row (a castor, a free Swedish wheel): it constrains
    nothing (only a driven wheel has a rolling row)."""
    return not wheel.driven and not wheel.kind.slides


def _passive_notes(robot: Robot, controller: Controller) -> list[str]:
    passive = [w.name for w in robot.wheels if _inert(w)]
    if not passive:
        return []
    return [f"Passive wheels {', '.join(passive)} (castor or free Swedish) constrain nothing: "
            f"{controller.name} has no parameter for them."]


def _misalignment_notes(robot: Robot, values: _Values, controller: Controller) -> list[str]:
    """A mounting misalignment (nominal or calibrated) no controller parameter expresses."""
    notes = []
    for w in robot.wheels:
        if _inert(w):
            continue
        delta = values.cal(w.delta)
        if delta == 0:
            continue
        kind = "calibrated" if w.delta.name in robot.calibration else "nominal"
        if w.kind.steers:
            effect = (f"a steering offset of {w.name}: zero its steering joint at the wheel's "
                      "actual straight-ahead angle (hardware or URDF calibration) instead")
        else:
            effect = (f"the controller commands and integrates odometry as if wheel {w.name} "
                      "were aligned (symkin simulate --model contact shows the drift)")
        notes.append(f"Misalignment {w.delta.name} = {_deg(delta)} ({kind}): no parameter of "
                     f"{controller.name} expresses it; {effect}.")
    return notes


SKID_TOLERANCE = 0.01  # a skid-steer's wheel centre this close to the origin (of the
# wheelbase and track) is taken as centred: drawings and CAD leave millimetres of asymmetry


def _near_centred(robot: Robot, values: _Values) -> tuple[float, float] | None:
    """(x, y) of the wheels' centre (m) when it is off the origin by at most SKID_TOLERANCE of
    the wheelbase (along x) and of the track (along y); None when further off, or when the
    layout is not a skid-steer's at all."""
    if effective_track(robot, centred=True) is None:
        return None
    cx, cy = (values.nom(e) for e in layout_centre(robot))
    xs = [values.nom(w.x) for w in robot.wheels]
    ys = [values.nom(w.y) for w in robot.wheels]
    base, track = max(xs) - min(xs), max(ys) - min(ys)
    if abs(cx) <= SKID_TOLERANCE * base and abs(cy) <= SKID_TOLERANCE * track:
        return cx, cy
    raise _refuse(robot, f"the wheels' centre is at x = {cx:+.4g} m, y = {cy:+.4g} m, beyond "
                  f"{SKID_TOLERANCE:.0%} of the wheelbase ({base:.4g} m) and track "
                  f"({track:.4g} m) from the origin: diff_drive_controller's skid-steer "
                  "odometry is the centre's; put the description's origin there")


def _differential(robot: Robot, values: _Values) -> Controller:
    what = "diff_drive_controller"
    for w in robot.wheels:
        if not w.driven and w.kind.fixed_axle:
            raise _refuse(robot, f"wheel {w.name} is a passive fixed wheel: {what} drives robots "
                          "whose fixed wheels are all driven")
    driven = [_geometry(values, w) for w in robot.driven]
    for g in driven:
        _rolls_forward(robot, g, what, driven)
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
    c_notes: list[str] = []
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
        offset = _near_centred(robot, values) if found is None else None
        if offset is not None:
            found = effective_track(robot, centred=True)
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
        if offset is not None:
            offset_x, offset_y = offset
            note = (f"The wheels' centre is at x = {offset_x * 1e3:+.3g} mm, y = "
                    f"{offset_y * 1e3:+.3g} mm from the description's origin (within "
                    f"{SKID_TOLERANCE:.0%} of the wheelbase and track, an asymmetry of the "
                    "layout): wheel_separation and its multiplier are those of the layout "
                    "about that centre, whose motion the controller's odometry reports.")
            c_notes.append(note)
        kind = (f"a skid-steer: {n} driven fixed wheels on each side, every one rolling along x, "
                "the contact model's effective track")
    radius = driven[0].wheel.radius
    c = Controller(
        name=what, plugin="diff_drive_controller/DiffDriveController", why=kind,
        source="diff_drive_controller/src/diff_drive_controller_parameter.yaml",
        since="4.0.0",
        humble=("Humble: the same names; Humble also declares wheels_per_side (unused there, "
                f"removed for Jazzy by ros2_controllers #958), which would be {n}: the "
                "controller counts each side's names."),
        humble_lines=[Line(0, "wheels_per_side", str(n), "Humble only (unused there)")])
    if not _close(offset_x, 0):
        c.notes.append(_axle_note(offset_x, "the axle's centre"))
    c.notes += c_notes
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
    _twist_limits(c, values, driven, values.nom(chi * track))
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


def _twist_limits(c: Controller, values: _Values, driven: list[_Geometry],
                  separation: float) -> None:
    """diff_drive_controller's linear.x and angular.z velocity limits from the driven joints'
    velocity limits (rad/s): |v| <= r w_max (turning on the spot: |omega| <= 2 r w_max /
    separation, the effective track for a skid-steer), when every driven joint has one."""
    rates = [g.wheel.spin_rate_limit for g in driven]
    if any(rate is None for rate in rates):
        return
    rate, radius = min(rates), values.nom(driven[0].wheel.radius)
    source = f"the driven joints' velocity limit {_g(rate)} rad/s (spin_rate_limit)"
    for axis, key, limit, how in (("linear", "x", radius * rate, "m/s; r w_max, "),
                                  ("angular", "z", 2 * radius * rate / separation,
                                   "rad/s; 2 r w_max / separation, ")):
        c.lines += [Line(0, axis), Line(1, key),
                    Line(2, "has_velocity_limits", "true"),
                    Line(2, "max_velocity", _number(limit), how + source),
                    Line(2, "min_velocity", _number(-limit), "the same backwards")]


def _swedish(robot: Robot, values: _Values) -> Controller:
    driven = [_geometry(values, w) for w in robot.driven]
    others = [g.wheel.name for g in driven if not g.wheel.kind.has_rollers]
    if others:
        raise _refuse(robot, f"it mixes driven Swedish wheels with driven {', '.join(others)}")
    for w in robot.wheels:
        if not w.driven and w.kind.fixed_axle:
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
            backward = all(_close(-a, b) for a, b in zip(got, want))
            why = ("it rolls backward for a positive speed (its joint's axis points to the "
                   "right, -y): turn the joint's axis round in the URDF" if backward else
                   "its rollers or its spin direction are the other way round")
            raise _refuse(robot, f"wheel {g.wheel.name} gives v = {_row_text(*got)}, where {what}"
                          f"'s {name.replace('_', ' ')} wheel gives v = {_row_text(*want)} "
                          f"(lx + ly from the front-left wheel): {why}")
    c = Controller(
        name=what, plugin="mecanum_drive_controller/MecanumDriveController", humble_verified=False,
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
        humble_verified=False,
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
