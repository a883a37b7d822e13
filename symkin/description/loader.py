"""Read a TOML robot description (a file or a built-in preset) into a validated Robot.

Every problem is reported as one SymkinError line: ``<file>: <field>: <what is wrong>``.
The format (see docs/guide/describing.md) has room for what later stages need: ``[physics]``
and per-wheel ``physics`` tables (masses, wheel width, roller count), per-wheel
``steer_limit``, and ``[calibration]`` (measured parameter values, the generated code's
defaults: ``Robot.defaults``; a ``radius_<wheel>`` key gives a driven wheel its own radius).
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from pathlib import Path
from typing import Any

import sympy as sp

from symkin.constants import compact_constant
from symkin.description.domain import domain_problems, numeric, parameter_problem
from symkin.description.fields import Context, WheelFields, latex_name
from symkin.description.names import check_generated_clash, check_identifier
from symkin.description.physics_table import parse_robot_physics, parse_wheel_physics
from symkin.description.schema import (
    LATERAL_WEIGHT,
    ForwardRule,
    InverseRule,
    Parameter,
    Robot,
    SteeringInput,
    Wheel,
    WheelType,
)
from symkin.errors import SymkinError
from symkin.wheels import kind_of

__all__ = ["load_robot", "list_presets", "parse_robot", "preset_path", "with_forward",
           "steered_contact_refusal"]

_UNIT = re.compile(r"[A-Za-z0-9 /*^.-]{1,20}")
# units a value may not be in (values are SI): what to write instead
_NON_SI = {"mm": ("m", 1e-3), "cm": ("m", 1e-2), "km": ("m", 1e3), "in": ("m", 0.0254),
           "inch": ("m", 0.0254), "ft": ("m", 0.3048), "deg": ("rad", math.pi / 180),
           "degree": ("rad", math.pi / 180), "degrees": ("rad", math.pi / 180)}
_TOP_KEYS = {"robot", "parameters", "steering", "wheels", "physics", "calibration"}
_STEERING_KEYS = {"x", "y", "limit", "latex", "description"}
_ROBOT_KEYS = {"name", "title", "summary", "reference", "forward", "inverse", "base_frame"}
_PARAM_KEYS = {"value", "unit", "latex", "description", "positive"}
_WHEEL_KEYS = {
    "name", "type", "label", "alpha", "l", "x", "y", "beta", "radius", "gamma", "offset",
    "driven", "delta", "steer_input", "steer_limit", "steer_angle", "physics", "joint",
    "steer_joint", "steer_joint_reversed", "spin_rate_limit", "steer_rate_limit",
    "transmission_reduction",
}
# a URDF joint name as ROS 2 uses it (a name with namespaces)
JOINT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_./:-]{0,99}")


def _presets_dir() -> Path:
    # this package's folder (what importlib.resources.files would return, without importing
    # it: 25 ms of a cold start)
    return Path(__file__).parent / "presets"


def list_presets() -> list[str]:
    """Names of the built-in robots, in a stable order."""
    return sorted(p.stem for p in _presets_dir().glob("*.toml"))


def preset_path(name: str) -> Path:
    return _presets_dir() / f"{name}.toml"


def load_robot(spec: str | Path) -> Robot:
    """Load a preset by name or a description (TOML) file by path (``symkin.load_robot``
    also takes a URDF or xacro file: this layer does not import URDF).

    Raises SymkinError (one line) for an unknown robot or an invalid description.
    """
    if not str(spec).strip():
        raise SymkinError("no robot given: name a preset (" + ", ".join(list_presets())
                          + ") or a .toml description")
    path = Path(spec)
    if isinstance(spec, str) and spec in list_presets():
        path = preset_path(spec)
        source = f"preset {spec}"
    elif path.suffix == ".toml" or path.exists():
        source = str(spec)
    else:
        raise SymkinError(
            f"unknown robot {str(spec)!r}: not a preset ({', '.join(list_presets())}) "
            "and not a .toml file"
        )
    if path.is_dir():
        raise SymkinError(f"{source}: is a folder, not a .toml description")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SymkinError(f"{source}: cannot read: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise SymkinError(f"{source}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise SymkinError(f"{source}: invalid TOML: {exc}") from None
    return parse_robot(data, source)


def parse_robot(data: dict[str, Any], source: str) -> Robot:
    """Validate a parsed TOML document and build the symbolic Robot."""
    ctx = Context(source)
    ctx.keys(data, _TOP_KEYS, "")
    robot_table = ctx.table(data.get("robot"), "robot") if "robot" in data else None
    if robot_table is None:
        raise ctx.fail("robot", "missing (required table with at least 'name')")
    ctx.keys(robot_table, _ROBOT_KEYS, "robot")
    name = ctx.identifier(robot_table, "name", "robot")
    forward_text = ctx.text(robot_table, "forward", "robot", ForwardRule.LEAST_SQUARES.value)
    forward = ctx.choice(forward_text, ForwardRule, "robot.forward", "rule")
    inverse_text = ctx.text(robot_table, "inverse", "robot") if "inverse" in robot_table \
        else None

    parameters, names = _parse_parameters(ctx, data.get("parameters", {}))
    _lateral_weight(ctx, parameters, names, forward)
    steering = _parse_steering(ctx, data.get("steering", {}), names)
    wheels_raw = data.get("wheels")
    if not isinstance(wheels_raw, list) or not wheels_raw:
        raise ctx.fail("wheels", "missing or empty (need an array of [[wheels]] tables)")
    wheels: list[Wheel] = []
    taken = set(names) | {s.name for s in steering}
    inputs = {s.name: s.symbol for s in steering}
    for index, raw in enumerate(wheels_raw):
        wheel, extra = _parse_wheel(ctx, raw, index, names, taken, inputs)
        wheels.append(wheel)
        parameters.append(extra)
        names[extra.name] = extra.symbol
        ctx.nominal[extra.symbol] = extra.value
    _check_input_names(ctx, wheels, names, steering)
    _check_joint_names(ctx, wheels)
    wheels, radii = _radius_parameters(ctx, data.get("calibration", {}), wheels, names, taken)
    first_delta = next(i for i, p in enumerate(parameters) if p.misalignment_of is not None)
    parameters[first_delta:first_delta] = radii
    if not any(w.driven for w in wheels):
        raise ctx.fail("wheels", "no wheel is driven (set driven = true on at least one)")
    for s in steering:
        if not any(w.coupling is not None and w.coupling.has(s.symbol) for w in wheels):
            raise ctx.fail(f"steering.{s.name}", "no wheel's steer_angle uses this input")

    physics, contact = parse_robot_physics(ctx, data.get("physics", {}), names)
    robot = Robot(
        name=name,
        title=ctx.text(robot_table, "title", "robot", name),
        summary=ctx.text(robot_table, "summary", "robot", ""),
        reference=ctx.text(robot_table, "reference", "robot", ""),
        source=source,
        parameters=tuple(parameters),
        wheels=tuple(wheels),
        forward=forward,
        physics=physics,
        steering=tuple(steering),
        swedish_contact=contact,
        base_frame=_joint_name(ctx, robot_table, "base_frame", "robot"),
    )
    robot = dataclasses.replace(robot, inverse=_inverse_rule(ctx, inverse_text, robot),
                                inverse_declared=inverse_text is not None)
    _check_generated_names(ctx, robot)
    problems = domain_problems(robot)
    if problems:
        where, message = problems[0]
        raise ctx.fail(where, message)
    calibration, calibration_source = _parse_calibration(ctx, data.get("calibration", {}),
                                                         robot)
    return dataclasses.replace(robot, calibration=calibration,
                               calibration_source=calibration_source)


def steered_contact_refusal(robot: Robot) -> str | None:
    """Why the contact inverse is not derived for ``robot``'s steering (None: it is, or the
    robot has no steered wheels): it is derived for one or two steering inputs and two
    driven wheels or more."""
    if robot.steered and (len(robot.driven) < 2 or len(robot.steer_inputs) > 2):
        return ("'contact' with steered wheels is derived for one or two steering inputs and "
                "two driven wheels or more (this robot: "
                f"{len(robot.steer_inputs)}, {len(robot.driven)})")
    return None


def _inverse_rule(ctx: Context, text: str | None, robot: Robot) -> InverseRule:
    """``[robot] inverse``: the IK rule; by default the forward model's kind (contact for a
    contact robot, where ``steered_contact_refusal`` allows it; else rolling)."""
    contact = robot.forward is ForwardRule.CONTACT
    refusal = steered_contact_refusal(robot)
    if text is None:
        return InverseRule.CONTACT if contact and refusal is None else InverseRule.ROLLING
    rule = ctx.choice(text, InverseRule, "robot.inverse", "rule")
    if rule is InverseRule.CONTACT and not contact:
        raise ctx.fail("robot.inverse", "'contact' inverts the contact model: it needs "
                       "robot.forward = 'contact'")
    if rule is InverseRule.CONTACT and refusal is not None:
        raise ctx.fail("robot.inverse", refusal + ": set inverse = 'rolling'")
    return rule


def with_forward(robot: Robot, rule: ForwardRule | str) -> Robot:
    """``robot`` with another forward rule (e.g. the study's ``--model contact``): switching to
    ``contact`` adds ``lateral_weight`` = 1 unless declared; switching away from it drops it.
    The IK stays the rolling one unless the robot's already was the contact inverse and the
    rule stays ``contact`` (the contact inverse needs the contact FK)."""
    rule = ForwardRule(rule)
    if rule is robot.forward:
        return robot
    parameters = [p for p in robot.parameters if p.name != LATERAL_WEIGHT]
    if rule is ForwardRule.CONTACT:
        names: dict[str, sp.Expr] = {p.name: p.symbol for p in parameters}
        user = [p for p in parameters if p.misalignment_of is None and p.radius_of is None]
        _lateral_weight(Context(robot.source), user, names, rule)
        parameters = user + [p for p in parameters if p.radius_of is not None] \
            + [p for p in parameters if p.misalignment_of is not None]
    calibration = {k: v for k, v in robot.calibration.items()
                   if any(p.name == k for p in parameters)}
    inverse = robot.inverse if rule is ForwardRule.CONTACT else InverseRule.ROLLING
    return dataclasses.replace(robot, forward=rule, parameters=tuple(parameters),
                               calibration=calibration, inverse=inverse)


def _check_generated_names(ctx: Context, robot: Robot) -> None:
    """Every name that reaches generated code must not collide with the generated code's own
    identifiers for this robot (the header's macros and functions)."""
    named = [(f"calibration.{p.name}" if p.radius_of else f"parameters.{p.name}", p.name)
             for p in robot.parameters if p.misalignment_of is None]
    for index, w in enumerate(robot.wheels):
        where = f"wheels[{index}] ({w.name})"
        named.append((f"{where}.name", f"delta_{w.name}"))
        if w.driven:
            named += [(f"{where}.name", f"v_{w.name}"), (f"{where}.name", f"phidot_{w.name}")]
        if w.steer is not None:
            named.append((f"{where}.steer_input", w.steer.name))
    named += [(f"steering.{s.name}", s.name) for s in robot.steering]
    for where, name in named:
        problem = check_generated_clash(name, robot.name)
        if problem:
            raise ctx.fail(where, problem)


def _parse_parameters(ctx: Context, raw: Any) -> tuple[list[Parameter], dict[str, sp.Expr]]:
    table = ctx.table(raw, "parameters")
    parameters: list[Parameter] = []
    names: dict[str, sp.Expr] = {}
    for pname, spec in table.items():
        where = f"parameters.{pname}"
        problem = check_identifier(pname)
        if problem:
            raise ctx.fail(where, problem)
        if pname.startswith("delta_"):
            raise ctx.fail(where, "names 'delta_*' are reserved for wheel misalignments")
        spec = ctx.table(spec, where)
        ctx.keys(spec, _PARAM_KEYS, where)
        if "value" not in spec:
            raise ctx.fail(f"{where}.value", "missing (required nominal value)")
        value = ctx.expression(spec["value"], f"{where}.value", {})
        unit = ctx.text(spec, "unit", where)
        if not _UNIT.fullmatch(unit):
            raise ctx.fail(f"{where}.unit", f"{unit!r} is not a unit (letters, digits, "
                           "' /*^.-', e.g. 'm', 'rad', 'kg m^2')")
        if unit.strip() in _NON_SI:
            si, factor = _NON_SI[unit.strip()]
            raise ctx.fail(f"{where}.unit", f"values are in SI units: write unit = '{si}' and "
                           f"the value in {si} (e.g. value = {float(value) * factor:g})")
        # lengths are positive unless declared otherwise (a coordinate may be negative)
        positive = spec.get("positive", unit == "m")
        if not isinstance(positive, bool):
            raise ctx.fail(f"{where}.positive", "expected true or false")
        if positive and not value > 0:
            hint = " (a length in m is positive unless 'positive = false')" if unit == "m" \
                else ""
            raise ctx.fail(f"{where}.value", f"must be positive, got {float(value):g}{hint}")
        symbol = sp.Symbol(pname, positive=True) if positive else sp.Symbol(pname, real=True)
        parameters.append(
            Parameter(
                name=pname,
                symbol=symbol,
                value=value,
                written=spec["value"],
                unit=unit,
                latex=ctx.latex(spec, "latex", where, latex_name(pname)),
                description=ctx.text(spec, "description", where, ""),
            )
        )
        names[pname] = symbol
        ctx.nominal[symbol] = value
    return parameters, names


def _lateral_weight(ctx: Context, parameters: list[Parameter], names: dict[str, sp.Expr],
                    forward: ForwardRule) -> None:
    """The contact model's weight of the sliding rows: declared in [parameters] or 1 (equal
    lateral and longitudinal contact stiffness); only the contact model has it."""
    where = f"parameters.{LATERAL_WEIGHT}"
    if forward is not ForwardRule.CONTACT:
        if LATERAL_WEIGHT in names:
            raise ctx.fail(where, "weighs the sliding rows of the contact model: only used "
                           "with robot.forward = 'contact'")
        return
    if LATERAL_WEIGHT in names:
        declared = next(p for p in parameters if p.name == LATERAL_WEIGHT)
        if not declared.value > 0:
            raise ctx.fail(f"{where}.value", "must be positive (the ratio of lateral to "
                           "longitudinal contact stiffness)")
        return
    symbol = sp.Symbol(LATERAL_WEIGHT, positive=True)
    parameters.append(Parameter(
        name=LATERAL_WEIGHT, symbol=symbol, value=sp.Integer(1), unit="1",
        latex=r"w_{\perp}", written=1,
        description="weight of the sliding rows in the contact model: lateral over "
                    "longitudinal contact stiffness"))
    names[LATERAL_WEIGHT] = symbol
    ctx.nominal[symbol] = sp.Integer(1)


def _parse_steering(ctx: Context, raw: Any, names: dict[str, sp.Expr]
                    ) -> list[SteeringInput]:
    """Declared steering inputs ([steering.<name>]): each is the angle of a virtual steered
    wheel at (x, y) that coupled wheels follow through their steer_angle."""
    table = ctx.table(raw, "steering")
    out = []
    for name, spec in table.items():
        where = f"steering.{name}"
        problem = check_identifier(name)
        if problem:
            raise ctx.fail(where, problem)
        if name in names:
            raise ctx.fail(where, f"{name!r} is already used by a parameter")
        spec = ctx.table(spec, where)
        ctx.keys(spec, _STEERING_KEYS, where)
        for key in ("x", "y"):
            if key not in spec:
                raise ctx.fail(f"{where}.{key}", "missing (the position of the virtual wheel "
                               "whose angle this input is, m)")
        limit = None
        if "limit" in spec:
            limit = ctx.expression(spec["limit"], f"{where}.limit", {})
            if not 0 < float(limit) <= math.pi:
                raise ctx.fail(f"{where}.limit", f"{math.degrees(float(limit)):g} deg: must be "
                               "an angle in (0, 180] deg")
        symbol = sp.Symbol(name, real=True)
        out.append(SteeringInput(
            name=name, symbol=symbol,
            x=ctx.expression(spec["x"], f"{where}.x", names),
            y=ctx.expression(spec["y"], f"{where}.y", names),
            limit=limit, latex=ctx.latex(spec, "latex", where, latex_name(name)),
            description=ctx.text(spec, "description", where, "")))
        ctx.nominal[symbol] = sp.Integer(0)
    return out


def _parse_wheel(
    ctx: Context, raw: Any, index: int, names: dict[str, sp.Expr], taken: set[str],
    inputs: dict[str, sp.Symbol],
) -> tuple[Wheel, Parameter]:
    """One ``[[wheels]]`` table: the fields every wheel has here, its kind's own fields
    (roller angle, offset, steering: ``symkin.wheels``) in between, in the order a
    description's reader meets them."""
    where = f"wheels[{index}]"
    table = ctx.table(raw, where)
    wname = ctx.identifier(table, "name", where)
    where = f"wheels[{index}] ({wname})"
    if wname in taken:
        raise ctx.fail(f"{where}.name", f"{wname!r} is already used by a parameter or wheel")
    taken.add(wname)
    ctx.keys(table, _WHEEL_KEYS, where)

    type_text = ctx.text(table, "type", where)
    wtype = ctx.choice(type_text, WheelType, f"{where}.type", "wheel type")
    kind = kind_of(wtype)
    fields = WheelFields(ctx, table, where, wname, names, taken, inputs)

    polar = {"alpha", "l"} & set(table)
    cartesian = {"x", "y"} & set(table)
    if polar and cartesian:
        raise ctx.fail(where, "give the position either as alpha/l (polar) or as x/y, not both")
    if cartesian:
        x, y = fields.expression("x"), fields.expression("y")
        if x == 0 and y == 0:
            alpha, length = sp.Integer(0), sp.Integer(0)
        else:
            alpha, length = sp.atan2(y, x), sp.sqrt(x**2 + y**2)
        form = "cartesian"
    elif polar:
        alpha, length = fields.expression("alpha"), fields.expression("l")
        # large exact trigonometry (cos(3 pi/20): nested radicals) as the axle angle's is
        x, y = length * compact_constant(sp.cos(alpha)), length * compact_constant(sp.sin(alpha))
        form = "polar"
    else:
        raise ctx.fail(where, "missing position (alpha and l, or x and y)")

    beta = fields.expression("beta")
    radius = fields.expression("radius")  # positive at every parameter value: see domain
    gamma = kind.roller_angle(fields)
    offset = kind.offset(fields)
    driven = table.get("driven")
    if not isinstance(driven, bool):
        raise ctx.fail(f"{where}.driven", "missing or not true/false")
    if driven and kind.not_driven:
        raise ctx.fail(f"{where}.driven", kind.not_driven)
    steering = kind.steering(fields)

    label = ctx.latex(table, "label", where, r"\mathrm{%s}" % wname.replace("_", r"\_"))
    delta = _misalignment(ctx, table, where, wname, label, taken)
    physics = parse_wheel_physics(
        ctx, table.get("physics", {}), f"{where}.physics", names
    )
    if "roller_radius" in physics:  # a hub must be left inside the rollers
        rollers, wheel_radius = (numeric(e, ctx.nominal) for e in (physics["roller_radius"],
                                                                    radius))
        if not rollers < 0.9 * wheel_radius:  # type: ignore[operator]
            raise ctx.fail(f"{where}.physics.roller_radius", f"{rollers:g} m is not less "
                           f"than 0.9 x the wheel's radius {wheel_radius:g} m")
    joints = {key: _joint_name(ctx, table, key, where) for key in ("joint", "steer_joint")}
    kind.steer_joint(fields, joints["steer_joint"])
    if joints["steer_joint"] is not None and joints["steer_joint"] == joints["joint"]:
        raise ctx.fail(f"{where}.steer_joint", "is the wheel's own joint")
    reversed_ = table.get("steer_joint_reversed", False)
    if not isinstance(reversed_, bool):
        raise ctx.fail(f"{where}.steer_joint_reversed", "expected true or false")
    if reversed_ and joints["steer_joint"] is None:
        raise ctx.fail(f"{where}.steer_joint_reversed", "needs the steer_joint it describes")
    rates = {key: _rate(ctx, table, key, where) for key in ("spin_rate_limit",
                                                            "steer_rate_limit")}
    reduction = table.get("transmission_reduction")
    if reduction is not None and (isinstance(reduction, bool) or not isinstance(
            reduction, int | float) or not 0 < abs(reduction) <= 1e3):
        raise ctx.fail(f"{where}.transmission_reduction", f"{reduction!r}: expected a non-zero "
                       "number within +-1000 (actuator turns per wheel turn)")
    rates["transmission_reduction"] = None if reduction is None else float(reduction)
    if rates["steer_rate_limit"] is not None and not kind.steers:
        raise ctx.fail(f"{where}.steer_rate_limit", f"a {wtype.value} wheel is not steered")
    wheel = Wheel(
        name=wname, type=wtype, label=label, x=x, y=y, alpha=alpha, l=length, beta=beta,
        radius=radius, gamma=gamma, offset=offset, driven=driven, delta=delta.symbol,
        steer=steering.steer, steer_limit=steering.limit, position_form=form, physics=physics,
        coupling=steering.coupling, steer_joint_reversed=reversed_, **joints, **rates,
    )
    return wheel, delta


def _misalignment(ctx: Context, table: dict[str, Any], where: str, wname: str, label: str,
                  taken: set[str]) -> Parameter:
    """The wheel's misalignment parameter delta_<wheel> (rad): beta -> beta + delta."""
    delta_name = f"delta_{wname}"
    if delta_name in taken:
        raise ctx.fail(f"{where}.name", f"misalignment name {delta_name!r} is already used")
    taken.add(delta_name)
    delta_value = (ctx.expression(table["delta"], f"{where}.delta", {}) if "delta" in table
                   else sp.Integer(0))
    return Parameter(
        name=delta_name,
        symbol=sp.Symbol(delta_name, real=True),
        value=delta_value,
        written=table.get("delta", 0),
        unit="rad",
        latex=r"\delta_{%s}" % label,
        description=f"mounting misalignment of wheel {wname} (beta -> beta + delta)",
        misalignment_of=wname,
    )


def _rate(ctx: Context, table: dict[str, Any], key: str, where: str) -> float | None:
    """A joint velocity limit (rad/s, a positive number below 1e4), or None if not given."""
    if key not in table:
        return None
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) \
            or not 0 < value < 1e4:
        raise ctx.fail(f"{where}.{key}", f"{value!r}: expected a number of rad/s in (0, 1e4)")
    return float(value)


def _joint_name(ctx: Context, table: dict[str, Any], key: str, where: str) -> str | None:
    """A URDF joint name (``joint``, ``steer_joint``): what a ROS 2 controller's parameters
    carry, so a ROS name (letters, digits, ``_ . / : -``, at most 100 characters)."""
    if key not in table:
        return None
    name = ctx.text(table, key, where)
    if not JOINT_NAME.fullmatch(name):
        raise ctx.fail(f"{where}.{key}", f"{name!r} is not a joint name (a letter or '_', then "
                       "letters, digits and _ . / : -, at most 100 characters)")
    return name


def _check_joint_names(ctx: Context, wheels: list[Wheel]) -> None:
    """Each URDF joint belongs to one wheel, as its spin or its steering joint."""
    seen: dict[str, str] = {}
    for index, w in enumerate(wheels):
        for key in ("joint", "steer_joint"):
            name = getattr(w, key)
            if name is None:
                continue
            if name in seen:
                raise ctx.fail(f"wheels[{index}] ({w.name}).{key}", f"joint {name!r} is "
                               f"already {seen[name]}")
            seen[name] = f"wheels ({w.name}).{key}"


def _check_input_names(ctx: Context, wheels: list[Wheel], names: dict[str, sp.Expr],
                       steering: list[SteeringInput]) -> None:
    """The driven wheels' speed inputs (v_<wheel>, phidot_<wheel>) must not clash with a
    steering input, a parameter or a wheel."""
    taken = set(names) | {w.name for w in wheels} | {w.steer.name for w in wheels if w.steer}
    taken |= {s.name for s in steering}
    for index, w in enumerate(wheels):
        if not w.driven:
            continue
        for prefix in ("v", "phidot"):
            name = f"{prefix}_{w.name}"
            if name in taken:
                raise ctx.fail(f"wheels[{index}] ({w.name})", f"its speed input {name!r} "
                               "clashes with a parameter, wheel or steering input")


def _radius_parameters(ctx: Context, raw: Any, wheels: list[Wheel], names: dict[str, sp.Expr],
                       taken: set[str]) -> tuple[list[Wheel], list[Parameter]]:
    """The ``[calibration]`` keys ``radius_<wheel>`` that name no declared parameter: each
    gives the driven wheel ``<wheel>`` its own radius parameter (m), whose nominal value is
    the wheel's radius at the nominal values, and the wheel that radius. Returns the wheels
    and the new parameters, in the table's order."""
    table = ctx.table(raw, "calibration")
    by_name = {w.name: i for i, w in enumerate(wheels)}
    out = list(wheels)
    radii: list[Parameter] = []
    for key in table:
        if not key.startswith("radius_") or key in names:
            continue
        where = f"calibration.{key}"
        wname = key.removeprefix("radius_")
        if wname not in by_name:
            raise ctx.fail(where, f"not a declared parameter, and no wheel is named {wname!r} "
                           f"(wheels: {', '.join(w.name for w in wheels)})")
        wheel = wheels[by_name[wname]]
        if not wheel.driven:
            raise ctx.fail(where, f"wheel {wname!r} is not driven: only a driven wheel's "
                           "radius enters the kinematics")
        if key in taken:
            raise ctx.fail(where, f"{key!r} is already used by a wheel or steering input")
        taken.add(key)
        symbol = sp.Symbol(key, positive=True)
        value = sp.sympify(wheel.radius).xreplace(ctx.nominal)
        radii.append(Parameter(
            name=key, symbol=symbol, value=value, unit="m", latex=r"r_{%s}" % wheel.label,
            description=f"radius of wheel {wname} (calibrated)", radius_of=wname))
        ctx.nominal[symbol] = value
        out[by_name[wname]] = dataclasses.replace(wheel, radius=symbol)
    return out, radii


def _parse_calibration(ctx: Context, raw: Any, robot: Robot
                       ) -> tuple[dict[str, sp.Expr], str | None]:
    """Measured parameter values (SI units) and their ``source`` text (None if not given):
    each value must be valid for its parameter, and the robot with all of them must be
    inside the model's domain."""
    table = ctx.table(raw, "calibration")
    known = {p.name: p for p in robot.parameters}
    out: dict[str, sp.Expr] = {}
    source = None
    for key, value in table.items():
        if key == "source":
            source = ctx.text(table, "source", "calibration")
            continue
        if key not in known:
            raise ctx.fail(f"calibration.{key}", "not a declared parameter, misalignment or "
                           "radius_<driven wheel>")
        out[key] = ctx.expression(value, f"calibration.{key}", {})
        problem = parameter_problem(known[key], float(out[key]))
        if problem:
            raise ctx.fail(f"calibration.{key}", problem)
    if out:
        values = robot.nominal(misaligned=True)
        values.update({known[k].symbol: v for k, v in out.items()})
        problems = domain_problems(robot, values)
        if problems:
            where, message = problems[0]
            raise ctx.fail("calibration", f"with the calibrated values, {where}: {message}")
    return out, source
