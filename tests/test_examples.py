"""examples/firmware builds for the host (and runs) and for a Cortex-M4F."""

import subprocess

from tests.conftest import ROOT, require_tool

EXAMPLE = ROOT / "examples" / "firmware"


def test_firmware_example_runs_on_the_host(tmp_path):
    make = require_tool("make")
    require_tool("gcc")
    result = subprocess.run(
        [make, "--no-print-directory", "-C", str(EXAMPLE), "host", f"BUILD={tmp_path}"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    line = next(line for line in result.stdout.splitlines() if line.startswith("pose"))
    x, y, theta = (float(v) for v in line.split()[1:4])
    # 1 s straight ahead at 1 m/s, then 1 s to the left at 0.5 m/s, in float
    assert abs(x - 1.0) < 1e-5 and abs(y - 0.5) < 1e-5 and abs(theta) < 1e-6
    assert line.endswith("ticks 200 rejected 0")


def test_firmware_example_cross_compiles_for_cortex_m4f(tmp_path):
    make = require_tool("make")
    require_tool("arm-none-eabi-gcc")
    result = subprocess.run(
        [make, "--no-print-directory", "-C", str(EXAMPLE), "cortex-m", f"BUILD={tmp_path}"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    text_size = int(result.stdout.strip().splitlines()[-1].split()[0])
    assert 0 < text_size < 4096
    assert (tmp_path / "odometry_m4.o").stat().st_size > 0
