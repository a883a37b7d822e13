"""Import discipline of the cold start: ``symkin derive`` to C, NumPy or LaTeX imports SymPy,
Jinja2 and symkin's own derivation and printing, never the simulation, physics or
verification stacks (CasADi, Matplotlib, MuJoCo, NumPy, SciPy). Each case runs the command in
a fresh interpreter, as a user's shell does (no timing here: timings belong in benchmarks)."""

import json
import subprocess
import sys

import pytest

# sys.argv as the shell gives it, main() without arguments (the installed command's path),
# then the modules the process holds
_SCRIPT = """
import json, sys
sys.argv = ["symkin", "derive", "mecanum", "--emit", sys.argv[1], "--out", sys.argv[2], "-q"]
from symkin.cli import main
code = main()
with open(sys.argv[-2] + "/modules.json", "w") as f:
    json.dump({"code": code, "modules": sorted(sys.modules)}, f)
"""
_FORBIDDEN = ("casadi", "matplotlib", "mujoco", "numpy", "scipy",
              "symkin.sim", "symkin.physics", "symkin.verify", "symkin.targets.casadi",
              "symkin.targets.mjcf")


@pytest.mark.parametrize("emit", ["c", "numpy", "latex", "markdown", "c,numpy,latex"])
def test_derive_imports_no_simulation_or_numeric_stack(emit, tmp_path):
    out = tmp_path / "out"
    subprocess.run([sys.executable, "-c", _SCRIPT, emit, str(out)], check=True, cwd=tmp_path,
                   stdout=subprocess.DEVNULL, timeout=300)
    result = json.loads((out / "modules.json").read_text())
    assert result["code"] == 0
    found = sorted({f for m in result["modules"] for f in _FORBIDDEN
                    if m == f or m.startswith(f + ".")})
    assert found == [], f"symkin derive --emit {emit} imported {found}"
    assert "sympy" in result["modules"] and "jinja2" in result["modules"]
    assert (out / "mecanum").is_dir()


@pytest.mark.parametrize("argv0", ["symkin", "-c", "/usr/bin/my_program.py"])
def test_importing_symkin_leaves_the_collector_alone(argv0, tmp_path):
    """A program that imports symkin (whatever its name) and uses its API keeps its collector
    as it was: nothing frozen, a paused collector still paused. ``import symkin`` alone
    imports no SymPy (the API is imported on first use), so the command's entry runs first."""
    code = (f"import sys; sys.argv[0] = {argv0!r}; import gc; gc.disable(); import symkin; "
            "print('sympy' in sys.modules); symkin.derive, symkin.load_robot; "
            "print(gc.get_freeze_count() > 0, gc.isenabled())")
    out = subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path,
                         capture_output=True, text=True, timeout=300).stdout.split()
    assert out == [str(False), str(False), str(False)]


# the collections that start before symkin.cli has finished importing (its main defined)
_COMMAND = """
import gc, json, sys
during = []
gc.callbacks.append(lambda phase, info: phase == "start"
                    and not hasattr(sys.modules.get("symkin.cli"), "main") and during.append(1))
sys.argv = ["symkin", "--version"]
from symkin import _startup
during.clear()  # from here on: the command's imports
try:
    if {paused}:
        code = _startup.main()
    else:
        from symkin.cli import main
        code = main()
except SystemExit as exc:  # --version exits from the parser
    code = exc.code
print(json.dumps([code, len(during), gc.get_freeze_count() > 0, gc.isenabled()]))
"""


@pytest.mark.parametrize("paused", [True, False])
def test_only_the_symkin_command_tunes_the_collector(paused, tmp_path):
    """The command (``symkin._startup.main``) imports with the collector paused (no collection
    runs before its CLI is imported; without the pause some do), freezes what its imports
    made and leaves the collector running; ``import symkin`` alone does none of it (above)."""
    code = _COMMAND.replace("{paused}", str(paused))
    out = subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path,
                         capture_output=True, text=True, timeout=300).stdout.splitlines()
    status, collections, frozen, enabled = json.loads(out[-1])
    assert status == 0 and frozen and enabled
    assert (collections == 0) if paused else (collections > 0)
