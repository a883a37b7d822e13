"""The generated C headers: strict compilation, values against NumPy, error codes, Cortex-M,
qemu-arm, cppcheck and sanitizers."""

import math
import re
import subprocess

import numpy as np
import pytest

from symkin.printing.functions import function_specs
from symkin.verify.reference import call_args, call_numpy, draw_samples, relative_error
from tests.conftest import PRESETS, model_of, require_tool
from tests.targets.c_harness import (
    STRICT,
    CLibrary,
    beyond_steering_limit,
    not_achievable,
    write_header,
)

TOLERANCE = {"double": 1e-12, "float": 1e-5}


@pytest.fixture(scope="module")
def libraries(tmp_path_factory):
    cache = {}

    def get(name, precision):
        if (name, precision) not in cache:
            require_tool("gcc")
            folder = tmp_path_factory.mktemp(f"c-{name}-{precision}")
            cache[name, precision] = CLibrary(model_of(name), folder, precision)
        return cache[name, precision]

    return get


# (mode, compiler, flags): ISO C, gcc's default GNU C, ISO C++ and GNU C++; each strict
STRICT_WARNINGS = ["-Wall", "-Wextra", "-Werror", "-pedantic", "-Wshadow", "-Wconversion"]
MODES = [
    ("c99", "gcc", STRICT),
    ("c11", "gcc", ["-std=c11", *STRICT_WARNINGS]),
    ("gnu17", "gcc", STRICT_WARNINGS),  # gcc's default: M_E, M_PI_2, linux, unix are macros
    ("c++17", "g++", ["-x", "c++", "-std=c++17", *STRICT_WARNINGS]),
    ("gnu++17", "g++", ["-x", "c++", "-std=gnu++17", *STRICT_WARNINGS]),
]


def compile_in_every_mode(header, folder):
    """Compile a translation unit that includes ``header`` in every mode of MODES, in double
    and in float (-Wdouble-promotion); returns the failures as (mode, precision, stderr)."""
    prefix = header.stem.upper()
    source = folder / "use.c"
    source.write_text(f'#include "{header.name}"\nint main(void) {{ return 0; }}\n')
    failures = []
    for mode, compiler, flags in MODES:
        for precision in ("double", "float"):
            extra = [f"-D{prefix}_REAL=float", "-Wdouble-promotion"] if precision == "float" \
                else []
            result = subprocess.run([require_tool(compiler), *flags, *extra, "-c", str(source),
                                     "-o", str(folder / "use.o")], cwd=folder,
                                    capture_output=True, text=True)
            if result.returncode != 0:
                failures.append((mode, precision, result.stderr))
    return failures


@pytest.mark.parametrize("name", PRESETS)
def test_header_compiles_strictly_in_iso_and_gnu_c_and_cpp(name, tmp_path):
    header = write_header(model_of(name), tmp_path)
    assert compile_in_every_mode(header, tmp_path) == []


# names that resemble reserved ones but are not: <math.h> has M_E, not M_E2; PI, E and
# HUGE2 are nobody's macros; mybot_gain is not a generated identifier; C is case-sensitive
LEGAL_NAMES_ROBOT = """
[robot]
name = "mybot"

[parameters.M_E2]
value = 0.10
unit = "m"

[parameters.PI]
value = 0.40
unit = "m"

[parameters.E]
value = 0.50
unit = "m"

[parameters.HUGE2]
value = 0.02
unit = "m"

[parameters.mybot_gain]
value = 1.5
unit = "1"

[parameters.mybot_OK]
value = 0.01
unit = "m"

[[wheels]]
name = "front"
type = "steered"
x = "E + HUGE2"
y = 0
beta = "pi/2"
radius = "M_E2 * mybot_gain"
driven = true
steer_input = "M_PI3"
steer_limit = "80deg"

[[wheels]]
name = "rear_left"
type = "fixed"
alpha = "pi/2"
l = "PI/2 + mybot_OK"
beta = 0
radius = "M_E2"
driven = true

[[wheels]]
name = "rear_right"
type = "fixed"
alpha = "-pi/2"
l = "PI/2 + mybot_OK"
beta = "pi"
radius = "M_E2"
driven = true
"""


def test_names_that_are_not_reserved_compile_in_every_mode(tmp_path):
    from symkin import derive, load_robot
    from symkin.description.names import check_generated_clash, check_identifier

    names = ["M_E2", "PI", "E", "HUGE2", "mybot_gain", "mybot_OK", "M_PI3"]
    assert [check_identifier(n) for n in names] == [None] * len(names)
    assert [check_generated_clash(n, "mybot") for n in names] == [None] * len(names)
    path = tmp_path / "mybot.toml"
    path.write_text(LEGAL_NAMES_ROBOT)
    model = derive(load_robot(path), wheel_speed="angular")  # the radius is used
    header = write_header(model, tmp_path)
    text = header.read_text()
    # each name is a struct field and, where a function needs it, a local
    for name in ("M_E2", "PI", "E", "HUGE2", "mybot_gain", "mybot_OK"):
        assert f"MYBOT_REAL {name}; /**<" in text
        assert f"const MYBOT_REAL {name} = p->{name};" in text
    assert "const MYBOT_REAL M_PI3 = u[3];" in text
    assert compile_in_every_mode(header, tmp_path) == []


def test_a_parameter_named_like_a_header_macro_is_refused(tmp_path):
    """MYBOT_OK as a parameter breaks the header; check_generated_clash (which the loader
    calls) refuses it, and so does the loader once it is wired in."""
    from symkin import SymkinError, derive, load_robot
    from symkin.description.names import check_generated_clash

    assert check_generated_clash("MYBOT_OK", "mybot") == (
        "'MYBOT_OK' is reserved: a macro of the generated header mybot.h")
    path = tmp_path / "mybot.toml"
    path.write_text(LEGAL_NAMES_ROBOT.replace("mybot_OK", "MYBOT_OK"))
    try:
        model = derive(load_robot(path))
    except SymkinError as exc:
        assert "a macro of the generated header mybot.h" in str(exc)
        return
    failures = compile_in_every_mode(write_header(model, tmp_path), tmp_path)
    assert len(failures) == 2 * len(MODES)  # the reason the name is reserved
    assert "MYBOT_OK" in failures[0][2]


def test_header_contract(tmp_path):
    text = write_header(model_of("mecanum"), tmp_path).read_text()
    assert "#ifndef MECANUM_H" in text and 'extern "C"' in text
    assert "M_PI" not in text and "malloc" not in text
    assert [line for line in text.splitlines() if line.startswith("#include")] == [
        "#include <math.h>"]
    assert "typedef struct {" in text and "} mecanum_params_t;" in text
    assert "MECANUM_REAL delta_rear_right; /**< mounting misalignment" in text
    assert "static inline MECANUM_NONNULL int mecanum_fk_local(const mecanum_params_t *p, " \
           "const MECANUM_REAL u[4], MECANUM_REAL twist[3])" in text
    assert "Operations:" in text and "\\f$ \\xi = J^{\\#} u \\f$" in text
    float_text = write_header(model_of("mecanum"), tmp_path / "f", "float").read_text()
    assert "#define MECANUM_REAL float" in float_text


# the NumPy module warns about IK angles beyond a limit, which C refuses, and about twists the
# contact IK cannot achieve, which C reports: expected here
@pytest.mark.filterwarnings("ignore:.*beyond its limit")
@pytest.mark.filterwarnings("ignore:.*not achievable")
@pytest.mark.parametrize("prepared", [False, True], ids=["direct", "prepared"])
@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", PRESETS)
def test_c_matches_numpy_with_random_misalignment(name, precision, prepared, libraries,
                                                  numpy_of):
    """Every function, and its _prepared variant after <robot>_prepare, against NumPy."""
    lib, mod = libraries(name, precision), numpy_of(name)
    model = model_of(name)
    checked = 0
    for s in draw_samples(model, 25, seed=11):
        params = s.params
        if precision == "float":  # the reference sees the same rounded inputs
            params = {k: float(np.float32(v)) for k, v in params.items()}
        for spec in function_specs(model):
            args = call_args(spec, s)
            if precision == "float":
                args = [a.astype(np.float32).astype(np.float64) for a in args]
            expected = call_numpy(getattr(mod, spec.name), spec, args, params)
            status, value = lib.call(spec.name, *args, params=params, prepared=prepared)
            if beyond_steering_limit(model, spec, args, expected):
                assert status == lib.ERR_STEER_LIMIT, spec.name
                continue
            missed = not_achievable(mod, spec, args, expected, params)
            assert status == (lib.ERR_UNACHIEVABLE if missed else lib.OK), (spec.name, status)
            err = relative_error(value, expected)
            assert err <= TOLERANCE[precision], (spec.name, err)
            checked += 1
    assert checked > 100


@pytest.mark.parametrize("precision", ["double", "float"])
def test_euler_step_is_the_odometry_update(precision, libraries, numpy_of):
    lib, mod = libraries("mecanum", precision), numpy_of("mecanum")
    pose, u, dt = np.array([0.3, -0.2, 0.7]), np.array([0.4, 0.5, 0.6, 0.1]), 0.01
    status, new = lib.euler_step(pose, u, dt)
    assert status == lib.OK
    expected = pose + dt * mod.fk_global(pose, u)
    assert np.allclose(new, expected, rtol=TOLERANCE[precision], atol=TOLERANCE[precision])


SENTINEL = 7.25  # what the output arrays hold before a call: an error must leave it there


def _untouched(out) -> bool:
    return bool(np.all(out == SENTINEL))


def test_singular_configuration_returns_an_error_and_writes_nothing(libraries):
    lib = libraries("diffdrive", "double")
    status, out = lib.call("fk_local", np.array([1.0, 2.0]), params={"L": 0.0}, fill=SENTINEL)
    assert status == lib.ERR_SINGULAR and _untouched(out)
    status, pose = lib.euler_step(np.zeros(3), np.array([1.0, 2.0]), 0.01, params={"L": 0.0})
    assert status == lib.ERR_SINGULAR and np.array_equal(pose, np.zeros(3))
    mec = libraries("mecanum", "double")
    status, out = mec.call("jacobian_fk", params={"L": 0.2, "W": -0.2}, fill=SENTINEL)
    assert status == mec.ERR_SINGULAR and _untouched(out)  # k = L + W = 0


def test_a_singular_geometry_fails_once_in_prepare(libraries):
    """mecanum with L + W = 0: J has a zero column, J^T J is singular. <robot>_prepare returns
    ERR_SINGULAR and leaves the prepared values alone; the prepared defaults are the
    values the direct functions use."""
    import ctypes

    mec = libraries("mecanum", "double")
    pp = mec.Prepared()
    for field, _ in pp._fields_:
        setattr(pp, field, SENTINEL)
    status = mec.lib.sk_prepare(ctypes.byref(mec.params({"L": 0.2, "W": -0.2})),
                                ctypes.byref(pp))
    assert status == mec.ERR_SINGULAR
    assert all(getattr(pp, field) == SENTINEL for field, _ in pp._fields_)
    status, pp = mec.prepare({"delta_front_left": 0.02})
    assert status == mec.OK
    u = np.array([0.4, 0.5, 0.6, 0.1])
    # the same values (not necessarily the same rounding: the product is associated
    # differently once J# is a prepared value)
    assert np.allclose(mec.call("fk_local", u, params={"delta_front_left": 0.02})[1],
                       mec.call("fk_local", u, params={"delta_front_left": 0.02},
                                prepared=True)[1], rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_euler_step_prepared_is_euler_step(precision, libraries):
    lib = libraries("ackermann", precision)
    pose, u, dt = np.array([0.3, -0.2, 0.7]), np.array([0.4, 0.5, 0.2]), 0.01
    params = {"delta_rear_left": 0.01}
    direct = lib.euler_step(pose, u, dt, params)
    prepared = lib.euler_step(pose, u, dt, params, prepared=True)
    assert direct[0] == prepared[0] == lib.OK
    assert np.allclose(direct[1], prepared[1], rtol=TOLERANCE[precision], atol=0)
    beyond = np.array([0.4, 0.5, 1.2])  # 69 deg: beyond the 40 deg limit
    status, new = lib.euler_step(pose, beyond, dt, prepared=True)
    assert status == lib.ERR_STEER_LIMIT and np.array_equal(new, pose.astype(lib.dtype))


@pytest.mark.parametrize("prepared", [False, True], ids=["direct", "prepared"])
@pytest.mark.parametrize("name", PRESETS)
def test_a_nan_or_infinity_in_any_input_is_refused_and_nothing_is_written(
        name, prepared, libraries, numpy_of):
    """Every function tests every result, not only the values that divide: a NaN or an
    infinity in any argument component gives ERR_SINGULAR with the output untouched whenever
    the model's value (the NumPy module's) is not finite, and the unchanged value when the
    function does not read that component; an infinite steering angle exceeds any limit."""
    import warnings

    lib, mod, model = libraries(name, "double"), numpy_of(name), model_of(name)
    limited = {s for s, limit in model.robot.steer_limits.items() if limit is not None}
    (sample,) = draw_samples(model, 1, seed=5)
    outcomes = {lib.OK: 0, lib.ERR_SINGULAR: 0, lib.ERR_STEER_LIMIT: 0,
                lib.ERR_UNACHIEVABLE: 0}
    for spec in function_specs(model):
        for k, arg in enumerate(spec.arguments):
            for index, component in enumerate(arg.components):
                for bad in (math.nan, math.inf, -math.inf):
                    args = [np.array(a, dtype=float) for a in call_args(spec, sample)]
                    args[k][index] = bad
                    with warnings.catch_warnings(), np.errstate(all="ignore"):
                        warnings.simplefilter("ignore")
                        expected = np.asarray(call_numpy(getattr(mod, spec.name), spec, args,
                                                         sample.params), dtype=float)
                    status, out = lib.call(spec.name, *args, params=sample.params,
                                           fill=SENTINEL, prepared=prepared)
                    where = (spec.name, component.name, bad)
                    outcomes[status] += 1
                    if component in limited and math.isinf(bad):
                        assert status == lib.ERR_STEER_LIMIT and _untouched(out), where
                    elif not np.all(np.isfinite(expected)):
                        assert status == lib.ERR_SINGULAR and _untouched(out), where
                    elif beyond_steering_limit(model, spec, args, expected):  # the IK's angle
                        assert status == lib.ERR_STEER_LIMIT and _untouched(out), where
                    else:  # a component the function does not read (x, y of fk_global)
                        missed = not_achievable(mod, spec, args, expected, sample.params)
                        assert status == (lib.ERR_UNACHIEVABLE if missed else lib.OK), where
                        assert relative_error(out, expected) <= 1e-12, where
    assert outcomes[lib.ERR_SINGULAR] >= 30 and \
        outcomes[lib.OK] + outcomes[lib.ERR_UNACHIEVABLE] >= 6


@pytest.mark.parametrize("name", ["mecanum", "ackermann"])
def test_a_nan_parameter_is_refused(name, libraries):
    lib, model = libraries(name, "double"), model_of(name)
    (sample,) = draw_samples(model, 1, seed=6)
    spec = next(s for s in function_specs(model) if s.name == "fk_local")
    for pname in ("L", "W", f"delta_{model.robot.wheels[0].name}"):
        status, out = lib.call("fk_local", *call_args(spec, sample),
                               params={**sample.params, pname: math.nan}, fill=SENTINEL)
        assert status == lib.ERR_SINGULAR and _untouched(out), pname


@pytest.mark.parametrize("precision", ["double", "float"])
def test_euler_step_refuses_a_non_finite_pose_and_leaves_the_pose(precision, libraries):
    lib = libraries("mecanum", precision)
    u = np.array([0.4, 0.5, 0.6, 0.1])
    pose = np.array([0.3, -0.2, 0.7])
    for bad_pose in ([0.3, -0.2, math.inf],  # cos(inf): fk_global refuses
                     [math.inf, -0.2, 0.7]):  # x is no input of fk_global
        status, new = lib.euler_step(np.array(bad_pose), u, 0.01)
        assert status == lib.ERR_SINGULAR, bad_pose
        as_given = np.array(bad_pose).astype(lib.dtype).astype(np.float64)
        assert np.array_equal(new, as_given), bad_pose
    status, new = lib.euler_step(pose, u, 0.0)  # dt = 0 is a valid (empty) step
    assert status == lib.OK and np.allclose(new, pose, rtol=0, atol=1e-7)


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("prepared", [False, True])
def test_euler_step_refuses_a_negative_or_non_finite_dt(precision, prepared, libraries):
    """A negative dt is a clock that ran backwards: ERR_TIME_STEP, the pose untouched, before
    anything else is checked (a steering input beyond its limit too)."""
    lib = libraries("ackermann", precision)
    pose = np.array([0.3, -0.2, 0.7])
    as_given = pose.astype(lib.dtype).astype(np.float64)
    for dt in (-1.0, -1e-30, -math.inf, math.inf, math.nan):
        for steer in (0.2, math.pi / 2):  # within and beyond the 40 deg limit
            status, new = lib.euler_step(pose, np.array([1.0, 1.0, steer]), dt,
                                         prepared=prepared)
            assert status == lib.ERR_TIME_STEP == -3, (dt, steer)
            assert np.array_equal(new, as_given), (dt, steer)
    # dt = 0 and -0.0: the pose as it was; a positive dt: the Euler step, x += dt * v cos(theta)
    for dt in (0.0, -0.0):
        status, new = lib.euler_step(pose, np.array([1.0, 1.0, 0.2]), dt, prepared=prepared)
        assert status == lib.OK and np.array_equal(new, as_given), dt
    status, new = lib.euler_step(pose, np.array([1.0, 1.0, 0.0]), 0.5, prepared=prepared)
    assert status == lib.OK
    assert new == pytest.approx([0.3 + 0.5 * math.cos(0.7), -0.2 + 0.5 * math.sin(0.7), 0.7],
                                rel=TOLERANCE[precision])


STEERING_FUNCTIONS = ("fk_local", "fk_global", "jacobian_ik", "jacobian_fk", "dfdq", "dfdu",
                      "wheel_angles")


@pytest.mark.parametrize("precision", ["double", "float"])
def test_a_steering_input_beyond_the_limit_is_refused(precision, libraries, numpy_of):
    """Ackermann (40 deg limit): 90 deg used to give omega = 2.7e16 with OK."""
    lib, mod, model = libraries("ackermann", precision), numpy_of("ackermann"), \
        model_of("ackermann")
    specs = {s.name: s for s in function_specs(model)}
    (sample,) = draw_samples(model, 1, seed=7)
    limit = math.radians(40)
    for angle in (math.pi / 2, -math.pi / 2, 1.0001 * limit, -1.0001 * limit, math.pi):
        arrays = {**sample.arrays, "u": np.r_[sample.arrays["u"][:2], angle],
                  "steering": np.array([angle])}
        for name in STEERING_FUNCTIONS:
            args = [arrays[a.name] for a in specs[name].arguments]
            status, out = lib.call(name, *args, params=sample.params, fill=SENTINEL)
            assert (status, _untouched(out)) == (lib.ERR_STEER_LIMIT, True), (name, angle)
        status, pose = lib.euler_step(sample.arrays["pose"], arrays["u"], 0.01)
        assert status == lib.ERR_STEER_LIMIT
        assert np.allclose(pose, sample.arrays["pose"], rtol=1e-7, atol=0), angle
    # at the limit itself and within it: the values, unchanged
    tolerance = TOLERANCE[precision]
    for angle in (limit * (1 - 1e-6), -limit * (1 - 1e-6), 0.3):
        arrays = {**sample.arrays, "u": np.r_[sample.arrays["u"][:2], angle],
                  "steering": np.array([angle])}
        for name in STEERING_FUNCTIONS:
            args = [arrays[a.name] for a in specs[name].arguments]
            if precision == "float":
                args = [a.astype(np.float32).astype(np.float64) for a in args]
            params = sample.params if precision == "double" else {
                k: float(np.float32(v)) for k, v in sample.params.items()}
            status, out = lib.call(name, *args, params=params)
            expected = call_numpy(getattr(mod, name), specs[name], args, params)
            assert status == lib.OK, (name, angle)
            assert relative_error(out, expected) <= tolerance, (name, angle)


def test_tricycle_steering_limit_applies_to_its_input(libraries):
    lib = libraries("tricycle", "double")
    status, twist = lib.call("fk_local", np.array([1.0, math.radians(79.9)]), fill=SENTINEL)
    assert status == lib.OK and twist[0] == pytest.approx(math.cos(math.radians(79.9)))
    status, twist = lib.call("fk_local", np.array([1.0, math.radians(80.1)]), fill=SENTINEL)
    assert status == lib.ERR_STEER_LIMIT and _untouched(twist)


def test_ackermann_ik_refuses_steering_beyond_the_limit(libraries):
    lib = libraries("ackermann", "double")
    status, u = lib.call("ik_local", np.array([1.0, 0.0, 0.5]))  # atan(0.6 * 0.5) = 16.7 deg
    assert status == lib.OK and u[2] == pytest.approx(math.atan(0.3), abs=1e-15)
    # turn on the spot: 90 deg
    status, out = lib.call("ik_local", np.array([0.0, 0.0, 0.5]), fill=SENTINEL)
    assert status == lib.ERR_STEER_LIMIT and _untouched(out)


def test_pointer_arguments_are_marked_nonnull(tmp_path):
    gcc = require_tool("gcc")
    header = write_header(model_of("mecanum"), tmp_path)
    source = tmp_path / "null.c"
    source.write_text(f'#include "{header.name}"\n'
                      "int call_with_null(MECANUM_REAL twist[3]);\n"
                      "int call_with_null(MECANUM_REAL twist[3])\n"
                      "{ return mecanum_fk_local(0, 0, twist); }\n")
    base = [gcc, *STRICT, "-c", str(source), "-o", str(tmp_path / "null.o")]
    result = subprocess.run(base, cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode != 0
    assert "argument 1 null where non-null expected" in result.stderr
    assert "argument 2 null where non-null expected" in result.stderr
    # a compiler without the attribute (or a caller who wants none) defines it empty
    result = subprocess.run([*base, "-DMECANUM_NONNULL="], cwd=tmp_path, capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stderr


def test_header_documents_what_is_checked_and_what_is_the_callers_duty(tmp_path):
    text = write_header(model_of("ackermann"), tmp_path).read_text()
    preamble = text[:text.index("#ifndef ACKERMANN_H")]
    assert "given (u, steering) or computed (IK). Limits: steer +-40 deg." in preamble
    assert "a NaN or\n *     infinite input or parameter" in preamble
    assert "NULL is the caller's error and is not checked" in preamble
    assert "#define ACKERMANN_NONNULL __attribute__((nonnull))" in text
    fk_local = text[text.index("int ackermann_fk_local("):]
    fk_local = fk_local[:fk_local.index("\n}\n")]
    # the limit is tested first, then every result, before anything is written
    assert fk_local.index("ACKERMANN_FABS(steer) > ACKERMANN_LIT(0.69813170079773179)") \
        < fk_local.index("isfinite(_out0)") < fk_local.index("twist[0] = _out0;")
    assert "return ACKERMANN_ERR_STEER_LIMIT; /* steer beyond +-40 deg */" in fk_local
    assert "isfinite(_x2) && isfinite(_x4) && isfinite(_out0) && isfinite(_out2)" in fk_local


def test_fast_math_is_refused_at_compile_time(tmp_path):
    gcc = require_tool("gcc")
    header = write_header(model_of("diffdrive"), tmp_path)
    source = tmp_path / "use.c"
    source.write_text(f'#include "{header.name}"\nint main(void) {{ return 0; }}\n')
    result = subprocess.run([gcc, "-std=c99", "-ffast-math", "-c", str(source), "-o",
                             str(tmp_path / "use.o")], cwd=tmp_path, capture_output=True,
                            text=True)
    assert result.returncode != 0 and "ffinite-math-only" in result.stderr
    result = subprocess.run([gcc, "-std=c99", "-ffast-math", "-DDIFFDRIVE_ALLOW_FINITE_MATH",
                             "-c", str(source), "-o", str(tmp_path / "use.o")], cwd=tmp_path,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_check_shows_the_compiler_error_of_a_broken_header(tmp_path):
    from symkin.verify.check import run_check

    require_tool("gcc")
    model = model_of("diffdrive")
    folder = tmp_path / "generated"
    header = write_header(model, folder / "diffdrive")
    text = header.read_text()
    header.write_text(text.replace("= p->L;", "= p->L_missing;", 1))
    notices: list[str] = []
    rows = run_check(model, samples=2, generated=folder, targets=["c"], notices=notices)
    assert rows and all(not r.passed for r in rows if r.target == "c")
    start = notices.index(f"c: compiling {header} failed; the compiler says:")
    shown = notices[start + 1:]
    assert any("error:" in line and "L_missing" in line for line in shown), notices
    assert all(line.startswith("c:   ") for line in shown)
    # many errors: the first 15 lines, then how many more
    header.write_text(text.replace("p->", "p."))
    notices = []
    run_check(model, samples=1, generated=folder, targets=["c"], notices=notices)
    start = notices.index(f"c: compiling {header} failed; the compiler says:")
    assert len(notices) - start == 1 + 15 + 1
    assert re.fullmatch(r"c:   \.\.\. \(\d+ more lines\)", notices[-1])


def test_check_accepts_the_steering_error_for_a_steering_input_beyond_the_limit():
    from symkin.verify.check import _beyond_steering_limit

    model = model_of("ackermann")  # steer: +-40 deg
    specs = {s.name: s for s in function_specs(model)}
    u_over, u_within = np.array([0.5, 0.5, 0.8]), np.array([0.5, 0.5, 0.6])
    for name in ("fk_local", "dfdu", "jacobian_fk"):
        args = {"u": u_over, "pose": np.zeros(3), "steering": u_over[2:]}
        over = [args[a.name] for a in specs[name].arguments]
        args = {"u": u_within, "pose": np.zeros(3), "steering": u_within[2:]}
        within = [args[a.name] for a in specs[name].arguments]
        value = np.zeros(specs[name].output.shape)
        assert _beyond_steering_limit(model, specs[name], value, over) is True
        assert _beyond_steering_limit(model, specs[name], value, within) is False
    # the IK: the computed angle (the reference value) decides, as before
    twist = [np.array([0.0, 0.0, 0.5])]
    assert _beyond_steering_limit(model, specs["ik_local"], np.array([0.0, 0.0, 1.5]), twist)
    assert not _beyond_steering_limit(model, specs["ik_local"], np.array([1.0, 1.0, 0.3]),
                                      twist)
    # an unlimited robot never excuses the error
    swerve = model_of("swerve4")
    spec = next(s for s in function_specs(swerve) if s.name == "fk_local")
    assert not _beyond_steering_limit(swerve, spec, np.zeros(3),
                                      [np.r_[np.zeros(4), np.full(4, 3.0)]])
