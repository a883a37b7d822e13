"""symkin.load_robot: a preset, a .toml description or a URDF/xacro file -> Robot; and the
layering it makes possible: the description layer never imports the URDF importer (nor
anything above it), and the wheel kinds import nothing of the layers that use them."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import symkin
from symkin import SymkinError
from symkin.description import load_robot as load_description
from symkin.description import preset_path
from symkin.load import load_robot
from symkin.urdf import ImportOptions, load_urdf
from tests.conftest import ROOT

DIFFBOT = ROOT / "tests" / "urdf" / "fixtures" / "diffbot.urdf"
MECANUM = ROOT / "tests" / "urdf" / "fixtures" / "mecanum.xacro"


def test_the_public_name_is_the_dispatch():
    assert symkin.load_robot is load_robot


def test_presets_and_descriptions_are_the_description_layers():
    assert load_robot("mecanum") == load_description("mecanum")
    path = preset_path("diffdrive")
    assert load_robot(path) == load_description(path)
    assert load_robot(str(path)) == load_description(str(path))


@pytest.mark.parametrize("path", [DIFFBOT, MECANUM], ids=lambda p: p.suffix)
def test_urdf_and_xacro_are_imported(path):
    robot = load_robot(path)
    assert robot == load_urdf(path)[0] and robot.imported
    assert load_robot(str(path)) == robot


def test_import_options_reach_the_importer():
    options = ImportOptions(name="renamed")
    assert load_robot(DIFFBOT, options).name == "renamed"


def test_import_options_for_a_description_are_refused():
    with pytest.raises(SymkinError, match="import options apply to a URDF or xacro robot"):
        load_robot("diffdrive", ImportOptions(name="renamed"))


@pytest.mark.parametrize("spec, message", [
    ("", "no robot given: name a preset"),
    ("hovercraft", "unknown robot 'hovercraft': not a preset"),
])
def test_unknown_robots_are_refused_in_one_line(spec, message):
    with pytest.raises(SymkinError, match=message):
        load_robot(spec)


def _imports(package: str) -> set[str]:
    """Every symkin module a package's files import, at any depth (inside functions too)."""
    found: set[str] = set()
    for path in (ROOT / "symkin" / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module)
    return {m for m in found if m == "symkin" or m.startswith("symkin.")}


def _packages(modules: set[str]) -> set[str]:
    return {".".join(m.split(".")[:2]) for m in modules}


@pytest.mark.parametrize("package, allowed", [
    ("description", {"symkin.description", "symkin.wheels", "symkin.constants",
                     "symkin.errors"}),
    ("wheels", {"symkin.wheels", "symkin.constants", "symkin.errors"}),
    ("urdf", {"symkin.urdf", "symkin.description", "symkin.wheels", "symkin.constants",
              "symkin.errors"}),
])
def test_layers_import_only_below_themselves(package, allowed):
    assert Path(ROOT / "symkin" / package).is_dir()
    assert _packages(_imports(package)) <= allowed
