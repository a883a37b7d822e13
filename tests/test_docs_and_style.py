"""The code is ruff clean. (The pages' examples, the README's description among them, are
run and checked in tests/docs/test_pages.py; the README itself in tests/test_readme.py.)"""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT


def test_ruff_clean():
    beside = Path(sys.executable).parent / "ruff"
    ruff = str(beside) if beside.exists() else shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff not installed (it is in the test extras)")
    result = subprocess.run([ruff, "check", "symkin", "tests", "benchmarks", "docs"], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout
