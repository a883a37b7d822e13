"""The C headers on the target: Cortex-M4F cross-compilation with code sizes, an ARM test
program under qemu-arm, cppcheck, and the host program under ASan/UBSan."""

import re
import subprocess

import pytest

from symkin.printing.functions import function_specs
from symkin.targets.c.runner import wrapper_source
from symkin.verify.reference import draw_samples
from tests.conftest import PRESETS, ROOT, model_of, require_tool
from tests.targets.c_harness import check_program, write_header

CORTEX_M4F = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-Os",
              "-Werror", "-Wall", "-Wextra", "-std=c99", "-ffunction-sections"]


def cortex_m_sizes(model, folder, precision="float"):
    """{function: bytes of Thumb-2 code} for a Cortex-M4F build of the header."""
    gcc = require_tool("arm-none-eabi-gcc")
    nm = require_tool("arm-none-eabi-nm")
    write_header(model, folder)
    source = folder / "sizes.c"
    source.write_text(wrapper_source(model, prefix="size_"))
    obj = folder / "sizes.o"
    flags = [*CORTEX_M4F, f"-D{model.robot.name.upper()}_REAL={precision}"]
    if precision == "float":
        flags.append("-Wdouble-promotion")
    result = subprocess.run([gcc, *flags, f"-I{folder}", "-c", str(source), "-o", str(obj)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    symbols = subprocess.run([nm, "--size-sort", "-S", str(obj)], capture_output=True,
                             text=True, check=True).stdout
    # a wrapper either inlines the function or tail-calls an out-of-line static copy
    wrappers, statics = {}, {}
    prefix = f"{model.robot.name}_"
    for line in symbols.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3].startswith("size_") and \
                parts[3] != "size_params_default":
            wrappers[parts[3][5:]] = int(parts[1], 16)
        elif len(parts) == 4 and parts[3].startswith(prefix):
            statics[parts[3][len(prefix):]] = int(parts[1], 16)
    return {k: v + statics.get(k, 0) for k, v in wrappers.items()}


@pytest.mark.parametrize("name", PRESETS)
def test_cross_compiles_for_cortex_m4f_and_reports_code_size(name, tmp_path, capsys):
    sizes = cortex_m_sizes(model_of(name), tmp_path)
    functions = {s.name for s in function_specs(model_of(name))} | {"euler_step"}
    expected = functions | {f"{f}_prepared" for f in functions} | {"prepare"}
    assert set(sizes) == expected
    assert all(size > 0 for size in sizes.values())
    with capsys.disabled():
        print(f"\n  Cortex-M4F float -Os code size, {name}: " +
              ", ".join(f"{k} {v} B" for k, v in sizes.items()))


def _program(name, tmp_path, precision="double", samples=4):
    model = model_of(name)
    from tests.conftest import numpy_module

    mod = numpy_module(name, tmp_path / "numpy")
    write_header(model, tmp_path, precision)
    source = tmp_path / f"check_{name}.c"
    tolerance = 1e-12 if precision == "double" else 1e-5
    source.write_text(check_program(model, mod, draw_samples(model, samples, seed=21),
                                    tolerance))
    return source


@pytest.mark.parametrize("name", PRESETS)
def test_arm_build_checks_its_numbers_under_qemu(name, tmp_path):
    gcc = require_tool("arm-linux-gnueabihf-gcc")
    qemu = require_tool("qemu-arm")
    source = _program(name, tmp_path)
    binary = tmp_path / "check_arm"
    subprocess.run([gcc, "-std=c99", "-O2", "-static", f"-I{tmp_path}", str(source), "-o",
                    str(binary), "-lm"], check=True, capture_output=True, text=True)
    result = subprocess.run([qemu, str(binary)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout
    checks = int(re.search(r"(\d+) checks, 0 mismatches", result.stdout).group(1))
    assert checks == 4 * 2 * len(function_specs(model_of(name)))  # direct and prepared


def test_arm_float_build_checks_its_numbers_under_qemu(tmp_path):
    gcc = require_tool("arm-linux-gnueabihf-gcc")
    qemu = require_tool("qemu-arm")
    source = _program("mecanum", tmp_path, "float")
    binary = tmp_path / "check_arm_float"
    subprocess.run([gcc, "-std=c99", "-O2", "-static", "-Wdouble-promotion",
                    "-DMECANUM_REAL=float", f"-I{tmp_path}", str(source), "-o", str(binary),
                    "-lm"], check=True, capture_output=True, text=True)
    result = subprocess.run([qemu, str(binary)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout
    assert "0 mismatches" in result.stdout


@pytest.mark.parametrize("name", ["mecanum", "ackermann", "swerve4"])
def test_host_program_is_clean_under_address_and_undefined_sanitizers(name, tmp_path):
    gcc = require_tool("gcc")
    source = _program(name, tmp_path)
    binary = tmp_path / "check_asan"
    subprocess.run([gcc, "-std=c99", "-O1", "-g", "-fsanitize=address,undefined",
                    "-fno-sanitize-recover=all", f"-I{tmp_path}", str(source), "-o",
                    str(binary), "-lm"], check=True, capture_output=True, text=True)
    result = subprocess.run([str(binary)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "runtime error" not in result.stderr and "0 mismatches" in result.stdout


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", PRESETS)
def test_cppcheck_reports_nothing(name, precision, tmp_path):
    """cppcheck in each precision the header is built in, one configuration each (left to
    itself, cppcheck analyses the combinations of the header's #if's it finds, none of them
    with the precision set to float)."""
    cppcheck = require_tool("cppcheck")
    header = write_header(model_of(name), tmp_path)
    result = subprocess.run(
        [cppcheck, "--enable=warning,style,performance,portability", "--std=c99",
         "--language=c", f"-D{name.upper()}_REAL={precision}", "--error-exitcode=1",
         "--inline-suppr", "--quiet", str(header)],
        capture_output=True, text=True)
    assert result.returncode == 0 and result.stderr.strip() == "", result.stderr


def test_generated_headers_are_committed_for_every_preset():
    assert all((ROOT / "generated" / n / f"{n}.h").is_file() for n in PRESETS)
