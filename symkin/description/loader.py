"""Read a TOML robot description (a file or a built-in preset) into a validated Robot.

Every problem is reported as one SymkinError line: ``<file>: <field>: <what is wrong>``.
The format (see README "Describing a robot") has room for what later stages need: ``[physics]``
and per-wheel ``physics`` tables (masses, wheel width, roller count), per-wheel
``steer_limit``, and ``[calibration]`` (measured parameter values that override nominals).
"""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import sympy as sp

from symkin.description.expressions import ExpressionError, parse_expression
from symkin.description.names import check_identifier
from symkin.description.schema import ForwardRule, Parameter, Robot, Wheel, WheelType
from symkin.errors import SymkinError

__all__ = ["load_robot", "list_presets", "parse_robot", "preset_path"]

_PLAIN = re.compile(r"[^\x00-\x1f\x7f\\\"`]*")
_UNIT = re.compile(r"[A-Za-z0-9 /*^.-]{1,20}")
_TOP_KEYS = {"robot", "parameters", "wheels", "physics", "calibration"}
_ROBOT_KEYS = {"name", "title", "summary", "reference", "forward"}
_PARAM_KEYS = {"value", "unit", "latex", "description", "positive"}
_WHEEL_KEYS = {
    "name", "type", "label", "alpha", "l", "x", "y", "beta", "radius", "gamma", "offset",
    "driven", "delta", "steer_input", "steer_limit", "physics",
}
_WHEEL_PHYSICS_KEYS = {"mass", "width", "rollers", "roller_radius", "inertia"}
_ROBOT_PHYSICS_KEYS = {"mass", "inertia_z", "com_height", "friction", "footprint_length",
                       "footprint_width"}


def _presets_dir() -> Path:
    return Path(str(resources.files("symkin.description") / "presets"))


def list_presets() -> list[str]:
    """Names of the built-in robots, in a stable order."""
    return sorted(p.stem for p in _presets_dir().glob("*.toml"))


def preset_path(name: str) -> Path:
    return _presets_dir() / f"{name}.toml"


def load_robot(spec: str | Path) -> Robot:
    """Load a preset by name, or a description file by path.

    Raises SymkinError (one line) for an unknown robot or an invalid description.
    """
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


class _Context:
    """Error reporting with the file and field path."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, message: str) -> SymkinError:
        return SymkinError(f"{self.source}: {where}: {message}")

    def table(self, value: Any, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a table, got {type(value).__name__}")
        return value

    def keys(self, table: dict[str, Any], allowed: set[str], where: str) -> None:
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise self.fail(
                f"{where}.{unknown[0]}" if where else unknown[0],
                f"unknown field (allowed: {', '.join(sorted(allowed))})",
            )

    def text(self, table: dict[str, Any], key: str, where: str, default: str | None = None,
             plain: bool = True) -> str:
        """A string field; ``plain`` text (it reaches comments and docstrings of generated
        code) is one line of printable characters without backslashes, quotes or '*/'."""
        if key not in table:
            if default is None:
                raise self.fail(f"{where}.{key}", "missing (required)")
            return default
        value = table[key]
        if not isinstance(value, str):
            raise self.fail(f"{where}.{key}", f"expected a string, got {type(value).__name__}")
        if plain and not _PLAIN.fullmatch(value):
            raise self.fail(f"{where}.{key}", "must be one line of plain text (no backslash, "
                            "quote, '*/' or control character)")
        if plain and "*/" in value:
            raise self.fail(f"{where}.{key}", "must not contain '*/'")
        return value

    def identifier(self, table: dict[str, Any], key: str, where: str) -> str:
        name = self.text(table, key, where)
        problem = check_identifier(name)
        if problem:
            raise self.fail(f"{where}.{key}", problem)
        return name

    def expression(self, value: Any, where: str, names: dict[str, sp.Expr]) -> sp.Expr:
        try:
            expr = parse_expression(value, names)
        except ExpressionError as exc:
            shown = f" in {value!r}" if isinstance(value, str) else ""
            raise self.fail(where, f"{exc}{shown}") from None
        if expr.has(sp.nan, sp.zoo, sp.oo, -sp.oo) or expr.is_real is False:
            raise self.fail(where, f"{value!r} is not a finite real value")
        return expr


def parse_robot(data: dict[str, Any], source: str) -> Robot:
    """Validate a parsed TOML document and build the symbolic Robot."""
    ctx = _Context(source)
    ctx.keys(data, _TOP_KEYS, "")
    robot_table = ctx.table(data.get("robot"), "robot") if "robot" in data else None
    if robot_table is None:
        raise ctx.fail("robot", "missing (required table with at least 'name')")
    ctx.keys(robot_table, _ROBOT_KEYS, "robot")
    name = ctx.identifier(robot_table, "name", "robot")
    forward_text = ctx.text(robot_table, "forward", "robot", ForwardRule.LEAST_SQUARES.value)
    try:
        forward = ForwardRule(forward_text)
    except ValueError:
        allowed = ", ".join(r.value for r in ForwardRule)
        raise ctx.fail("robot.forward",
                       f"unknown rule {forward_text!r} (allowed: {allowed})") from None

    parameters, names = _parse_parameters(ctx, data.get("parameters", {}))
    wheels_raw = data.get("wheels")
    if not isinstance(wheels_raw, list) or not wheels_raw:
        raise ctx.fail("wheels", "missing or empty (need an array of [[wheels]] tables)")
    wheels: list[Wheel] = []
    taken = set(names)
    for index, raw in enumerate(wheels_raw):
        wheel, extra = _parse_wheel(ctx, raw, index, names, taken)
        wheels.append(wheel)
        parameters.append(extra)
        names[extra.name] = extra.symbol
    _check_input_names(ctx, wheels, names)
    if not any(w.driven for w in wheels):
        raise ctx.fail("wheels", "no wheel is driven (set driven = true on at least one)")

    physics = _parse_numbers(ctx, data.get("physics", {}), "physics", names, _ROBOT_PHYSICS_KEYS)
    calibration = _parse_calibration(ctx, data.get("calibration", {}), parameters)
    return Robot(
        name=name,
        title=ctx.text(robot_table, "title", "robot", name),
        summary=ctx.text(robot_table, "summary", "robot", ""),
        reference=ctx.text(robot_table, "reference", "robot", ""),
        source=source,
        parameters=tuple(parameters),
        wheels=tuple(wheels),
        forward=forward,
        physics=physics,
        calibration=calibration,
    )


def _parse_parameters(ctx: _Context, raw: Any) -> tuple[list[Parameter], dict[str, sp.Expr]]:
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
        positive = spec.get("positive", unit == "m")
        if not isinstance(positive, bool):
            raise ctx.fail(f"{where}.positive", "expected true or false")
        if positive and not value > 0:
            raise ctx.fail(f"{where}.value", f"must be positive, got {value}")
        symbol = sp.Symbol(pname, positive=True) if positive else sp.Symbol(pname, real=True)
        parameters.append(
            Parameter(
                name=pname,
                symbol=symbol,
                value=value,
                written=spec["value"],
                unit=unit,
                latex=ctx.text(spec, "latex", where, _latex_name(pname), plain=False),
                description=ctx.text(spec, "description", where, ""),
            )
        )
        names[pname] = symbol
    return parameters, names


def _parse_wheel(
    ctx: _Context, raw: Any, index: int, names: dict[str, sp.Expr], taken: set[str]
) -> tuple[Wheel, Parameter]:
    where = f"wheels[{index}]"
    table = ctx.table(raw, where)
    wname = ctx.identifier(table, "name", where)
    where = f"wheels[{index}] ({wname})"
    if wname in taken:
        raise ctx.fail(f"{where}.name", f"{wname!r} is already used by a parameter or wheel")
    taken.add(wname)
    ctx.keys(table, _WHEEL_KEYS, where)

    type_text = ctx.text(table, "type", where)
    try:
        wtype = WheelType(type_text)
    except ValueError:
        allowed = ", ".join(t.value for t in WheelType)
        raise ctx.fail(f"{where}.type",
                       f"unknown wheel type {type_text!r} (allowed: {allowed})") from None

    def expr(key: str, default: Any = None) -> sp.Expr:
        if key not in table:
            if default is None:
                raise ctx.fail(f"{where}.{key}", "missing (required)")
            return parse_expression(default, names)
        return ctx.expression(table[key], f"{where}.{key}", names)

    polar = {"alpha", "l"} & set(table)
    cartesian = {"x", "y"} & set(table)
    if polar and cartesian:
        raise ctx.fail(where, "give the position either as alpha/l (polar) or as x/y, not both")
    if cartesian:
        x, y = expr("x"), expr("y")
        if x == 0 and y == 0:
            alpha, length = sp.Integer(0), sp.Integer(0)
        else:
            alpha, length = sp.atan2(y, x), sp.sqrt(x**2 + y**2)
        form = "cartesian"
    elif polar:
        alpha, length = expr("alpha"), expr("l")
        x, y = length * sp.cos(alpha), length * sp.sin(alpha)
        form = "polar"
    else:
        raise ctx.fail(where, "missing position (alpha and l, or x and y)")

    beta = expr("beta")
    radius = expr("radius")
    if not radius.is_positive:
        raise ctx.fail(f"{where}.radius", f"must be positive (m), got {table['radius']!r}")
    if wtype is WheelType.SWEDISH:
        gamma = expr("gamma")
        if sp.cos(gamma).equals(0):
            raise ctx.fail(f"{where}.gamma", "roller angle of ±90° gives no traction")
    elif "gamma" in table:
        raise ctx.fail(f"{where}.gamma", "only Swedish wheels have a roller angle")
    else:
        gamma = sp.Integer(0)
    if wtype is WheelType.CASTOR:
        offset = expr("offset")
    elif "offset" in table:
        raise ctx.fail(f"{where}.offset", "only castor wheels have an offset")
    else:
        offset = sp.Integer(0)

    driven = table.get("driven")
    if not isinstance(driven, bool):
        raise ctx.fail(f"{where}.driven", "missing or not true/false")
    if driven and wtype is WheelType.CASTOR:
        raise ctx.fail(f"{where}.driven", "a castor wheel cannot be driven in this framework")

    steer = steer_limit = None
    if wtype is WheelType.STEERED:
        steer_name = table.get("steer_input", f"steer_{wname}")
        problem = check_identifier(steer_name)
        if problem:
            raise ctx.fail(f"{where}.steer_input", problem)
        if steer_name in taken:
            raise ctx.fail(f"{where}.steer_input", f"{steer_name!r} is already used")
        taken.add(steer_name)
        steer = sp.Symbol(steer_name, real=True)
        if "steer_limit" in table:  # a number (the firmware compares with it)
            steer_limit = ctx.expression(table["steer_limit"], f"{where}.steer_limit", {})
            if not steer_limit.is_positive:
                raise ctx.fail(f"{where}.steer_limit", "must be a positive angle")
    else:
        for key in ("steer_input", "steer_limit"):
            if key in table:
                raise ctx.fail(f"{where}.{key}", "only steered wheels have a steering input")

    label = ctx.text(table, "label", where, r"\mathrm{%s}" % wname.replace("_", r"\_"),
                     plain=False)
    delta_name = f"delta_{wname}"
    if delta_name in taken:
        raise ctx.fail(f"{where}.name", f"misalignment name {delta_name!r} is already used")
    taken.add(delta_name)
    delta_value = (ctx.expression(table["delta"], f"{where}.delta", {}) if "delta" in table
                   else sp.Integer(0))
    delta = Parameter(
        name=delta_name,
        symbol=sp.Symbol(delta_name, real=True),
        value=delta_value,
        written=table.get("delta", 0),
        unit="rad",
        latex=r"\delta_{%s}" % label,
        description=f"mounting misalignment of wheel {wname} (beta -> beta + delta)",
        misalignment_of=wname,
    )
    physics = _parse_numbers(
        ctx, table.get("physics", {}), f"{where}.physics", names, _WHEEL_PHYSICS_KEYS
    )
    wheel = Wheel(
        name=wname, type=wtype, label=label, x=x, y=y, alpha=alpha, l=length, beta=beta,
        radius=radius, gamma=gamma, offset=offset, driven=driven, delta=delta.symbol,
        steer=steer, steer_limit=steer_limit, position_form=form, physics=physics,
    )
    return wheel, delta


def _check_input_names(ctx: _Context, wheels: list[Wheel], names: dict[str, sp.Expr]) -> None:
    """The driven wheels' speed inputs (v_<wheel>, phidot_<wheel>) must not clash with a
    steering input, a parameter or a wheel."""
    taken = set(names) | {w.name for w in wheels} | {w.steer.name for w in wheels if w.steer}
    for index, w in enumerate(wheels):
        if not w.driven:
            continue
        for prefix in ("v", "phidot"):
            name = f"{prefix}_{w.name}"
            if name in taken:
                raise ctx.fail(f"wheels[{index}] ({w.name})", f"its speed input {name!r} "
                               "clashes with a parameter, wheel or steering input")


def _latex_name(name: str) -> str:
    """LaTeX for a parameter without an explicit symbol: the name itself if it is one letter
    (optionally with a digit subscript), else upright text."""
    if re.fullmatch(r"[A-Za-z]", name):
        return name
    if re.fullmatch(r"[A-Za-z][0-9]+", name):
        return f"{name[0]}_{{{name[1:]}}}"
    return r"\mathrm{%s}" % name.replace("_", r"\_")


def _parse_numbers(
    ctx: _Context, raw: Any, where: str, names: dict[str, sp.Expr], allowed: set[str]
) -> dict[str, sp.Expr]:
    table = ctx.table(raw, where)
    ctx.keys(table, allowed, where)
    return {k: ctx.expression(v, f"{where}.{k}", names) for k, v in table.items()}


def _parse_calibration(
    ctx: _Context, raw: Any, parameters: list[Parameter]
) -> dict[str, sp.Expr]:
    table = ctx.table(raw, "calibration")
    known = {p.name for p in parameters}
    out: dict[str, sp.Expr] = {}
    for key, value in table.items():
        if key == "source":
            continue
        if key not in known:
            raise ctx.fail(f"calibration.{key}", "not a declared parameter or misalignment")
        out[key] = ctx.expression(value, f"calibration.{key}", {})
    return out
