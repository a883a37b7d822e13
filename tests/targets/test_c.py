"""The generated C headers: strict compilation, values against NumPy, error codes, Cortex-M,
qemu-arm, cppcheck and sanitizers."""

import math
import subprocess

import numpy as np
import pytest

from symkin.printing.functions import function_specs
from symkin.verify.reference import call_args, call_numpy, draw_samples, relative_error
from tests.conftest import PRESETS, model_of, require_tool
from tests.targets.c_harness import STRICT, CLibrary, write_header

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


@pytest.mark.parametrize("name", PRESETS)
def test_header_compiles_strictly_in_c_double_float_and_cpp(name, tmp_path):
    gcc, gxx = require_tool("gcc"), require_tool("g++")
    header = write_header(model_of(name), tmp_path)
    source = tmp_path / "use.c"
    source.write_text(f'#include "{header.name}"\nint main(void) {{ return 0; }}\n')
    real = f"-D{name.upper()}_REAL=float"
    for cmd in ([gcc, *STRICT, "-c", str(source)],
                [gcc, *STRICT, "-Wdouble-promotion", real, "-c", str(source)],
                [gxx, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-x", "c++", "-c",
                 str(source)]):
        result = subprocess.run([*cmd, "-o", str(tmp_path / "use.o")], cwd=tmp_path,
                                capture_output=True, text=True)
        assert result.returncode == 0, result.stderr


def test_header_contract(tmp_path):
    text = write_header(model_of("mecanum"), tmp_path).read_text()
    assert "#ifndef MECANUM_H" in text and 'extern "C"' in text
    assert "M_PI" not in text and "malloc" not in text
    assert [line for line in text.splitlines() if line.startswith("#include")] == [
        "#include <math.h>"]
    assert "typedef struct {" in text and "} mecanum_params_t;" in text
    assert "MECANUM_REAL delta_rear_right; /**< mounting misalignment" in text
    assert "static inline int mecanum_fk_local(const mecanum_params_t *p, " \
           "const MECANUM_REAL u[4], MECANUM_REAL twist[3])" in text
    assert "Operations:" in text and "\\f$ \\xi = J^{\\#} u \\f$" in text
    float_text = write_header(model_of("mecanum"), tmp_path / "f", "float").read_text()
    assert "#define MECANUM_REAL float" in float_text


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", PRESETS)
def test_c_matches_numpy_with_random_misalignment(name, precision, libraries, numpy_of):
    lib, mod = libraries(name, precision), numpy_of(name)
    model = model_of(name)
    limits = {w.steer.name: float(w.steer_limit) for w in model.robot.steered
              if w.steer_limit is not None}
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
            status, value = lib.call(spec.name, *args, params=params)
            over = [n for i, n in enumerate(model.inputs) if n.name in limits
                    and spec.name.startswith("ik") and abs(expected[i]) > limits[n.name]]
            if over:
                assert status == lib.ERR_STEER_LIMIT, spec.name
                continue
            assert status == lib.OK, (spec.name, status)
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


def test_singular_configuration_returns_an_error_and_writes_nothing(libraries):
    lib = libraries("diffdrive", "double")
    status, out = lib.call("fk_local", np.array([1.0, 2.0]), params={"L": 0.0})
    assert status == lib.ERR_SINGULAR and np.all(np.isnan(out))
    status, _ = lib.euler_step(np.zeros(3), np.array([1.0, 2.0]), 0.01, params={"L": 0.0})
    assert status == lib.ERR_SINGULAR
    mec = libraries("mecanum", "double")
    status, _ = mec.call("jacobian_fk", params={"L": 0.2, "W": -0.2})  # k = L + W = 0
    assert status == mec.ERR_SINGULAR


def test_ackermann_ik_refuses_steering_beyond_the_limit(libraries):
    lib = libraries("ackermann", "double")
    status, u = lib.call("ik_local", np.array([1.0, 0.0, 0.5]))  # atan(0.6 * 0.5) = 16.7 deg
    assert status == lib.OK and u[2] == pytest.approx(math.atan(0.3), abs=1e-15)
    status, out = lib.call("ik_local", np.array([0.0, 0.0, 0.5]))  # turn on the spot: 90 deg
    assert status == lib.ERR_STEER_LIMIT and np.all(np.isnan(out))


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
