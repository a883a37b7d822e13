"""Property-based fuzzing of robot descriptions (Hypothesis).

The property (issue 8): every description is either refused with one line (a SymkinError,
which the CLI prints and exits 2 with), or it produces outputs that import, compile strictly
and pass ``symkin check``. Never another exception, a hang, or a broken output.

Two properties, so that CI runs a few thousand examples within its time budget:

* ``test_any_document_is_refused_or_derives``: hostile documents (random structure, names,
  expression text, huge and tiny numbers, wrong types): loading and deriving either raises
  SymkinError with one line or gives a model with a finite nominal J# (thousands of examples,
  milliseconds each);
* ``test_any_robot_is_refused_or_passes_check``: plausible robots (2-6 wheels of every type,
  positions polar or Cartesian, expressions over parameters, misalignments, roller angles,
  steering limits): refused, or rendered to NumPy, CasADi, C, LaTeX, Markdown and MJCF, the
  C compiled with the strict flags (C99 double by the check, which runs it; float and C++17 in
  one compile here, see ``_compile``), every function of every target checked against the
  30-digit model, and the MJCF model loaded in MuJoCo with its wheels checked against the
  model's rows. One test per kind of robot, so that pytest-xdist spreads them over workers.

An example that takes longer than a minute (two for an end-to-end robot) fails: a hang is a
finding, not a slow test.

The example counts come from tests/hypothesis_profiles.py: 300 and 70 under the ``ci``
profile, five times as many under ``fuzz`` (``make fuzz``).
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import signal
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

from symkin import SymkinError, derive, load_robot
from symkin.description import parse_robot
from symkin.files import write_files
from symkin.targets import render_targets
from symkin.verify.check import run_check
from tests.conftest import require_module, require_tool
from tests.hypothesis_profiles import examples

EXAMPLE_SECONDS = 60  # an example that takes longer is a failure (a hang), not a slow test
# CI reports a failing example as found (shrinking can take longer than CI's budget)
PHASES = tuple(p for p in Phase if p not in (Phase.shrink, Phase.explain)) \
    if os.environ.get("CI") == "true" else tuple(Phase)
KINDS = ["axle", "omni", "car", "swerve", "mix", "skid", "coupled"]

PARAM_NAMES = ["r", "L", "W", "a", "b", "d", "track", "r2", "off", "x0"]
BAD_NAMES = ["M_E", "np", "class", "len", "FUZZ_OK", "fuzz_ik_local", "_x", "delta_w1", "2x",
             "sym", "M_PI_2", "HUGE"]
WHEEL_NAMES = ["w1", "w2", "w3", "w4", "w5", "w6", "left", "right", "front", "fl", "fr"]
BAD_WHEEL_NAMES = ["for", "M_PI", "r", "", "a b"]


@contextlib.contextmanager
def _time_limit(seconds: float):
    """Fail an example that runs longer than ``seconds`` (SIGALRM): a hang must be found by
    the fuzzer, not stall CI."""
    def expired(signum, frame):
        raise TimeoutError(f"an example took longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _number() -> st.SearchStrategy:
    return st.one_of(
        st.floats(-2, 2, allow_nan=False), st.floats(0.01, 1.0),
        st.integers(-3, 3),
        st.sampled_from([0, 1e-31, 1e30, 1e31, 1e300, -1e300, 1e-300, float("inf"),
                         float("nan"), 1e-9, 1e9]),
    )


def _expression(names: list[str]) -> st.SearchStrategy:
    return _expressions(tuple(names))


@functools.cache
def _expressions(names: tuple[str, ...]) -> st.SearchStrategy:
    """Expression text over ``names``: constants (some out of range, complex or undefined),
    numbers, names, operators and functions, nested a few levels."""
    atoms = st.one_of(
        st.sampled_from(["pi", "pi/2", "-pi/2", "pi/4", "2*pi/3", "0", "1", "0.5deg", "30deg",
                         "100deg", "1e300", "1e-300^2", "sqrt(-1)", "atan2(0, 0)"]),
        st.floats(-3, 3, allow_nan=False).map(lambda v: f"{v:.6g}"),
        *([st.sampled_from(names)] if names else []),
    )
    return st.recursive(
        atoms,
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from("+-*/^"), inner).map(
                lambda t: f"({t[0]} {t[1]} {t[2]})"),
            st.tuples(st.sampled_from(["sin", "cos", "tan", "sqrt"]), inner).map(
                lambda t: f"{t[0]}({t[1]})"),
            st.tuples(inner, inner).map(lambda t: f"atan2({t[0]}, {t[1]})"),
            inner.map(lambda e: f"-{e}"),
        ),
        max_leaves=6,
    )


_TEXT = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)),
                max_size=12)
_JUNK = st.one_of(st.none(), st.booleans(), _TEXT, st.lists(st.integers(), max_size=2),
                  st.dictionaries(st.sampled_from(["a", "value"]), st.integers(), max_size=2))


def _mostly(valid: st.SearchStrategy, other: st.SearchStrategy) -> st.SearchStrategy:
    """``valid`` nine times in ten, or more (Hypothesis favours small integers: the rare
    branch is the largest), so that most documents get past their first fields."""
    return st.integers(0, 9).flatmap(lambda k: valid if k < 9 else other)


@st.composite
def documents(draw, hostile: bool | None = None) -> dict:
    """A TOML document as parsed: every field valid nine times in ten, else hostile (a bad
    name, an expression with huge, tiny, complex or undefined values, a wrong type); half of
    the documents are hostile only in their values (expressions and numbers); ``hostile``
    drawn unless given."""
    hostile = draw(st.booleans()) if hostile is None else hostile

    def rare(n: int) -> bool:
        return hostile and draw(st.integers(0, n)) == n

    def maybe(valid: st.SearchStrategy, other: st.SearchStrategy) -> st.SearchStrategy:
        return _mostly(valid, other) if hostile else valid

    names = draw(st.lists(maybe(st.sampled_from(PARAM_NAMES), st.sampled_from(BAD_NAMES)),
                          unique=True, max_size=4))
    good = [n for n in names if n in PARAM_NAMES]
    parameters = {}
    for name in names:
        spec = {"value": draw(maybe(st.floats(0.01, 1.0), st.one_of(_number(),
                                                                        _expression([])))),
                "unit": draw(maybe(st.just("m"), st.sampled_from(["rad", "1", "mm", "kg",
                                                                    "m x%"])))}
        if rare(9):
            spec["positive"] = draw(st.one_of(st.booleans(), _JUNK))
        if rare(9):
            spec[draw(st.sampled_from(["latex", "description", "bogus"]))] = draw(_TEXT)
        parameters[name] = spec
    simple = st.sampled_from(good + ["0.05", "0.3", "pi/2", "-pi/4", "0"])
    value = maybe(simple, st.one_of(_expression(good), _number(), _JUNK))
    wheels = []
    for _ in range(draw(st.integers(1, 5))):
        kind = draw(maybe(st.sampled_from(["fixed", "steered", "castor", "swedish"]),
                            st.just("wheelie")))
        wheel = {"name": draw(maybe(st.sampled_from(WHEEL_NAMES),
                                      st.one_of(st.sampled_from(BAD_WHEEL_NAMES), _TEXT))),
                 "type": kind,
                 "radius": draw(maybe(st.sampled_from(good + ["0.05"]), value)),
                 "beta": draw(value),
                 "driven": draw(maybe(st.just(kind != "castor"), _JUNK))}
        if draw(st.booleans()):
            wheel.update(alpha=draw(value), l=draw(value))
        else:
            wheel.update(x=draw(value), y=draw(value))
        if kind == "swedish":
            wheel["gamma"] = draw(maybe(st.sampled_from(["0", "pi/4", "-30deg"]), value))
        if kind == "castor":
            wheel["offset"] = draw(value)
        for key in ("delta", "steer_limit", "steer_input", "label", "gamma", "offset"):
            if key not in wheel and rare(9):
                wheel[key] = draw(st.one_of(value, _JUNK))
        if rare(19):
            del wheel[draw(st.sampled_from(sorted(wheel)))]
        wheels.append(wheel)
    doc: dict = {"robot": {"name": draw(maybe(st.just("fuzz"), _TEXT))}}
    if rare(4):
        doc["robot"][draw(st.sampled_from(["title", "summary", "forward", "extra"]))] = draw(
            st.one_of(_TEXT, st.sampled_from(["mean", "least-squares"])))
    doc["parameters"] = parameters
    doc["wheels"] = wheels
    for table in ("physics", "calibration"):
        if rare(4):
            doc[table] = {draw(st.sampled_from(["mass", "friction", "source", "r", "L"])):
                          draw(st.one_of(_number(), value, _JUNK))}
    if rare(29):
        doc[draw(st.sampled_from(["robot", "wheels", "parameters"]))] = draw(_JUNK)
    return doc


# half of the examples each (hostile was drawn half of the time): two tests that xdist spreads
@pytest.mark.parametrize("hostile", [False, True])
@settings(max_examples=math.ceil(examples("documents") / 2), deadline=None, derandomize=True,
          phases=PHASES,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_any_document_is_refused_or_derives(hostile, data):
    doc = data.draw(documents(hostile), label="document")
    try:
        with _time_limit(EXAMPLE_SECONDS):
            robot = parse_robot(doc, "fuzz.toml")
            model = derive(robot)
    except SymkinError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith("fuzz.toml")
        event("refused: " + message.split(": ")[1].split("(")[0].split(".")[0].strip())
        return
    event("derived")
    values = dict(robot.nominal())
    values.update({s: 0.1 for s in model.steers})
    jsharp = np.array(model.jsharp.evaluate(values, 20).tolist(), dtype=float)
    assert np.all(np.isfinite(jsharp))


# -- plausible robots, end to end -------------------------------------------------------------

def _angle(draw) -> str:
    return draw(st.one_of(
        st.sampled_from(["0", "pi/2", "-pi/2", "pi", "pi/4", "-pi/4", "2*pi/3", "4*pi/3",
                         "pi/2 - atan2(W, L)", "100deg", "230deg"]),
        st.floats(-3.2, 3.2, allow_nan=False).map(lambda v: f"{v:.5g}"),
    ))


def _position(draw, x: str, y: str) -> dict:
    """A wheel position, Cartesian or (the same point) polar."""
    if draw(st.booleans()):
        return {"x": x, "y": y}
    return {"alpha": f"atan2({y}, {x})" if (x, y) != ("0", "0") else "0",
            "l": f"sqrt(({x})^2 + ({y})^2)"}


def _wheel(draw, name: str, kind: str, x: str, y: str, beta: str, driven: bool) -> dict:
    wheel = {"name": name, "type": kind, **_position(draw, x, y), "beta": beta,
             "radius": draw(st.sampled_from(["r", "r*1.1", "0.05", "r - 0.01"])),
             "driven": driven}
    if draw(st.booleans()):
        wheel["delta"] = draw(st.sampled_from(["0.5deg", "-2deg", "pi/360", "0", "5deg"]))
    return wheel


def _forward_beta(x: str, y: str) -> str:
    """beta of a wheel at (x, y) that rolls forward: pi/2 - alpha."""
    return "pi/2" if (x, y) == ("0", "0") else f"pi/2 - atan2({y}, {x})"


@st.composite
def robots(draw, kind: str | None = None) -> dict:
    """Plausible robots of the kinds users build (axle + castors or omniwheels, omni and
    mecanum platforms with any roller angles, cars with one or two steered wheels, swerve,
    skid-steer, cars with coupled Ackermann or parallel steering), with random geometry, radii,
    misalignments and steering limits, a quarter under the contact model, and random mixes;
    ``kind`` (one of ``KINDS``) drawn unless given."""
    parameters = {
        "r": {"value": draw(st.sampled_from([0.05, 0.1, 0.0895, 0.2])), "unit": "m"},
        "L": {"value": draw(st.floats(0.05, 1.0)), "unit": "m"},
        "W": {"value": draw(st.floats(0.05, 1.0)), "unit": "m"},
    }
    extra = draw(st.sampled_from(["", "M_E2", "E", "PI", "track", "x0"]))
    if extra:
        parameters[extra] = {"value": draw(st.floats(0.1, 2.0)), "unit": "1"}
    kind = kind or draw(st.sampled_from(KINDS))
    wheels: list[dict] = []
    steering: dict = {}
    forward = draw(st.sampled_from([None, None, None, "contact"]))
    if kind == "axle":  # two driven wheels on one axle, at x = a, and passive support
        a = draw(st.sampled_from(["0", "0.1", "-L/2"]))
        wheels += [_wheel(draw, "left", "fixed", a, "W", _forward_beta(a, "W"), True),
                   _wheel(draw, "right", "fixed", a, "-W", _forward_beta(a, "-W"), True)]
        for i in range(draw(st.integers(0, 2))):
            x = draw(st.sampled_from(["L", "-L"]))
            support = draw(st.sampled_from(["castor", "swedish"]))
            wheel = _wheel(draw, f"s{i}", support, x, f"{(-1) ** i}*W/3", "0", False)
            if support == "castor":
                wheel["offset"] = draw(st.sampled_from(["0.02", "-0.03", "L/10"]))
            else:
                wheel["gamma"] = "0"
            wheels.append(wheel)
    elif kind == "omni":  # Swedish wheels around the centre, any roller angle
        n = draw(st.integers(3, 6))
        for i in range(n):
            angle = draw(st.integers(0, 359).map(lambda v: f"{v}deg"))
            wheel = _wheel(draw, f"w{i + 1}", "swedish", f"L*cos({angle})", f"W*sin({angle})",
                           draw(st.sampled_from(["pi", "pi/2 - atan2(W, L)", "0", "pi/2"])),
                           True)
            wheel["gamma"] = draw(st.sampled_from(["0", "pi/4", "-pi/4", "30deg", "-60deg",
                                                   "80deg"]))
            wheels.append(wheel)
    elif kind == "car":  # a fixed rear axle and one or two steered front wheels
        wheels += [_wheel(draw, "rl", "fixed", "0", "W", "0", True),
                   _wheel(draw, "rr", "fixed", "0", "-W", "pi", True)]
        fronts = [("L", "0")] if draw(st.booleans()) else [("L", "W"), ("L", "-W")]
        for i, (x, y) in enumerate(fronts):
            wheel = _wheel(draw, f"f{i}", "steered", x, y, _forward_beta(x, y),
                           draw(st.booleans()))
            if draw(st.booleans()):
                wheel["steer_limit"] = draw(st.sampled_from(["40deg", "80deg", "10deg"]))
            wheels.append(wheel)
        if len(fronts) == 1 and forward is None and draw(st.booleans()):
            forward = "mean"
    elif kind == "skid":  # two or three fixed driven wheels a side: turns by slipping
        forward = "contact"
        xs = ["L", "-L"] if draw(st.booleans()) else ["L", "0", "-L"]
        for side, y in (("l", "W"), ("r", "-W")):
            for i, x in enumerate(xs):
                wheels.append(_wheel(draw, f"{side}{i}", "fixed", x, y, _forward_beta(x, y),
                                     True))
    elif kind == "coupled":  # a car whose front wheels follow one input
        wheels += [_wheel(draw, "rl", "fixed", "0", "W", "0", True),
                   _wheel(draw, "rr", "fixed", "0", "-W", "pi", True)]
        steering["sigma"] = {"x": "L", "y": 0}
        if draw(st.booleans()):
            steering["sigma"]["limit"] = draw(st.sampled_from(["30deg", "60deg"]))
        ackermann = draw(st.booleans())
        if not ackermann:
            forward = "contact"  # parallel steering is refused otherwise
        for i, y in enumerate(["W", "-W"]):
            wheel = _wheel(draw, f"f{i}", "steered", "L", y, _forward_beta("L", y),
                           draw(st.booleans()))
            sign = "-" if y == "W" else "+"
            wheel["steer_angle"] = (f"atan2(L*sin(sigma), L*cos(sigma) {sign} W*sin(sigma))"
                                    if ackermann else "sigma")
            wheels.append(wheel)
    elif kind == "swerve":  # independently steered driven modules
        corners = [("L", "W"), ("L", "-W"), ("-L", "W"), ("-L", "-W")]
        for i, (x, y) in enumerate(corners[:draw(st.integers(2, 4))]):
            wheel = _wheel(draw, f"m{i}", "steered", x, y, _forward_beta(x, y), True)
            if draw(st.booleans()):
                wheel["steer_limit"] = draw(st.sampled_from(["100deg", "180deg"]))
            wheels.append(wheel)
    else:  # anything: mostly refused, sometimes a robot nobody planned
        for i in range(draw(st.integers(2, 5))):
            wheel_kind = draw(st.sampled_from(["fixed", "steered", "castor", "swedish"]))
            x = draw(st.sampled_from(["L", "-L", "0", "W/2", "0.1"]))
            y = draw(st.sampled_from(["W", "-W", "0", "L/2", "-0.2"]))
            wheel = _wheel(draw, f"w{i + 1}", wheel_kind, x, y, _angle(draw),
                           wheel_kind != "castor" and draw(st.booleans()))
            if wheel_kind == "swedish":
                wheel["gamma"] = draw(st.sampled_from(["0", "pi/4", "-89.95deg", "80deg"]))
            if wheel_kind == "castor":
                wheel["offset"] = "0.02"
            wheels.append(wheel)
        if not any(w["driven"] for w in wheels):
            wheels[0]["driven"] = wheels[0]["type"] != "castor"
    robot = {"name": "fuzz", "title": draw(st.sampled_from(["Fuzzed robot", "Bürger’s bot"]))}
    if forward:
        robot["forward"] = forward
    if forward == "contact" and draw(st.booleans()):
        parameters["lateral_weight"] = {"value": draw(st.sampled_from([0.2, 1.0, 3.0])),
                                        "unit": "1"}
    return {"robot": robot, "parameters": parameters, "wheels": wheels, "steering": steering}


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    text = str(value).replace("\\", "\\\\").replace('"', '\\"')
    return f'"{text}"'


def to_toml(doc: dict) -> str:
    """The document as TOML text (tables of scalars, parameter tables, [[wheels]])."""
    lines = ["[robot]"] + [f"{k} = {_toml_value(v)}" for k, v in doc["robot"].items()]
    for name, spec in doc["parameters"].items():
        lines += ["", f"[parameters.{name}]"] + [f"{k} = {_toml_value(v)}"
                                                  for k, v in spec.items()]
    for name, spec in doc.get("steering", {}).items():
        lines += ["", f"[steering.{name}]"] + [f"{k} = {_toml_value(v)}"
                                                for k, v in spec.items()]
    for wheel in doc["wheels"]:
        lines += ["", "[[wheels]]"] + [f"{k} = {_toml_value(v)}" for k, v in wheel.items()]
    return "\n".join(lines) + "\n"


def _compile(header: Path) -> None:
    """The header compiled once besides the check's build (C99 double, which it runs): as C++17
    in float. ``-nostdinc++`` gives C++ the C library's <math.h> (the only header it includes)
    rather than libstdc++'s, which overloads sin(float) and the like: a float calling a double
    function then narrows and fails (-Wconversion) as it does in C with -Wdouble-promotion, so
    this one compile keeps both former checks (C float, C++17 double) and costs a third of
    the C++ one alone."""
    flags = ["-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wshadow",
             "-Wconversion", "-Wdouble-promotion", "-nostdinc++"]
    result = subprocess.run(
        ["g++", *flags, "-DFUZZ_REAL=float", "-fsyntax-only", "-x", "c++", str(header)],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[:3000]


# the ci profile's robots shared out over the kinds (at least as many as one test drew)
@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=math.ceil(examples("robots") / len(KINDS)), deadline=None,
          derandomize=True, phases=PHASES,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_any_robot_is_refused_or_passes_check(kind, data):
    require_tool("gcc")
    require_tool("g++")
    require_module("mujoco")
    _robot_is_refused_or_passes_check(data.draw(robots(kind), label="robot"))


def _robot_is_refused_or_passes_check(doc: dict) -> None:
    with tempfile.TemporaryDirectory() as tmp, _time_limit(2 * EXAMPLE_SECONDS):
        folder = Path(tmp)
        path = folder / "fuzz.toml"
        path.write_text(to_toml(doc), encoding="utf-8")
        try:
            model = derive(load_robot(path))
        except SymkinError as exc:
            assert "\n" not in str(exc) and str(exc).startswith(str(path))
            event("refused: " + str(exc).split(": ")[1].split("[")[0].split(".")[0])
            return
        event(f"checked: {len(model.robot.wheels)} wheels, type "
              f"{model.structure.campion_type}")
        files = render_targets(model, ["numpy", "casadi", "c", "latex", "markdown", "mjcf"])
        generated = folder / "generated"  # as symkin derive --out writes: <out>/<robot>/
        write_files(generated / "fuzz", files)
        _compile(generated / "fuzz" / "fuzz.h")
        notices: list[str] = []
        # the files just written are checked (their provenance too), not rendered again: the
        # check imports the NumPy and CasADi modules, compiles and runs the C, loads the MJCF
        rows = run_check(model, samples=3, seed=1, generated=generated,
                         targets=["numpy", "casadi", "c", "mjcf"], notices=notices)
        failed = [f"{r.check} ({r.target}): {r.error:.2e}" for r in rows if not r.passed]
        assert not failed, f"{failed} {notices}"
        assert {r.target for r in rows} == {"numpy", "casadi", "c", "mjcf"}
