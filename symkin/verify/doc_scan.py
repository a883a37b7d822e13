r"""Finding the equations of a Markdown or LaTeX document and the markers that ask for a check.

A marker is a comment the document keeps, on its own line before the equation it marks::

    <!-- symkin: ROBOT KIND [OPTION ...] -->      (Markdown)
    % symkin: ROBOT KIND [OPTION ...]            (LaTeX)

It marks the next equation after it. Markdown equations: fenced ``math`` blocks, ``$$ ... $$``
and ``$ ... $`` (not in code); LaTeX: ``equation``, ``align``, ``gather``, ``multline`` (and
their starred forms), ``\[ \]``, ``$$ $$``, ``\( \)`` and ``$ $`` (not in comments or
``verbatim``). A line of an ``align`` that starts with ``=`` continues the equation above it;
other lines are equations of their own, under the same marker. Line numbers are 1-based.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from symkin.errors import SymkinError

__all__ = ["Marker", "Equation", "scan", "document_format", "MAX_DOCUMENT"]

MAX_DOCUMENT = 5_000_000  # characters


@dataclass(frozen=True)
class Marker:
    line: int
    robot: str
    kind: str
    options: tuple[str, ...]  # "NAME=EXPR", as written

    @property
    def label(self) -> str:
        return " ".join((self.robot, self.kind, *self.options))


@dataclass(frozen=True)
class Equation:
    line: int
    text: str  # the math, without its delimiters
    display: bool
    marker: Marker | None


_MARKER_WORDS = re.compile(r"symkin:\s*(.*)")


def _marker(body: str, line: int, source: str) -> Marker:
    words = body.split()
    if len(words) < 2:
        raise SymkinError(f"{source}:{line}: a symkin marker names a robot and what the "
                          "equation is: 'symkin: ROBOT KIND [OPTIONS]' (e.g. 'symkin: "
                          "mecanum ik')")
    return Marker(line, words[0], words[1], tuple(words[2:]))


def document_format(path: Path) -> str:
    """"markdown" or "latex", from the file's suffix."""
    suffix = path.suffix.lower()
    if suffix in (".md", ".markdown", ".mdown"):
        return "markdown"
    if suffix in (".tex", ".ltx", ".latex"):
        return "latex"
    raise SymkinError(f"{path}: not a Markdown (.md) or LaTeX (.tex) document")


def _line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def scan(path: Path, text: str) -> list[Equation]:
    """Every equation of the document, in order, with the marker that asks for its check."""
    if len(text) > MAX_DOCUMENT:
        raise SymkinError(f"{path}: longer than {MAX_DOCUMENT} characters")
    found = _markdown(text, str(path)) if document_format(path) == "markdown" else \
        _latex(text, str(path))
    out: list[Equation] = []
    pending: Marker | None = None
    for kind, line, value, display in found:
        if kind == "marker":
            if pending is not None:
                raise SymkinError(f"{path}:{pending.line}: a symkin marker with no equation "
                                  "before the next marker")
            pending = value
            continue
        for offset, equation in value:
            out.append(Equation(line + offset, equation, display, pending))
        pending = None
    if pending is not None:
        raise SymkinError(f"{path}:{pending.line}: a symkin marker with no equation after it")
    return out


# ---------------------------------------------------------------------------------------------
# Markdown

_FENCE = re.compile(r"^( {0,3})(`{3,}|~{3,})[ \t]*([^\n`]*)\n(.*?)^ {0,3}\2[`~]*[ \t]*$",
                    re.M | re.S)
_MD_TOKENS = re.compile(
    r"<!--(?P<comment>.*?)-->"
    r"|(?P<code>`+)(?P<codebody>.*?)(?P=code)"
    r"|\$\$(?P<display>.+?)\$\$"
    r"|(?<![\\$])\$(?!\$)(?P<inline>[^$\n]+?)(?<![\\\s])\$(?!\$)",
    re.S)


def _markdown(text: str, source: str) -> list[tuple]:
    out: list[tuple] = []
    position = 0
    for fence in _FENCE.finditer(text):
        out += _markdown_text(text, position, fence.start(), source)
        info = fence.group(3).strip().split()
        if info and info[0] == "math":
            line = _line_of(text, fence.start(4))
            out.append(("equation", line, [(0, fence.group(4).strip())], True))
        position = fence.end()
    out += _markdown_text(text, position, len(text), source)
    return out


def _markdown_text(text: str, start: int, end: int, source: str) -> list[tuple]:
    out: list[tuple] = []
    for m in _MD_TOKENS.finditer(text, start, end):
        line = _line_of(text, m.start())
        if m.group("comment") is not None:
            found = _MARKER_WORDS.match(m.group("comment").strip())
            if found:
                out.append(("marker", line, _marker(found.group(1), line, source), False))
        elif m.group("display") is not None:
            body = m.group("display")
            lead = len(body) - len(body.lstrip())
            out.append(("equation", _line_of(text, m.start("display") + lead),
                        [(0, body.strip())], True))
        elif m.group("inline") is not None:
            out.append(("equation", line, [(0, m.group("inline").strip())], False))
    return out


# ---------------------------------------------------------------------------------------------
# LaTeX

_COMMENT = re.compile(r"(?<!\\)%[^\n]*")
_VERBATIM = re.compile(r"\\begin\{(verbatim|lstlisting|minted)\*?\}.*?\\end\{\1\*?\}", re.S)
_ENVIRONMENTS = "equation|align|gather|multline|eqnarray|displaymath|math|flalign"
_TEX_MATH = re.compile(
    r"\\begin\{(?P<env>(?:%s)\*?)\}(?P<envbody>.*?)\\end\{(?P=env)\}" % _ENVIRONMENTS
    + r"|\\\[(?P<bracket>.*?)\\\]"
    r"|\$\$(?P<dollars>.*?)\$\$"
    r"|\\\((?P<paren>.*?)\\\)"
    r"|(?<![\\$])\$(?!\$)(?P<inline>[^$]+?)(?<!\\)\$",
    re.S)


def _blank(match: re.Match) -> str:
    """A match replaced by spaces (newlines kept), so offsets and line numbers stay."""
    return re.sub(r"[^\n]", " ", match.group(0))


def _latex(text: str, source: str) -> list[tuple]:
    markers = []
    for m in re.finditer(r"^[ \t]*%[ \t]*symkin:(.*)$", text, re.M):
        line = _line_of(text, m.start())
        markers.append((m.start(), ("marker", line, _marker(m.group(1), line, source), False)))
    clean = _VERBATIM.sub(_blank, text)
    clean = _COMMENT.sub(_blank, clean)
    equations = []
    for m in _TEX_MATH.finditer(clean):
        group = next(g for g in ("envbody", "bracket", "dollars", "paren", "inline")
                     if m.group(g) is not None)
        body = m.group(group)
        body_start = m.start(group)
        line = _line_of(clean, body_start + len(body) - len(body.lstrip()))
        display = group != "inline" and group != "paren"
        env = (m.group("env") or "").rstrip("*")
        if env in ("align", "gather", "eqnarray", "flalign", "multline"):
            parts = _align_lines(body, _line_of(clean, body_start), line)
        else:
            parts = [(0, body.strip())]
        equations.append((m.start(), ("equation", line, parts, display)))
    return [item for _, item in sorted(markers + equations, key=lambda kv: kv[0])]


def _align_lines(body: str, first_line: int, line: int) -> list[tuple[int, str]]:
    """The equations of an ``align`` body: rows split at ``\\\\``, alignment ``&`` removed, a
    row that starts with ``=`` joined to the one above; (line offset from ``line``, text)."""
    from symkin.verify.latex_symbols import split_top

    out: list[tuple[int, str]] = []
    offset = 0
    for row in split_top(body, "\\"):
        row_line = first_line + offset + (len(row) - len(row.lstrip("\n")))
        offset += row.count("\n")
        flat = " ".join(part for part in split_top(row, "&")).strip()
        flat = re.sub(r"\\(?:nonumber|notag)\b", "", flat).strip()
        if not flat:
            continue
        if flat.startswith("=") and out:
            out[-1] = (out[-1][0], out[-1][1] + " " + flat)
        else:
            out.append((row_line - line, flat))
    return out
