"""Sphinx extension: what symkin's documentation generates when it builds.

On ``builder-inited`` it writes, each file only if its text changed (so an incremental build
rereads nothing that did not change):

* ``presets/<robot>.md`` and ``presets/index.md``: the Markdown derivation of every preset
  (the ``markdown`` target, i.e. ``symkin derive ROBOT --emit markdown``), each under a
  figure of the robot's layout, ``_generated/figures/presets/<robot>.svg``
  (``preset_figures``);
* ``_generated/cli/<command>.txt``: ``symkin <command> --help``, from the argparse parser;
* ``_generated/figures/*.svg``: the pictures of the conventions (``conventions_figures``).

The pages' examples (console, Python, C blocks) are rendered as they are written: the tests
run each of them once and compare its output (``tests/docs/test_pages.py``).

On ``build-finished`` it copies the system's MathJax (``symkin_mathjax_source``, set by
``conf.py`` when Debian's libjs-mathjax is installed) into the build, so math renders offline.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import time
from pathlib import Path

import conventions_figures
import preset_figures
from sphinx.errors import ExtensionError
from sphinx.util import logging

LOG = logging.getLogger(__name__)
DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
PRESETS = DOCS / "presets"
PRESET_FIGURES = GENERATED / "figures" / "presets"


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
    """The target's GitHub-flavoured page as a Sphinx page: it must start with a title, under
    which the figure of the robot's layout goes."""
    body = text.lstrip("\ufeff")
    if not re.search(r"^# ", body, re.M):
        body = f"# {robot}\n\n{body}"
    figure = (PRESET_FIGURES / f"{robot}.svg").relative_to(DOCS).as_posix()
    image = (f"\n![The layout of {robot}: its wheels, rollers and axles in the body frame]"
             f"(../{figure})\n")
    return re.sub(r"^# .*\n", lambda title: title.group(0) + image, body, count=1, flags=re.M)


def write_preset_figures(robots: list[str], folder: Path = PRESET_FIGURES
                         ) -> dict[str, preset_figures.Layout]:
    """``folder/<robot>.svg``: each robot's layout at its nominal values; returns them."""
    from symkin import load_robot

    drawn = {robot: preset_figures.layout(load_robot(robot)) for robot in robots}
    for robot, figure in drawn.items():
        write_if_changed(folder / f"{robot}.svg", figure.svg)
    for stale in folder.glob("*.svg"):
        if stale.stem not in robots:
            stale.unlink()
    return drawn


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
    written = [PRESETS / f"{robot}.md" for robot in [*robots, "index"]]
    written += [PRESET_FIGURES / f"{robot}.svg" for robot in robots]
    if stamp.is_file() and stamp.read_text() == key and all(p.is_file() for p in written):
        return robots
    write_preset_figures(robots)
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
             "builds, under a figure of the robot's layout at its nominal values. Each "
             "display equation is preceded by a `<!-- symkin: ROBOT KIND -->` "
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


# ------------------------------------------------------------------ what the pages depend on


def _sources_key() -> str:
    """A hash of everything the preset pages depend on: the package, its templates, this
    extension and the interpreter."""
    digest = hashlib.sha256(os.fsencode(sys.executable))
    paths = []
    for folder in ("symkin", "templates", "docs/_ext"):
        paths += sorted(p for p in (ROOT / folder).rglob("*")
                        if p.is_file() and "__pycache__" not in p.parts)
    for path in paths:
        digest.update(os.fsencode(path.relative_to(ROOT)))
        digest.update(path.read_bytes())
    return digest.hexdigest()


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
