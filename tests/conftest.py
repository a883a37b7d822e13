"""Shared fixtures: derived presets and their generated NumPy modules (built once per run, per
pytest-xdist worker: every worker is a process with its own caches and temporary folders).

Importing tests.hypothesis_profiles here registers the Hypothesis profiles before Hypothesis
reads ``--hypothesis-profile``.
"""

from __future__ import annotations

import functools
import importlib.machinery
import os
import shutil
import sys
from pathlib import Path

import pytest

from symkin import derive, list_presets, load_robot
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import numpy as numpy_target
from tests import hypothesis_profiles  # noqa: F401 - registers the profiles

PRESETS = list_presets()
ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def model_of(name: str, wheel_speed: str = "tangential"):
    return derive(load_robot(name), wheel_speed=wheel_speed)


_MODULE_DIR: dict[str, Path] = {}


def numpy_module(name: str, tmp_root: Path, wheel_speed: str = "tangential"):
    key = f"{name}-{wheel_speed}"
    if key not in _MODULE_DIR:
        folder = tmp_root / key
        write_files(folder, numpy_target.render(model_of(name, wheel_speed)))
        _MODULE_DIR[key] = folder / f"{name}_numpy.py"
    return load_module(_MODULE_DIR[key])


@pytest.fixture(scope="session")
def module_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("numpy-modules")


@pytest.fixture(scope="session")
def numpy_of(module_root):
    return lambda name, wheel_speed="tangential": numpy_module(name, module_root, wheel_speed)


# pytest-xdist (make test: --dist loadgroup --no-loadscope-reorder) runs the tests of one
# module on one worker, so that its module fixtures are built once, except in SPREAD, whose
# tests are long and independent. HEAVY lists the modules of more than about 20 s (make test's
# durations), the longest first, and they are scheduled in that order before the rest
# (longest first: the workers finish together instead of one running a long module alone at
# the end); the fuzz's and test_c_embedded's single tests then fill in
SPREAD = ("tests/test_fuzz.py", "tests/docs/test_pages.py",  # each page in a scratch copy
          "tests/targets/test_c_embedded.py")  # one compiler or cppcheck run per test
HEAVY = ("tests/paper/test_paper.py::", "tests/targets/test_latex.py::", "tests/docs/",
         "tests/test_readme.py::", "tests/test_corpus.py::",
         "tests/derivation/test_steered_inverse.py::", "tests/calibration/",
         "tests/test_fuzz.py::", "tests/targets/test_c_embedded.py::",
         "tests/targets/test_c.py::", "tests/test_interrupts.py::", "tests/sim/",
         "tests/targets/test_numpy.py::")


def _rank(nodeid: str) -> int:
    return next((i for i, prefix in enumerate(HEAVY) if nodeid.startswith(prefix)), len(HEAVY))


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: _rank(item.nodeid))
    for item in items:
        module = item.nodeid.split("::")[0]
        if module not in SPREAD and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(module))


@functools.cache
def _importable(module: str) -> bool:
    """Whether another process can import ``module`` by its name (not a module loaded from a
    file, as the generated ones are, which only the process that loaded it has)."""
    top = module.partition(".")[0]
    return (top in sys.builtin_module_names or importlib.machinery.FrozenImporter.find_spec(top)
            is not None or importlib.machinery.PathFinder.find_spec(top) is not None)


@pytest.hookimpl(tryfirst=True)
def pytest_warning_recorded(warning_message, when, nodeid, location):
    """A warning of a generated module's class (SteeringLimitWarning, SingularWarning) as its
    importable base class, named in the text: a pytest-xdist worker sends the warning's class
    by module name, and the controller, which cannot import a generated module, would stop."""
    category = type(warning_message.message)
    if "PYTEST_XDIST_WORKER" in os.environ and isinstance(warning_message.message, Warning) \
            and not _importable(category.__module__):
        base = next(c for c in category.__mro__ if _importable(c.__module__))
        warning_message.message = base(f"{category.__module__}.{category.__qualname__}: "
                                       f"{warning_message.message}")
        warning_message.category = base


def require_tool(name: str) -> str:
    """Path of a system tool; skip without it on a user's machine, fail when CI=true."""
    path = shutil.which(name)
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{name} is required in CI (installed by .ci/run)")
        pytest.skip(f"{name} not installed")
    return path


def require_module(name: str):
    """An optional Python module (e.g. mujoco, from symkin[physics]); skip without it on a
    user's machine, fail when CI=true (make test installs it)."""
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError:
        if os.environ.get("CI") == "true":
            pytest.fail(f"the Python module {name} is required in CI (make test installs it)")
        pytest.skip(f"{name} not installed")


# the diffdrive preset with a [calibration] table: per-wheel radii, a misalignment, the track
CALIBRATION = """
[calibration]
radius_left = 0.1008
radius_right = 0.0995
delta_left = 0.01
L = 0.405
source = "run1.csv"
"""


def calibrated_diffdrive(folder: Path, table: str = CALIBRATION) -> Path:
    """The diffdrive preset's text with ``table`` appended, written as ``folder/cal.toml``."""
    from symkin.description import preset_path

    path = folder / "cal.toml"
    path.write_text(preset_path("diffdrive").read_text(encoding="utf-8") + table,
                    encoding="utf-8")
    return path
