"""Every example in README.md runs verbatim, as a new user would paste it.

The fenced blocks are extracted in order and run in one scratch folder (so a later block may
use what an earlier one wrote, as a reader would):

* ``toml``: written to ``<robot name>.toml``, then derived to every target and checked;
* ``console``: each ``$ command`` (``\\`` continues a line) runs in a shell with the project's
  ``symkin`` on PATH; the lines below it are its expected output, compared in order
  (``...`` stands for any lines; timings ``0.38 s`` match any time);
* ``python``: executed; a comment line that follows an expression (or ends its line) and looks
  like a value (``# array([...])``, ``# (1000, 3)``) is that expression's expected ``repr``;
* ``c``: wrapped in ``main`` and compiled strictly against the generated header, then run;
* ``sh``: the README's two commands; ``make demo`` runs with its output in the scratch folder
  (``make test`` is this test suite itself);
* ``text``: illustrations (the layout), not run.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from docs._ext.readme_examples import (
    blocks,
    commands,
    environment,
    matches,
    prepare_scratch,
)
from symkin import list_presets
from tests.conftest import ROOT, require_tool


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    """The folder a reader works in, as a checkout: the README's robot descriptions are
    written there, beside a copy of examples/urdf/ and examples/calibration/."""
    return prepare_scratch(tmp_path_factory.mktemp("readme"))


CONSOLE = [(line, command, expected) for line, block in blocks("console")
           for command, expected in commands(block)]


@pytest.mark.parametrize(("line", "command", "expected"), CONSOLE,
                         ids=[f"line{line}-{c.split()[1]}" for line, c, _ in CONSOLE])
def test_console_example(line, command, expected, scratch):
    result = subprocess.run(command, shell=True, cwd=scratch, env=environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"README line {line}: {command}\n{result.stderr}"
    actual = (result.stderr + result.stdout).splitlines()
    ordered = result.stdout.splitlines()
    assert matches(expected, ordered) or matches(expected, actual), (
        f"README line {line}: {command}\nexpected:\n" + "\n".join(expected)
        + "\ngot:\n" + result.stderr + result.stdout)


def _value(comment: str) -> str | None:
    """The value literal a comment shows (``array([...])`` or a tuple), without trailing
    commentary; None if it shows none."""
    text = comment.strip()
    if not text.startswith(("array(", "(")):
        return None
    depth = 0
    for i, c in enumerate(text):
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(c, 0)
        if depth == 0 and c in ")]":
            literal = text[:i + 1]
            return literal if re.fullmatch(r"[array(\[\]\d.,\se+-]*\)", literal) else None
    return None


def _instrumented(block: str) -> str:
    """The block with every expected-value comment turned into a check: ``expr  # (1000, 3)``,
    or a comment line ``# array([...])`` after an expression or an assignment."""
    lines = block.splitlines()
    out = []
    for i, line in enumerate(lines):
        code, _, comment = line.partition("  #")
        following = lines[i + 1] if i + 1 < len(lines) else ""
        expected = _value(comment) or (_value(following[1:]) if following.startswith("#")
                                       else None)
        if expected is None or line.startswith((" ", "#")) or not code.strip():
            out.append(line)
            continue
        assignment = re.match(r"^(\w+) = ", code)
        if assignment:
            out += [line, f"_expect({assignment.group(1)}, {expected!r})"]
        else:
            out.append(f"_expect({code.strip()}, {expected!r})")
    return "\n".join(out) + "\n"


def _expect(value, text: str) -> None:
    expected = eval(text, {"array": np.array})  # noqa: S307 - our own README's literal
    np.testing.assert_allclose(np.asarray(value, dtype=float),
                               np.asarray(expected, dtype=float), rtol=0, atol=1e-7)


PYTHON = blocks("python")


@pytest.mark.parametrize(("line", "block"), PYTHON, ids=[f"line{n}" for n, _ in PYTHON])
def test_python_example(line, block, scratch, monkeypatch):
    monkeypatch.chdir(scratch)
    for folder in sorted((ROOT / "generated").iterdir()):
        monkeypatch.syspath_prepend(str(folder))
    code = compile(_instrumented(block), f"README.md:{line}", "exec")
    exec(code, {"_expect": _expect, "__name__": "__readme__"})  # noqa: S102


def test_python_examples_check_their_printed_values():
    assert sum(_instrumented(b).count("_expect(") for _, b in PYTHON) >= 3


C_BLOCKS = blocks("c")


@pytest.mark.parametrize(("line", "block"), C_BLOCKS, ids=[f"line{n}" for n, _ in C_BLOCKS])
def test_c_example(line, block, tmp_path):
    gcc = require_tool("gcc")
    include, body = block.split("\n", 1)
    robot = re.search(r'#include "(\w+)\.h"', include).group(1)
    source = tmp_path / "example.c"
    source.write_text(f"{include}\nint main(void) {{\n{body}    return 0;\n}}\n")
    for real in ("double", "float"):
        exe = tmp_path / f"example_{real}"
        result = subprocess.run(
            [gcc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wdouble-promotion",
             f"-D{robot.upper()}_REAL={real}", f"-I{ROOT / 'generated' / robot}", str(source),
             "-o", str(exe), "-lm"], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        assert subprocess.run([str(exe)], timeout=30).returncode == 0


def test_toml_examples_derive_and_check(scratch, tmp_path):
    env = environment()
    for path in sorted(scratch.glob("*.toml")):
        for argv in (["derive", str(path), "--out", str(tmp_path)],
                     ["check", str(path), "--generated", str(tmp_path)]):
            result = subprocess.run([sys.executable, "-m", "symkin", *argv], env=env,
                                    capture_output=True, text=True, timeout=600)
            assert result.returncode == 0, result.stderr + result.stdout


def test_the_readme_starts_with_the_two_commands_and_make_demo_runs(tmp_path):
    (line, block), = blocks("sh")
    commands = [c.split("#")[0].strip() for c in block.splitlines()]
    assert commands == ["make demo", "make test"]
    make = require_tool("make")
    if shutil.which("pdflatex") is None:
        require_tool("pdflatex")
    result = subprocess.run([make, "--no-print-directory", "demo", f"DEMO_OUT={tmp_path}",
                             f"PY={sys.executable}", f"VENV={Path(sys.executable).parent.parent}"],
                            cwd=ROOT, capture_output=True, text=True, timeout=1200,
                            env=environment())
    assert result.returncode == 0, result.stderr[-3000:] + result.stdout[-3000:]
    presets = len(list_presets())
    assert result.stdout.count("all ") >= presets  # one "all N checks pass" per preset
    assert len(list(tmp_path.glob("*/*.pdf"))) == presets
    # every preset's Markdown and LaTeX document verified
    verified = re.findall(r"^\S+\.(md|tex): \d+ equations checked: (\d+) ok, 0 mismatched, "
                          r"0 unreadable$", result.stdout, re.M)
    assert len(verified) == 2 * presets
