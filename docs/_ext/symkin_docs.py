"""Sphinx extension: what symkin's documentation generates when it builds.

On ``builder-inited`` it writes, each file only if its text changed (so an incremental build
rereads nothing that did not change):

* ``presets/<robot>.md`` and ``presets/index.md``: the Markdown derivation of every preset
  (the ``markdown`` target, i.e. ``symkin derive ROBOT --emit markdown``);
* ``_generated/cli/<command>.txt``: ``symkin <command> --help``, from the argparse parser;
* ``_generated/figures/*.svg``: the pictures of the conventions (``conventions_figures``);
* ``_generated/examples.md``: the README's console examples, run in a scratch folder, with the
  output they print. A command that fails stops the build with its README line and output.

On ``build-finished`` it copies the system's MathJax (``symkin_mathjax_source``, set by
``conf.py`` when Debian's libjs-mathjax is installed) into the build, so math renders offline.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import conventions_figures
import readme_examples
from sphinx.errors import ExtensionError
from sphinx.util import logging

LOG = logging.getLogger(__name__)
DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
PRESETS = DOCS / "presets"

# README commands the documentation does not run, and why (the tests run every one)
SKIPPED = {
    "symkin paper": "reproduces the paper's whole Section 5 (every preset, MuJoCo runs, "
                    "Monte Carlo): about a minute on its own",
}
COMMAND_TIMEOUT = 120  # s; a README command the documentation runs takes a few seconds


def write_if_changed(path: Path, text: str | bytes) -> bool:
    """Write ``path`` unless it already holds ``text``; True if it was written."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    if path.is_file() and path.read_bytes() == data:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return True


# ------------------------------------------------------------------ preset derivations


def _markdown_page(robot: str, text: str) -> str:
    """The target's GitHub-flavoured page as a Sphinx page: it must start with a title."""
    body = text.lstrip("\ufeff")
    if not re.search(r"^# ", body, re.M):
        body = f"# {robot}\n\n{body}"
    return body


def write_presets() -> list[str]:
    """``presets/<robot>.md`` for every preset and their index; returns the robots."""
    from symkin import derive, list_presets, load_robot
    from symkin.targets import TARGETS, render_targets

    if "markdown" not in TARGETS:
        raise ExtensionError("the preset derivations need symkin's markdown target "
                             "(symkin derive ROBOT --emit markdown), which this checkout "
                             "does not have")
    robots = list_presets()
    # derived again only when the sources changed (an incremental build skips ~10 s)
    key, stamp = _sources_key(), PRESETS / ".sources"
    if stamp.is_file() and stamp.read_text() == key and all(
            (PRESETS / f"{robot}.md").is_file() for robot in [*robots, "index"]):
        return robots
    titles = {}
    for robot in robots:
        description = load_robot(robot)
        titles[robot] = description.title
        files = render_targets(derive(description), ["markdown"])
        pages = [text for name, text in files if name.endswith(".md")]
        if len(pages) != 1:
            raise ExtensionError(f"the markdown target wrote {len(pages)} .md files for "
                                 f"{robot} (expected 1: {[n for n, _ in files]})")
        write_if_changed(PRESETS / f"{robot}.md", _markdown_page(robot, pages[0]))
    for stale in PRESETS.glob("*.md"):
        if stale.stem not in robots and stale.name != "index.md":
            stale.unlink()
    lines = ["# Preset derivations", "",
             "The derivation of every built-in robot, as `symkin derive ROBOT --emit markdown` "
             "writes it (`DIR/ROBOT/ROBOT.md`), regenerated each time the documentation "
             "builds. Each display equation is preceded by a `<!-- symkin: ROBOT KIND -->` "
             "marker that [`symkin verify-doc`](../guide/verify-doc.md) checks against the "
             "model.", "",
             "| robot | description |", "|---|---|"]
    lines += [f"| [{robot}]({robot}.md) | {titles[robot]} |" for robot in robots]
    lines += ["", "```{toctree}", ":hidden:", "", *(f"{r} <{r}>" for r in robots), "```",
              ""]
    write_if_changed(PRESETS / "index.md", "\n".join(lines))
    stamp.write_text(key)
    return robots


# ------------------------------------------------------------------ CLI reference


def write_cli_reference() -> list[str]:
    """``_generated/cli/<command>.txt``: each subcommand's ``--help``, 80 columns wide."""
    import argparse

    from symkin.cli import build_parser

    previous = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "80"
    try:
        parser = build_parser()
        write_if_changed(GENERATED / "cli" / "symkin.txt", parser.format_help())
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        for name, command in sub.choices.items():
            write_if_changed(GENERATED / "cli" / f"{name}.txt", command.format_help())
        return list(sub.choices)
    finally:
        if previous is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = previous


# ------------------------------------------------------------------ figures


def write_figures() -> None:
    for name, draw in conventions_figures.FIGURES.items():
        write_if_changed(GENERATED / "figures" / name, draw())


# ------------------------------------------------------------------ README examples


def _sources_key() -> str:
    """A hash of everything the generated pages depend on: the README, the package, its
    templates, the examples they use, and the interpreter."""
    digest = hashlib.sha256(os.fsencode(sys.executable))
    paths = [readme_examples.README]
    for folder in ("symkin", "templates", "examples/urdf", "examples/calibration"):
        paths += sorted(p for p in (ROOT / folder).rglob("*")
                        if p.is_file() and "__pycache__" not in p.parts)
    for path in paths:
        digest.update(os.fsencode(path.relative_to(ROOT)))
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _section(text: str, line: int) -> str:
    """The README heading above ``line``."""
    headings = [m for m in re.finditer(r"^## (.+)$", text, re.M)
                if text[:m.start()].count("\n") + 1 < line]
    return headings[-1].group(1) if headings else "Introduction"


def _run_block(scratch: Path, line: int, block: str) -> list[dict]:
    """Run a console block's commands in order; each result's command, output, seconds."""
    results = []
    for command, _ in readme_examples.commands(block):
        skipped = next((why for prefix, why in SKIPPED.items()
                        if command.startswith(prefix)), None)
        if skipped:
            results.append({"command": command, "skipped": skipped})
            continue
        start = time.perf_counter()
        try:
            run = subprocess.run(command, shell=True, cwd=scratch,
                                 env=readme_examples.environment(), stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, timeout=COMMAND_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise ExtensionError(f"README.md line {line}: {command}: no result within "
                                 f"{COMMAND_TIMEOUT} s") from None
        output = run.stdout.replace(f"{scratch}{os.sep}", "").replace(str(scratch), ".")
        if run.returncode != 0:
            raise ExtensionError(f"README.md line {line}: {command}: exit code "
                                 f"{run.returncode}\n{output}")
        results.append({"command": command, "output": output,
                        "seconds": round(time.perf_counter() - start, 1)})
    return results


def run_examples(cache: Path) -> list[dict]:
    """Every README console block run in one scratch folder (blocks in parallel, each
    block's commands in order), or the cached results for the same sources."""
    key = _sources_key()
    if cache.is_file():
        saved = json.loads(cache.read_text(encoding="utf-8"))
        if saved.get("key") == key:
            return saved["blocks"]
    text = readme_examples.README.read_text(encoding="utf-8")
    found = readme_examples.blocks("console", text)
    with tempfile.TemporaryDirectory(prefix="symkin-docs-") as folder:
        scratch = readme_examples.prepare_scratch(Path(folder))
        with ThreadPoolExecutor(max_workers=min(4, os.cpu_count() or 2)) as pool:
            runs = list(pool.map(lambda item: _run_block(scratch, *item), found))
    blocks = [{"line": line, "section": _section(text, line), "commands": commands}
              for (line, _), commands in zip(found, runs)]
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps({"key": key, "blocks": blocks}, indent=1), encoding="utf-8")
    return blocks


def _fence(text: str) -> str:
    """A code fence longer than any run of backticks in ``text``."""
    return "`" * max([3] + [len(m) + 1 for m in re.findall(r"`{3,}", text)])


def write_examples(cache: Path) -> None:
    blocks = run_examples(cache)
    out: list[str] = []
    section = None
    skipped = []
    for block in blocks:
        if block["section"] != section:
            section = block["section"]
            out += [f"## {section}", ""]
        lines = []
        for result in block["commands"]:
            if "skipped" in result:
                skipped.append((block["line"], result))
                lines += [f"$ {result['command']}", "(not run here: see below)"]
                continue
            lines += [f"$ {result['command']}", *result["output"].rstrip("\n").splitlines()]
        body = "\n".join(lines)
        fence = _fence(body)
        seconds = sum(r.get("seconds", 0) for r in block["commands"])
        out += [f"README.md line {block['line']}, {seconds:.1f} s:", "",
                f"{fence}text", body, fence, ""]
    out += ["## Not run here", ""]
    out += [f"* `{result['command']}` (README.md line {line}): {result['skipped']}."
            for line, result in skipped]
    out.append("")
    write_if_changed(GENERATED / "examples.md", "\n".join(out))


# ------------------------------------------------------------------ Sphinx hooks


def generate(app) -> None:
    start = time.perf_counter()
    write_presets()
    commands_page = (DOCS / "guide" / "commands.md").read_text(encoding="utf-8")
    for name in write_cli_reference():
        if f"_generated/cli/{name}.txt" not in commands_page:
            LOG.warning("docs/guide/commands.md does not document 'symkin %s' (include "
                        "_generated/cli/%s.txt there)", name, name)
    write_figures()
    write_examples(Path(app.doctreedir) / "symkin-readme-examples.json")
    LOG.info("symkin_docs: generated pages in %.1f s", time.perf_counter() - start)


def copy_mathjax(app, exception) -> None:
    """Debian's MathJax 2.7 into ``_static/mathjax/``: what the TeX-AMS_CHTML configuration
    loads (input TeX, output CommonHTML and its TeX web fonts), once per output folder."""
    source = app.config.symkin_mathjax_source
    if exception is not None or not source or app.builder.format != "html":
        return
    source, target = Path(source), Path(app.outdir) / "_static" / "mathjax"
    if (target / "MathJax.js").is_file():
        return
    parts = ["MathJax.js", "config/TeX-AMS_CHTML.js", "config/local", "extensions",
             "jax/element", "jax/input/TeX", "jax/output/CommonHTML",
             "fonts/HTML-CSS/TeX/woff"]
    for part in parts:
        src, dst = source / part, target / part
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        elif src.is_file():
            shutil.copyfile(src, dst)


def setup(app):
    app.add_config_value("symkin_mathjax_source", None, "html")
    app.connect("builder-inited", generate)
    app.connect("build-finished", copy_mathjax)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
