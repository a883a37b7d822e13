r"""Markdown target: ``<robot>.md``, the LaTeX document's content as GitHub-flavoured Markdown.

The content is ``symkin.printing.document``'s, as in ``<robot>.tex``; math stays LaTeX, in what
MathJax (GitHub) and KaTeX (GitLab) render: every display a fenced ``math`` block (which no
Markdown escaping reaches) after its ``<!-- symkin: ROBOT KIND [OPTIONS] -->`` marker line,
short inline math ``$...$`` in text and table cells (written without ``|`` and ``\\``, which
Markdown would take for a cell border or an escape). Text fields escape every character
Markdown would read as syntax, tables are GFM pipe tables.
"""

from __future__ import annotations

import re

from symkin.derivation.model import KinematicModel
from symkin.targets.latex.document import content
from symkin.targets.render import provenance, render_template

__all__ = ["render", "escape_markdown", "inline_math", "prose"]

# ASCII characters that are Markdown syntax anywhere in a line (GFM: emphasis, links, HTML,
# entities, code, math, strikethrough, table cells, headings)
_SPECIAL = frozenset("\\`*_[]<>|#~$&!{}")
# what is syntax at the start of a line only: list items, block quotes, setext underlines
_LEADING = re.compile(r"[-+=]|[0-9]+[.)]")


def escape_markdown(text: str) -> str:
    """``text`` as Markdown that shows every character as written (in a table cell too)."""
    out = "".join("\\" + c if c in _SPECIAL else c for c in text)
    leading = _LEADING.match(out)
    if leading:  # "- a", "1. a": a list item at the start of a line
        end = leading.end()
        out = out[:end - 1] + "\\" + out[end - 1:]
    return out


def inline_math(latex: str) -> str:
    r"""LaTeX math as ``$...$``: ``|`` written ``\vert`` (a cell border otherwise), ``\\``
    written ``\cr`` (an escaped backslash otherwise)."""
    latex = latex.replace("\\\\", "\\cr ").replace("\\|", "\\Vert ").replace("|", "\\vert ")
    return "$" + latex.strip() + "$"


def prose(text: str) -> str:
    """A sentence of plain text with ``$...$`` math (``symkin.printing.document``'s prose)."""
    parts = text.split("$")
    return "".join(escape_markdown(p) if i % 2 == 0 else inline_math(p)
                   for i, p in enumerate(parts))


def _comment(text: str) -> str:
    """Text inside an HTML comment (no ``--``, which could close it)."""
    while "--" in text:
        text = text.replace("--", "- -")
    return text


def render(model: KinematicModel) -> list[tuple[str, str]]:
    info = provenance(model)
    info = {**info, "calibration": _comment(info["calibration"])}
    return [render_template(
        "markdown", "ROBOT.md.jinja", model.robot.name, info=info,
        source=escape_markdown(info["source"]), math=inline_math, prose=prose,
        **content(model, escape_markdown, lambda exponent: "<sup>%s</sup>" % exponent),
    )]
