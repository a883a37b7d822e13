"""The examples of README.md and the documentation's pages, read and run the one way.

Every fenced block of a page (README.md, docs/*.md, docs/guide/*.md) is an example that
``tests/docs/test_pages.py`` runs, in the page's order, in a scratch folder that is a
checkout as a reader has it (a copy of ``examples/`` and ``generated/``). The documentation's
build only renders the pages: an example runs once, here.

* ``console``: each ``$ command`` (a trailing ``\\`` continues it) runs in a shell with the
  project's ``symkin`` on PATH; the lines below it are its expected output, compared in order
  (a line ``...`` stands for any lines, ``...`` inside a line for anything, and a timing such
  as ``0.38 s`` for any time);
* ``python``: executed; a comment that follows an expression (at the end of its line, or on
  the next line) and shows a value (``# array([...])``, ``# (1000, 3)``) is what that
  expression prints (its ``repr``, digit for digit; line breaks and spaces aside);
* ``toml``: a robot description, written to ``<robot name>.toml`` before the page runs (and
  derived to every target and checked on its own);
* ``c``: written to the file its first line names (``/* demo.c: ... */``) before the page
  runs; a console command of the page compiles and runs it;
* ``sh`` (the Makefile's targets and the installation) and ``text`` (illustrations) are not
  run: ``make demo`` is run by ``tests/test_readme.py``, ``make docs`` is the build
  ``tests/docs/test_site.py`` makes, ``make test`` is this suite, the installation from a
  wheel is run (offline) by ``tests/docs/test_install.py``.

A console command in ``ELSEWHERE`` is run, verbatim and against the output its page shows,
by the test module named there (whose assertions then read what it wrote) instead of by the
page's test: the paper's study takes most of a minute, and runs once.
"""

from __future__ import annotations

import os
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
FENCE = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)
TIMING = re.compile(r"\d+\.\d+ s\b")
RUN = ("console", "python", "toml", "c")
NOT_RUN = ("sh", "text")
C_FILE = re.compile(r"\A\s*/[*/]\s*([\w.-]+\.c)\b")
# (page, command) -> the test module that runs the command as the page shows it
ELSEWHERE = {
    ("docs/guide/simulation.md", "symkin paper --out paper/ -q"): "tests/paper/test_paper.py",
}


def pages() -> list[Path]:
    """README.md and the documentation's hand-written pages (not the preset derivations,
    which the build writes from the markdown target)."""
    return [README, *sorted(DOCS.glob("*.md")), *sorted((DOCS / "guide").glob("*.md"))]


def name(page: Path) -> str:
    """``page`` relative to the checkout, as messages and test ids name it."""
    return page.relative_to(ROOT).as_posix()


def blocks(page: Path, lang: str | None = None) -> list[tuple[int, str, str]]:
    """``[(line, language, body)]`` of the page's fenced blocks in order (only ``lang``'s if
    given); ``line`` is the 1-based line of the opening fence."""
    text = page.read_text(encoding="utf-8")
    return [(text[:m.start()].count("\n") + 1, m.group(1), m.group(2))
            for m in FENCE.finditer(text) if lang in (None, m.group(1))]


def toml_blocks() -> list[str]:
    """Every robot description the pages show (``toml`` blocks), in page order."""
    return [body for page in pages() for _, _, body in blocks(page, "toml")]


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


def c_file(block: str) -> str | None:
    """The file name a ``c`` block's first line gives (``/* demo.c: ... */``), or None."""
    found = C_FILE.match(block)
    return found.group(1) if found else None


def environment() -> dict[str, str]:
    """The environment a command runs in: this interpreter's folder first on PATH (the
    project's ``symkin`` script beside it), figures without a display."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', os.defpath)}"
    env["MPLBACKEND"] = "Agg"
    return env


def prepare_scratch(folder: Path, page: Path) -> Path:
    """Make ``folder`` the folder a reader of ``page`` works in, as a checkout: a copy of
    ``examples/`` and ``generated/``, the page's robot descriptions (``toml`` blocks) written
    to ``<robot name>.toml`` and its C files (``c`` blocks) to the names they give."""
    for part in ("examples", "generated"):
        shutil.copytree(ROOT / part, folder / part, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("__pycache__", "build"))
    for _, lang, body in blocks(page):
        if lang == "toml":
            robot = re.search(r'^name = "(\w+)"', body, re.M).group(1)
            (folder / f"{robot}.toml").write_text(body, encoding="utf-8")
        elif lang == "c":
            (folder / c_file(body)).write_text(body, encoding="utf-8")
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


def instrumented(block: str) -> str:
    """A python block with every expected-value comment turned into a call
    ``_expect(value, literal)``: ``expr  # (1000, 3)``, or a comment line ``# array([...])``
    after an expression or an assignment."""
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


# ------------------------------------------------------------------ links between pages

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
GENERATED_PAGES = ("docs/presets/", "docs/_generated/")  # the documentation's build writes them


def slug(title: str) -> str:
    """A heading's anchor as GitHub and MyST (``myst_heading_anchors``) make it."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def anchors(page: Path) -> set[str]:
    """The anchors of a Markdown page's headings (outside code blocks)."""
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


def links(page: Path) -> list[str]:
    """The relative links of a page's prose (not those in code blocks)."""
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    return [link for link in LINK.findall(text) if not re.match(r"\w+://|mailto:", link)]


def link_problem(page: Path, link: str) -> str | None:
    """What is wrong with a relative link of ``page`` (a missing file or heading), or None."""
    path, _, anchor = link.partition("#")
    target = (page.parent / path).resolve() if path else page
    shown = target.relative_to(ROOT).as_posix() if target.is_relative_to(ROOT) else target
    if any(str(shown).startswith(p) for p in GENERATED_PAGES):
        return None
    if not target.exists():
        return f"{link}: no file {shown}"
    if anchor and (target.suffix != ".md" or anchor not in anchors(target)):
        return f"{link}: no heading #{anchor} in {shown}"
    return None


def documented(page: str, command: str) -> list[str]:
    """The output lines ``page`` (as ``name`` gives it) shows below console ``command``."""
    for _, _, body in blocks(ROOT / page, "console"):
        for shown, expected in commands(body):
            if shown == command:
                return expected
    raise LookupError(f"{page} shows no console command {command!r}")
