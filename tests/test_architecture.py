"""The shape of the package, read from its source with ``ast`` (nothing is imported): no
import cycle between symkin's packages (imports inside functions count), no private name
imported from another package, no module over 600 lines."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "symkin"
MAX_LINES = 600

# the packages from the bottom up: each imports only those below it (docs/guide/development.md
# draws the same order; ``symkin`` is the root's ``__version__``, its public names load lazily)
LAYERS = ["errors", "constants", "timegrid", "files", "symkin", "wheels", "description", "urdf",
          "load", "derivation", "printing", "targets", "runtime", "verify", "sim", "physics",
          "sweep", "simulate", "calibration", "paper", "cli", "_startup", "__main__"]


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package."""
    found = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _unit(module: str) -> str:
    """The package a module belongs to: ``symkin.targets.c.printer`` -> ``targets``; the
    top-level modules (``symkin.files``, ``symkin.load``) are units of their own and
    ``symkin`` itself is ``symkin``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "symkin"


def _imports(module: str, path: Path) -> list[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for every import in the file, at any
    depth (inside functions and conditionals too); relative imports resolved."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, [], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.append((base, [alias.name for alias in node.names], node.lineno))
    return [(name, names, line) for name, names, line in found
            if name == "symkin" or name.startswith("symkin.")]


MODULES = _modules()
IMPORTS = {module: _imports(module, path) for module, path in MODULES.items()}


def _graph() -> dict[str, dict[str, list[str]]]:
    """unit -> unit it imports -> where ('symkin/x/y.py:12 imports symkin.z')."""
    graph: dict[str, dict[str, list[str]]] = {}
    for module, imports in IMPORTS.items():
        source = _unit(module)
        for target, names, line in imports:
            # ``from symkin import derivation`` imports the sub-package, not symkin/__init__
            targets = ([f"symkin.{n}" for n in names if f"symkin.{n}" in MODULES]
                       if target == "symkin" else []) or [target]
            for name in targets:
                unit = _unit(name)
                if unit != source:
                    where = f"{MODULES[module].relative_to(ROOT.parent)}:{line} imports {name}"
                    graph.setdefault(source, {}).setdefault(unit, []).append(where)
    return graph


def _cycles(graph: dict[str, dict[str, list[str]]]) -> list[list[str]]:
    """The strongly connected components of more than one unit (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph.get(node, {})):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for node in sorted(set(graph) | {u for edges in graph.values() for u in edges}):
        if node not in index:
            visit(node)
    return components


def test_the_reader_sees_the_known_imports():
    """The reader is not vacuous: it finds imports at module level, inside functions and
    relative ones, and the graph has the main path's edges."""
    graph = _graph()
    assert "description" in graph.get("derivation", {})
    assert "derivation" in graph.get("targets", {})
    assert len(IMPORTS) > 50


def test_no_import_cycle_between_packages():
    graph = _graph()
    cycles = _cycles(graph)
    lines = []
    for component in cycles:
        lines.append(f"cycle between {', '.join(component)}:")
        for a in component:
            for b in component:
                for where in graph.get(a, {}).get(b, [])[:3]:
                    lines.append(f"  {a} -> {b}: {where}")
    assert cycles == [], "\n".join(lines)


def test_every_package_imports_only_those_below_it():
    graph = _graph()
    assert set(graph) | {u for edges in graph.values() for u in edges} <= set(LAYERS), \
        "a new package: give it its place in LAYERS"
    upward = [f"{a} -> {b}: {where}" for a, edges in sorted(graph.items())
              for b, wheres in sorted(edges.items()) if LAYERS.index(b) > LAYERS.index(a)
              for where in wheres[:3]]
    assert upward == [], "\n".join(upward)


def test_a_cycle_is_found_when_there_is_one():
    graph = {"a": {"b": ["x"]}, "b": {"c": ["y"]}, "c": {"a": ["z"]}, "d": {"a": ["w"]}}
    assert _cycles(graph) == [["a", "b", "c"]]
    assert _cycles({"a": {"b": ["x"]}}) == []


def test_no_private_name_imported_from_another_package():
    found = []
    for module, imports in IMPORTS.items():
        for target, names, line in imports:
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private and _unit(target) != _unit(module):
                found.append(f"{MODULES[module].relative_to(ROOT.parent)}:{line}: "
                             f"{', '.join(private)} from {target}")
    assert found == []


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_over_600_lines(module):
    lines = len(MODULES[module].read_text().splitlines())
    assert lines <= MAX_LINES, f"{MODULES[module].relative_to(ROOT.parent)}: {lines} lines"
