"""The steering controllers of ros2_controllers: ackermann_steering_controller,
tricycle_steering_controller and bicycle_steering_controller (steering_controllers_library),
and tricycle_controller; which one drives a robot with steered wheels, and its values."""

from __future__ import annotations

import math

import sympy as sp

from symkin.description.schema import Robot, Wheel
from symkin.targets.ros2.values import (
    _EPS,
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
    _steer_joint,
    _string,
    _strings,
    _Values,
)

_STEERING_HUMBLE = ("Jazzy before ros2_controllers 4.24.0 and Humble: rear_wheels_names and "
                    "front_wheels_names with front_steering: true in place of "
                    "traction_joints_names and steering_joints_names{extra} (renamed by "
                    "ros2_controllers #1166; the old names still work, deprecated, in Jazzy "
                    "4.24 and later).")


def _steering(robot: Robot, values: _Values) -> Controller:
    steered = [_geometry(values, w) for w in robot.steered]
    fixed = [_geometry(values, w) for w in robot.wheels if w.kind.fixed_axle]
    swedish = [w.name for w in robot.driven if w.kind.has_rollers]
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
        _rolls_forward(robot, g, what, fixed + steered)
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
        _rolls_forward(robot, g, what, fixed + steered)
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


# Humble's steering_controllers_library and controllers: Jazzy's key -> Humble's, per kind
_HUMBLE_NAMES = {
    "": {"traction_joints_names": "rear_wheels_names",
         "steering_joints_names": "front_wheels_names"},
    "ackermann": {"traction_track_width": "rear_wheel_track",
                  "steering_track_width": "front_wheel_track",
                  "traction_wheels_radius": "rear_wheels_radius"},
    "tricycle": {"traction_track_width": "wheel_track",
                 "traction_wheels_radius": "rear_wheels_radius"},
    "bicycle": {"traction_wheel_radius": "rear_wheel_radius"},
}
# the radius of the steered wheels, which Humble's parameter files also declare
_HUMBLE_FRONT_RADIUS = {"ackermann": "front_wheels_radius", "tricycle": "front_wheels_radius",
                        "bicycle": "front_wheel_radius"}


def _library_controller(kind: str, why: str, humble: str) -> Controller:
    """A controller of steering_controllers_library (``kind``: ackermann, tricycle, bicycle)."""
    name = f"{kind}_steering_controller"
    return Controller(
        name=name, plugin=f"{name}/{kind.capitalize()}SteeringController", why=why,
        source=("steering_controllers_library/src/steering_controllers_library.yaml and "
                f"{name}/src/{name}.yaml"),
        since="4.24.0", humble=_STEERING_HUMBLE.format(extra=humble),
        humble_names={**_HUMBLE_NAMES[""], **_HUMBLE_NAMES[kind]},
        humble_lines=[Line(0, "front_steering", "true", "the steered wheels are the front "
                           "ones (Humble's steering_controllers_library)")])


def _humble_front_radius(c: Controller, values: _Values, steered: Wheel) -> None:
    kind = c.name.removesuffix("_steering_controller")
    value, text = values.value(steered.radius)
    c.humble_lines.append(Line(0, _HUMBLE_FRONT_RADIUS[kind], _number(value),
                               f"m; the steered wheels' radius, {text}"))


def _library_notes(robot: Robot, values: _Values, c: Controller) -> Controller:
    rates = [f"{w.name} {_g(w.spin_rate_limit)} rad/s" for w in robot.driven
             if w.spin_rate_limit is not None]
    rates += [f"steering {w.name} {_g(w.steer_rate_limit)} rad/s" for w in robot.steered
              if w.steer_rate_limit is not None]
    if rates:
        c.notes.append(f"Joint velocity limits ({', '.join(rates)}): {c.name} takes limits "
                       "on the commanded twist (linear.x, angular.z) only from ros2_controllers "
                       "releases after 4.x; the joints' own limits are ros2_control's.")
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
    _humble_front_radius(c, values, front.wheel)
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
    _humble_front_radius(c, values, front.wheel)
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
    _humble_front_radius(c, values, front_left.wheel)
    c.notes.append("The controller steers each front wheel to its exact-Ackermann angle "
                   "(steering_odometry.cpp, get_commands), which is this description's "
                   "geometry" + (": from wheelbase and steering_track_width, the angles "
                                 "the generated wheel_angles function returns."
                                 if all(cp is not None for cp in couplings) else "."))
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
    if w.spin_rate_limit is not None:
        c.lines.append(Line(0, "traction"))
        c.lines.append(Line(1, "max_velocity", _number(w.spin_rate_limit), "rad/s; the "
                            "traction joint's velocity limit (spin_rate_limit); both directions"))
    if (w.steer_limit is not None and w.steer is not None) or w.steer_rate_limit is not None:
        c.lines.append(Line(0, "steering"))
    if w.steer_limit is not None and w.steer is not None:
        value, text = values.value(w.steer_limit)
        c.lines.append(Line(1, "max_position", _number(value), f"rad; steer_limit of wheel "
                            f"{w.name}, {_deg(value)} = {text}; both directions"))
    if w.steer_rate_limit is not None:
        c.lines.append(Line(1, "max_velocity", _number(w.steer_rate_limit), "rad/s; the "
                            "steering joint's velocity limit (steer_rate_limit); both "
                            "directions"))
    c.notes.append("The controller commands the traction joint at v / (r cos(steering)) rad/s "
                   "and the steering joint at atan(omega wheelbase / v), positive towards +z "
                   "(REP-103), as symkin's steering angle (tricycle_controller.cpp, "
                   "twist_to_ackermann).")
    return c
