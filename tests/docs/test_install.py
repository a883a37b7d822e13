"""Installation from a built wheel into a fresh virtual environment, as
docs/guide/install.md shows it: the wheel built from this checkout, installed into a new venv
and run from a folder outside the checkout, imports the installed package (not the checkout)
and finds its templates and presets inside it.

Offline and in well under a minute: the wheel is built without build isolation (hatchling,
from the ``test`` extra) and installed with ``--no-deps --no-index``; the venv finds the
dependencies in this test's environment, through a ``.pth`` file that puts its site-packages
after the venv's own (so the venv's symkin comes first)."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

from tests.conftest import ROOT, require_module
from tests.docs import examples

PAGE = ROOT / "docs" / "guide" / "install.md"
# the page's commands (its ```sh block "From a built wheel"), which the test runs with the
# paths of its scratch folder and, offline, pip's --no-build-isolation, --no-deps --no-index
SHOWN = ("python3 -m pip wheel --no-deps -w dist .",
         "python3 -m venv ~/symkin-env",
         "~/symkin-env/bin/pip install dist/symkin-*.whl",
         "~/symkin-env/bin/symkin list")


def _run(argv: list, **kwargs) -> str:
    result = subprocess.run([str(a) for a in argv], capture_output=True, text=True,
                            timeout=300, **kwargs)
    assert result.returncode == 0, f"{argv}\n{result.stderr}{result.stdout}"
    return result.stdout


def test_the_page_shows_the_commands_the_test_runs():
    blocks = [body for _, _, body in examples.blocks(PAGE, "sh") if "pip wheel" in body]
    assert len(blocks) == 1, "install.md shows one ```sh block that builds the wheel"
    lines = [line.partition("#")[0].strip() for line in blocks[0].splitlines()]
    assert [line for line in lines if line] == list(SHOWN)


def test_the_wheel_installs_into_a_fresh_venv_and_runs_outside_the_checkout(tmp_path):
    require_module("hatchling")
    dist = tmp_path / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "--quiet", "-w", dist, ROOT])
    wheels = list(dist.glob("symkin-*.whl"))
    assert len(wheels) == 1, wheels
    names = zipfile.ZipFile(wheels[0]).namelist()
    assert any(n.startswith("symkin/templates/") for n in names), "no templates in the wheel"
    assert any(n.startswith("symkin/description/presets/") and n.endswith(".toml")
               for n in names), "no presets in the wheel"
    assert not any(n.startswith(("tests/", "docs/")) for n in names)

    venv = tmp_path / "symkin-env"
    _run([sys.executable, "-m", "venv", venv])
    python, bindir = venv / "bin" / "python", venv / "bin"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]
                     ).strip())
    ours = {sysconfig.get_paths()[key] for key in ("purelib", "platlib")}
    (site / "zz_symkin_test_dependencies.pth").write_text("\n".join(sorted(ours)) + "\n")
    # --ignore-installed: the .pth shows this environment's own symkin (the same version)
    _run([bindir / "pip", "install", "--quiet", "--no-deps", "--no-index", "--ignore-installed",
          wheels[0]])

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', os.defpath)}"
    env["MPLBACKEND"] = "Agg"
    listing = _run([bindir / "symkin", "list"], cwd=elsewhere, env=env).splitlines()
    assert listing[0].split()[:2] == ["robot", "type"]
    assert {line.split()[0] for line in listing[1:]} >= {"diffdrive", "mecanum", "car4"}
    _run([bindir / "symkin", "derive", "diffdrive", "--emit", "numpy", "--out", "out"],
         cwd=elsewhere, env=env)
    module = elsewhere / "out" / "diffdrive" / "diffdrive_numpy.py"
    assert module.is_file()
    where = _run([python, "-c",
                  "import symkin; from symkin.targets.render import template_root; "
                  "from symkin.description import preset_path; "
                  "print(symkin.__file__); print(template_root()); "
                  "print(preset_path('diffdrive'))"], cwd=elsewhere, env=env).split("\n")[:3]
    for path in map(Path, where):
        assert path.is_relative_to(site), f"{path} is not in the venv's {site}"
        assert not path.resolve().is_relative_to(ROOT), f"{path} is in the checkout"
    speeds = _run([python, "-c", "import diffdrive_numpy as m; print(m.ik_local([0.5, 0, 0]))"],
                  cwd=module.parent, env=env)
    assert speeds.split() == ["[0.5", "0.5]"], speeds
