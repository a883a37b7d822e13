r"""Finding the equations of a Markdown or LaTeX document and the markers that ask for a check.

A marker is a comment the document keeps, on its own line before the equation it marks::

    <!-- symkin: ROBOT KIND [OPTION ...] -->      (Markdown)
    % symkin: ROBOT KIND [OPTION ...]            (LaTeX, and Markdown; any number of %)

It marks the next equation after it (a marker whose words start with ``...`` continues the one
before it); one inside a math block (a ``%`` comment line) marks the
equations after it in that block. Markdown equations: fenced ``math`` blocks, ``$$ ... $$`` and
``$ ... $`` (not in code); LaTeX: ``equation``, ``align``, ``gather``, ``multline`` (and their
starred forms), ``\[ \]``, ``$$ $$``, ``\( \)`` and ``$ $`` (not in comments or ``verbatim``).
A block holds as many equations as ``doc_rows`` finds in it (rows, alignment columns, several
on a line), each under the block's marker. Line numbers are 1-based. A line that is almost a
marker (a misspelt ``symkin``, no colon, another comment style) is reported by
``near_markers``. Reading is linear in the document's length (at most ``MAX_DOCUMENT``
characters and ``MAX_EQUATIONS`` equations).
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from pathlib import Path

from symkin.errors import SymkinError
from symkin.verify.doc_rows import body_equations

__all__ = ["Marker", "Equation", "scan", "near_markers", "document_format", "KINDS",
           "MAX_DOCUMENT", "MAX_EQUATIONS"]

MAX_DOCUMENT = 5_000_000  # characters
MAX_EQUATIONS = 250_000

KINDS = ("J", "jsharp", "Sigma", "C1", "B", "ik", "fk", "fk_global", "ik_global", "dfdq",
         "dfdu", "coupling", "effective_track", "define")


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


_MARKER_WORDS = re.compile(r"symkin:\s*(.*)", re.S)  # a comment may span lines
_PERCENT_MARKER = re.compile(r"^[ \t]*%+[ \t]*symkin:(.*?)(?:%%[ \t]*)?$", re.M)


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


class _Lines:
    """Line numbers of offsets in one text, by bisection (linear in the text overall)."""

    def __init__(self, text: str):
        self._newlines = [m.start() for m in re.finditer("\n", text)]

    def __call__(self, offset: int) -> int:
        return bisect.bisect_left(self._newlines, offset) + 1


# a body: (offset of its first character in the document, its text, display)
_Body = tuple[int, str, bool]


def scan(path: Path, text: str) -> list[Equation]:
    """Every equation of the document, in order, with the marker that asks for its check."""
    if len(text) > MAX_DOCUMENT:
        raise SymkinError(f"{path}: longer than {MAX_DOCUMENT} characters")
    line_of = _Lines(text)
    markdown = document_format(path) == "markdown"
    markers, bodies = (_markdown if markdown else _latex)(text)
    marks = [(offset, _marker(words, line_of(offset), str(path)))
             for offset, words in _continued(sorted(markers), bodies)]
    out: list[Equation] = []
    pending: Marker | None = None
    k = 0  # the next marker
    for start, body, display in bodies:
        cuts = [0]
        owners = [None]
        while k < len(marks) and marks[k][0] < start + len(body):
            offset, marker = marks[k]
            k += 1
            if offset < start:  # before the body
                if pending is not None:
                    raise SymkinError(f"{path}:{pending.line}: a symkin marker with no "
                                      "equation before the next marker")
                pending = marker
            else:  # a comment line inside the body: marks what follows it there
                cuts.append(offset - start)
                owners.append(marker)
        for i, cut in enumerate(cuts):
            if owners[i] is not None:
                if pending is not None:
                    raise SymkinError(f"{path}:{pending.line}: a symkin marker with no "
                                      "equation before the next marker")
                pending = owners[i]
            segment = body[cut:cuts[i + 1]] if i + 1 < len(cuts) else body[cut:]
            found = body_equations(segment)
            if not found and len(cuts) == 1:  # an empty or unreadable block is one equation
                found = [(len(segment) - len(segment.lstrip()), " ".join(segment.split()))]
            for offset, equation in found:
                out.append(Equation(line_of(start + cut + offset), equation, display,
                                    pending))
            if found:
                pending = None
        if len(out) > MAX_EQUATIONS:
            raise SymkinError(f"{path}: more than {MAX_EQUATIONS} equations")
    for _, marker in marks[k:]:
        if pending is not None:
            raise SymkinError(f"{path}:{pending.line}: a symkin marker with no equation "
                              "before the next marker")
        pending = marker
    if pending is not None:
        raise SymkinError(f"{path}:{pending.line}: a symkin marker with no equation after it")
    return out


def _continued(markers: list[tuple[int, str]], bodies: list[_Body]) -> list[tuple[int, str]]:
    """A marker whose words start with ``...`` continues the marker before it (a long LaTeX
    marker over several comment lines), when no equation stands between them."""
    starts = sorted(start for start, _, _ in bodies)
    out: list[tuple[int, str]] = []
    for offset, words in markers:
        if words.split()[:1] == ["..."] and out and \
                bisect.bisect_left(starts, out[-1][0]) == bisect.bisect_left(starts, offset):
            out[-1] = (out[-1][0], out[-1][1] + " " + words.split(None, 1)[1]
                       if len(words.split()) > 1 else out[-1][1])
            continue
        out.append((offset, words))
    return out


_NEAR = re.compile(r"^[ \t]*(%+|<!--|//+|#+|;+)[ \t]*([A-Za-z]{4,9})[ \t]*(:?)[ \t]*(.*)$",
                   re.M)


def near_markers(path: Path, text: str) -> list[tuple[int, str]]:
    """Lines that are almost a marker: (line, what is wrong). A misspelt ``symkin``, a
    missing colon (where the words after it name a robot and a kind), or a comment style the
    format does not read (``//``; ``#`` and ``<!--`` in LaTeX; a Markdown ``#`` line is a
    heading)."""
    markdown = document_format(path) == "markdown"
    line_of = _Lines(text)
    out = []
    for m in _NEAR.finditer(text):
        style, word, colon, rest = m.groups()
        if _distance(word.lower(), "symkin") > 2 or markdown and style.startswith("#"):
            continue  # (a Markdown line that starts with '#' is a heading)
        words = rest.replace("-->", " ").split()
        looks = colon or (len(words) >= 2 and words[1] in KINDS)
        if not looks:
            continue
        readable = style.startswith("%") or style == "<!--" and markdown
        if word == "symkin" and colon and readable:
            continue  # a marker
        if word != "symkin":
            why = f"{word!r} is not 'symkin'"
        elif not colon:
            why = "no ':' after 'symkin'"
        else:
            why = f"a {style!r} comment is not read here"
        form = "<!-- symkin: ROBOT KIND [OPTIONS] -->" if markdown else \
            "% symkin: ROBOT KIND [OPTIONS]"
        out.append((line_of(m.start()), f"not a marker ({why}): write '{form}'"))
    return out


def _distance(a: str, b: str) -> int:
    """Levenshtein distance of two short words."""
    previous = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        current = [i]
        for j, cb in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1,
                               previous[j - 1] + (ca != cb)))
        previous = current
    return previous[-1]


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
_COMMENT = re.compile(r"(?<!\\)%[^\n]*")


def _markdown(text: str) -> tuple[list[tuple[int, str]], list[_Body]]:
    markers: list[tuple[int, str]] = []
    bodies: list[_Body] = []
    position = 0
    for fence in _FENCE.finditer(text):
        _markdown_text(text, position, fence.start(), markers, bodies)
        info = fence.group(3).strip().split()
        if info and info[0] == "math":
            _math_body(fence.start(4), fence.group(4), True, markers, bodies)
        position = fence.end()
    _markdown_text(text, position, len(text), markers, bodies)
    return markers, bodies


def _math_body(start: int, body: str, display: bool, markers: list, bodies: list) -> None:
    """A Markdown math body: its ``%`` comment lines blanked (markers among them kept)."""
    for m in _PERCENT_MARKER.finditer(body):
        markers.append((start + m.start(), m.group(1)))
    bodies.append((start, _COMMENT.sub(_blank, body), display))


def _markdown_text(text: str, start: int, end: int, markers: list, bodies: list) -> None:
    gap = start  # "% symkin:" lines between the tokens (those in math: _math_body's)
    for m in _MD_TOKENS.finditer(text, start, end):
        markers.extend((p.start(), p.group(1))
                       for p in _PERCENT_MARKER.finditer(text, gap, m.start()))
        gap = m.end()
        if m.group("comment") is not None:
            found = _MARKER_WORDS.match(m.group("comment").strip())
            if found:
                markers.append((m.start(), found.group(1)))
        elif m.group("display") is not None:
            _math_body(m.start("display"), m.group("display"), True, markers, bodies)
        elif m.group("inline") is not None:
            bodies.append((m.start("inline"), m.group("inline"), False))
    markers.extend((p.start(), p.group(1)) for p in _PERCENT_MARKER.finditer(text, gap, end))


# ---------------------------------------------------------------------------------------------
# LaTeX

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


def _latex(text: str) -> tuple[list[tuple[int, str]], list[_Body]]:
    clean = _VERBATIM.sub(_blank, text)
    markers = [(m.start(), m.group(1)) for m in _PERCENT_MARKER.finditer(clean)]
    clean = _COMMENT.sub(_blank, clean)
    bodies: list[_Body] = []
    for m in _TEX_MATH.finditer(clean):
        group = next(g for g in ("envbody", "bracket", "dollars", "paren", "inline")
                     if m.group(g) is not None)
        bodies.append((m.start(group), m.group(group), group not in ("inline", "paren")))
    return markers, bodies
