"""The README's example description is valid, and the code is ruff clean."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from symkin import derive, load_robot
from tests.conftest import ROOT


def test_readme_description_example_loads_and_derives(tmp_path):
    readme = (ROOT / "README.md").read_text()
    block = next(b for b in re.findall(r"```toml\n(.*?)```", readme, re.S)
                 if 'name = "mybot"' in b)
    path = tmp_path / "mybot.toml"
    path.write_text(block)
    robot = load_robot(path)
    assert [w.name for w in robot.wheels] == ["left", "right"]
    assert robot.calibration and robot.physics
    model = derive(robot)
    assert model.structure.campion_type == (2, 0)


def test_readme_starts_with_the_two_commands():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert lines[3].startswith("make demo") and lines[4].startswith("make test")


def test_ruff_clean():
    beside = Path(sys.executable).parent / "ruff"
    ruff = str(beside) if beside.exists() else shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff not installed (it is in the test extras)")
    result = subprocess.run([ruff, "check", "symkin", "tests", "benchmarks", "docs"], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout


def test_readme_c_example_compiles_in_float(tmp_path):
    from tests.conftest import require_tool

    gcc = require_tool("gcc")
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"```c\n(.*?)```", readme, re.S).group(1)
    include, body = block.split("\n", 1)
    source = tmp_path / "example.c"
    source.write_text(f"{include}\nint main(void) {{\n{body}    return (int)pose[0];\n}}\n")
    result = subprocess.run(
        [gcc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
         "-DMECANUM_REAL=float", f"-I{ROOT / 'generated' / 'mecanum'}", "-c", str(source),
         "-o", str(tmp_path / "example.o")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
