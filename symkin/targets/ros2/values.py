"""What the ROS 2 file says and how: the parameter lines (``Line``), the chosen controller
(``Controller``), number and string formats YAML reads back exactly, and the robot's values
(nominal, calibrated, and which parameters a written value comes from)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import sympy as sp

from symkin.description.schema import Robot, Wheel
from symkin.targets.base import TargetNotApplicable

DISTRIBUTION = "Jazzy"
DISTROS = ("jazzy", "humble")  # what --ros-distro takes
REPOSITORY = "ros-controls/ros2_controllers"
WIDTH = 96  # comment lines are wrapped to this many columns
_EPS = 1e-9


# ---------------------------------------------------------------------------------------------
# what the file says


@dataclass(frozen=True)
class Line:
    """One line of the ``ros__parameters`` block: ``key: value  # comment`` at a depth below
    ``ros__parameters`` (0 = its direct children); a key without a value opens a mapping
    (the template lays it out)."""

    depth: int
    key: str
    value: str = ""
    comment: str = ""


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
    # Humble's names for Jazzy's keys that differ, and the lines Humble needs besides
    humble_names: dict[str, str] = field(default_factory=dict)
    humble_lines: list[Line] = field(default_factory=list)
    humble_verified: bool = True  # Humble's parameter file was read for this controller

    def for_distro(self, distro: str) -> list[Line]:
        """The parameter lines for ROS 2 ``distro`` (``jazzy`` or ``humble``)."""
        if distro == "jazzy":
            return list(self.lines)
        return [Line(line.depth, self.humble_names.get(line.key, line.key), line.value,
                     line.comment) for line in self.lines] + self.humble_lines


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
    """A wheel at the nominal values, misalignment 0, steering 0: position, axle direction psi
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


def _rolls_forward(robot: Robot, g: _Geometry, what: str,
                   among: list[_Geometry] | None = None) -> None:
    """A fixed or (at zero steering) steered wheel whose positive speed drives the robot along
    +x, as every ROS 2 drive controller assumes of a wheel joint; a refusal names every wheel
    of ``among`` (default: ``g``'s alone) that drives it backward."""
    if _same_angle(g.psi, math.pi / 2):
        return
    if _same_angle(g.psi, -math.pi / 2):
        backward = [h.wheel.name for h in (among or [g]) if _same_angle(h.psi, -math.pi / 2)]
        names = ", ".join(backward)
        raise _refuse(robot, f"wheel{'s' * (len(backward) > 1)} {names}: a positive speed "
                      f"drives the robot backward (axle at {_deg(g.psi)}): {what} expects "
                      "every wheel joint to drive it forward (add pi to beta, and turn the "
                      "URDF joint axis round)")
    at = " at zero steering" if g.wheel.kind.steers else ""
    raise _refuse(robot, f"wheel {g.wheel.name} does not roll along the body x axis{at} (its "
                  f"axle at {_deg(g.psi)}, not 90 deg): not what {what} assumes")


def _joint(wheel: Wheel) -> str:
    return wheel.joint or f"{wheel.name}_joint"


def _steer_joint(wheel: Wheel) -> str:
    return wheel.steer_joint or f"{wheel.name}_steer_joint"


def _joint_comment(wheels: list[Wheel], steering: bool = False) -> str:
    given = [w.steer_joint if steering else w.joint for w in wheels]
    names = ", ".join(w.name for w in wheels)
    return f"wheel{'s' * (len(wheels) > 1)} {names}" + ("" if all(given) else ", ASSUMED names")


def _axle_note(x: float, what: str) -> str:
    return (f"The controller's odometry is the motion of {what}, {_g(abs(x))} m "
            f"{'ahead of' if x > 0 else 'behind'} this description's origin: a base frame "
            "there (or a static transform to it) is what the controller reports.")
