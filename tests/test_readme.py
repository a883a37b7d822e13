"""README.md is the landing page: small, the two commands first (and ``make demo`` runs), and
a table that sends every command to its page of the documentation. Its examples run with
every page's, in ``tests/docs/test_pages.py``."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

from symkin import list_presets
from tests.conftest import ROOT, require_tool
from tests.docs import examples

LIMIT = 12 * 1024  # bytes
COMMANDS = ["list", "show", "import", "derive", "check", "simulate", "calibrate",
            "verify-doc", "paper"]


def test_the_readme_is_a_landing_page_of_at_most_12_kb():
    size = examples.README.stat().st_size
    assert size <= LIMIT, f"README.md is {size} bytes, over {LIMIT}: move the detail to docs/"


def test_the_readme_starts_with_the_two_commands():
    lines = examples.README.read_text(encoding="utf-8").splitlines()
    assert lines[2] == "```sh"
    assert lines[3].startswith("make demo  ") and lines[4].startswith("make test  ")
    assert lines[5] == "```"
    (_, _, first), *_ = examples.blocks(examples.README)
    assert [c.split("#")[0].strip() for c in first.splitlines()] == ["make demo", "make test"]


def test_the_command_table_links_every_command_to_its_page():
    text = examples.README.read_text(encoding="utf-8")
    rows = {m.group(1): m.group(2) for m in re.finditer(
        r"^\| `symkin ([\w-]+)[^`]*` \|.*\| \[[^\]]+\]\(([^)]+)\) \|$", text, re.M)}
    assert list(rows) == COMMANDS
    for command, link in rows.items():
        assert link.startswith("docs/"), f"{command}: {link} is not a page of docs/"
        problem = examples.link_problem(examples.README, link)
        assert problem is None, f"symkin {command}: {problem}"


def test_make_demo_runs(tmp_path):
    make = require_tool("make")
    if shutil.which("pdflatex") is None:
        require_tool("pdflatex")
    # the demo in this interpreter's environment, installed already (which the stamp, made
    # now, newer than every source, says): make installs nothing into it
    stamp = tmp_path / "installed-demo-stamp"
    stamp.touch()
    result = subprocess.run([make, "--no-print-directory", "demo", f"DEMO_OUT={tmp_path}",
                             f"PY={sys.executable}", f"VENV={Path(sys.executable).parent.parent}",
                             f"DEMO_STAMP={stamp}"],
                            cwd=ROOT, capture_output=True, text=True, timeout=1200,
                            env=examples.environment())
    assert result.returncode == 0, result.stderr[-3000:] + result.stdout[-3000:]
    assert "pip install" not in result.stdout + result.stderr
    presets = len(list_presets())
    assert result.stdout.count("all ") >= presets  # one "all N checks pass" per preset
    assert len(list(tmp_path.glob("*/*.pdf"))) == presets
    # every preset's Markdown and LaTeX document verified
    verified = re.findall(r"^\S+\.(md|tex): \d+ equations checked: (\d+) ok, 0 mismatched, "
                          r"0 unreadable$", result.stdout, re.M)
    assert len(verified) == 2 * presets


def test_make_demo_installs_only_what_the_demo_runs(tmp_path):
    """On a fresh clone (no .venv yet), make demo installs the dependencies and the physics
    extra (check's mjcf target loads MuJoCo), not the test, bench and docs extras (pytest,
    SymForce, Sphinx: minutes of installing); make test installs every extra."""
    make = require_tool("make")

    def installs(target: str) -> list[str]:
        dry = subprocess.run([make, "--no-print-directory", "-n", target,
                              f"VENV={tmp_path / 'venv'}"], cwd=ROOT, capture_output=True,
                             text=True, timeout=60, check=True).stdout
        return re.findall(r"-m pip install --quiet (.+)$", dry, re.M)

    assert installs("demo") == ["--upgrade pip", '".[physics]"']
    assert installs("test") == ["--upgrade pip",
                                '".[test,physics,distributed,calibration,bench,docs]"']
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    assert set(extras) == {"test", "physics", "distributed", "calibration", "bench",
                           "docs"}  # all of them
