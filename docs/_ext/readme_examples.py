"""The README's fenced examples, read the one way both their users need.

``tests/test_readme.py`` runs every block and compares the output with the README's; the
documentation's build (``docs/_ext/symkin_docs.py``) runs the console examples and shows the
output they really print. Both take the blocks, the commands of a console block and the scratch
folder a reader works in from here.
"""

from __future__ import annotations

import os
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
FENCE = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)
TIMING = re.compile(r"\d+\.\d+ s\b")


def blocks(lang: str, text: str | None = None) -> list[tuple[int, str]]:
    """``[(line, body)]`` of the README's (or ``text``'s) fenced blocks in language ``lang``,
    in order; ``line`` is the 1-based line of the opening fence."""
    text = README.read_text(encoding="utf-8") if text is None else text
    return [(text[:m.start()].count("\n") + 1, m.group(2)) for m in FENCE.finditer(text)
            if m.group(1) == lang]


def commands(block: str) -> list[tuple[str, list[str]]]:
    """``[(command, expected output lines)]`` of a console block: each ``$ `` line (a trailing
    ``\\`` continues it on the next line) and the lines below it up to the next command."""
    out: list[tuple[str, list[str]]] = []
    lines = block.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.startswith("$ "):
            i += 1
            continue
        command = line[2:]
        while command.endswith("\\"):
            i += 1
            command = command[:-1] + " " + lines[i].strip()
        i += 1
        expected = []
        while i < len(lines) and not lines[i].startswith("$ "):
            expected.append(lines[i])
            i += 1
        out.append((command, expected))
    return out


def environment() -> dict[str, str]:
    """The environment a README command runs in: this interpreter's folder first on PATH (the
    project's ``symkin`` script beside it), figures without a display."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', os.defpath)}"
    env["MPLBACKEND"] = "Agg"
    return env


def prepare_scratch(folder: Path) -> Path:
    """Make ``folder`` the folder a reader works in, as a checkout: a copy of examples/urdf/
    and examples/calibration/ (the rover and the logged run the examples use), and the README's
    robot descriptions (``toml`` blocks) written to ``<robot name>.toml``."""
    for example in ("urdf", "calibration", "docs"):
        shutil.copytree(ROOT / "examples" / example, folder / "examples" / example,
                        dirs_exist_ok=True)
    for _, block in blocks("toml"):
        name = re.search(r'^name = "(\w+)"', block, re.M).group(1)
        (folder / f"{name}.toml").write_text(block, encoding="utf-8")
    return folder


def _line_pattern(line: str) -> str:
    parts = re.split(r"(\.\.\.|\d+\.\d+ s\b)", line.rstrip())
    return "".join(".*" if p == "..." else r"[0-9.]+ s" if TIMING.fullmatch(p) else re.escape(p)
                   for p in parts)


def matches(expected: list[str], actual: list[str]) -> bool:
    """Expected lines appear in order in actual; a line '...' skips any lines, '...' inside a
    line matches anything, and timings (``0.38 s``) match any time."""
    pos, skip = 0, False
    for line in expected:
        if line.strip() == "...":
            skip = True
            continue
        pattern = _line_pattern(line)
        while pos < len(actual) and not re.fullmatch(pattern, actual[pos].rstrip()):
            if not skip:
                return False
            pos += 1
        if pos == len(actual):
            return False
        pos, skip = pos + 1, False
    return True
