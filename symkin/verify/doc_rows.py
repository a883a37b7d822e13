r"""The equations of one math body, as people lay them out.

A body is what a display (```` ```math ````, ``$$ $$``, ``\[ \]``, an ``equation`` or
``align`` environment) or an inline ``$ $`` holds. Its equations:

* ``aligned``, ``split``, ``gathered``, ``alignedat``, ``multlined`` and ``cases`` blocks are
  unwrapped (with a ``\left\{ ... \right.`` around them);
* rows are separated by ``\\`` (``\\[2pt]`` too) outside matrices;
* ``&`` marks alignment points: the cells of a row pair up as AMS ``align`` columns do
  (``a &= b & c &= d`` is two equations); a cell without ``=`` continues the one before it
  (``eqnarray``'s ``a & = & b``);
* several equations on one line are joined by ``\quad``, ``\qquad``, ``\text{and}`` or a comma
  or semicolon before spacing (``,\;``, ``;\quad``); a part without ``=`` continues the one
  before it;
* a row that starts with ``=`` continues the equation above it (``a &= b \\ &= c`` is one
  chain), as does a row without ``=`` (a right side broken over lines).

Each equation keeps the offset in the body where it starts (for its line number). Reading
is linear in the body's length.
"""

from __future__ import annotations

import re

from symkin.verify.latex_symbols import split_top

__all__ = ["body_equations"]

_BLOCKS = r"aligned|split|gathered|alignedat|multlined|alignat|align|gather|eqnarray" \
          r"|multline|flalign|equation"
_BEGIN = re.compile(r"\\begin\{(?:%s)\*?\}(?:\s*\[[tcb]\])?(?:\s*\{[0-9]+\})?" % _BLOCKS)
_END = re.compile(r"\\end\{(?:%s)\*?\}" % _BLOCKS)
# a system of equations: cases (a piecewise value inside an expression stays), or a block in
# \left\{ ... \right.
_SYSTEM = re.compile(r"^(\s*(?:\\left\s*\\\{\s*)?\\begin\{cases\}).*(\\end\{cases\}"
                     r"(?:\s*\\right\s*\.)?\s*[.,;]?\s*)$", re.S)
_BRACE = re.compile(r"^(\s*\\left\s*\\\{).*?(\\right\s*\.\s*[.,;]?\s*)$", re.S)
# several equations on one line: \quad, \qquad, \text{and}, or "," / ";" before spacing
_SPACING = r"(?:\\q?quad(?![A-Za-z])|\\[;,:> ]|~|\\(?:h|)space\{[^{}]*\})"
_JOINER = re.compile(r"\s*(?:[,;]\s*%s|%s*\s*\\q?quad(?![A-Za-z])|\s*\\text\{\s*(?:and|,)\s*\})"
                     r"(?:\s*%s)*" % (_SPACING, _SPACING, _SPACING))
_ROW_SKIP = re.compile(r"\s*\[[^\]\n]*\]")  # \\[2pt]
_LAYOUT = re.compile(r"\\(?:nonumber|notag)(?![A-Za-z])|\\(?:label|tag)\*?\{[^{}]*\}")


def _blank(match: re.Match) -> str:
    return re.sub(r"[^\n]", " ", match.group(0))


def _cuts(text: str, rows: bool) -> list[tuple[int, int, str]]:
    r"""The top-level separators of ``text`` (outside braces, parentheses, brackets and
    environments): (start, end, kind) with kind "row" (``\\``), "cell" (``&``) or "join";
    only joins unless ``rows``."""
    out: list[tuple[int, int, str]] = []
    depth = env = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "\\":
            if text.startswith(r"\begin{", i):
                env += 1
            elif text.startswith(r"\end{", i):
                env -= 1
            top = depth == 0 and env == 0
            if top and rows and text.startswith("\\\\", i):
                skip = _ROW_SKIP.match(text, i + 2)
                end = skip.end() if skip else i + 2
                out.append((i, end, "row"))
                i = end
                continue
            if top:
                m = _JOINER.match(text, i)
                if m and ("quad" in m.group(0) or r"\text" in m.group(0)):
                    out.append((i, m.end(), "join"))
                    i = m.end()
                    continue
            i += 2
            continue
        if c in "{([":
            depth += 1
        elif c in "})]":
            depth = max(depth - 1, 0)
        elif depth == 0 and env == 0:
            if c == "&" and rows:
                out.append((i, i + 1, "cell"))
            elif c in ",;":
                m = _JOINER.match(text, i)
                if m:
                    out.append((i, m.end(), "join"))
                    i = m.end()
                    continue
        i += 1
    return out


def _has_equals(text: str) -> bool:
    """Whether ``text`` has an ``=`` outside braces, parentheses and environments."""
    return len(split_top(text, "=")) > 1


def _pieces(text: str, start: int, cuts: list[tuple[int, int, str]], kinds: set[str]
            ) -> list[tuple[int, str]]:
    """``text`` cut at the separators of ``kinds``: (offset of the piece, piece)."""
    out = []
    position = 0
    for a, b, kind in cuts:
        if kind in kinds:
            out.append((start + position, text[position:a]))
            position = b
    out.append((start + position, text[position:]))
    return out


def _joined(parts: list[tuple[int, str]]) -> list[tuple[int, str]]:
    """Parts without ``=`` appended to the part before them (they continue it)."""
    out: list[tuple[int, str]] = []
    for offset, part in parts:
        if not part.strip():
            continue
        if out and not _has_equals(part):
            out[-1] = (out[-1][0], out[-1][1] + " " + part)
        else:
            out.append((offset, part))
    return out


def body_equations(body: str) -> list[tuple[int, str]]:
    """The equations of a math body: (offset in ``body`` where each starts, its text, with
    alignment marks and numbering commands removed)."""
    text = _LAYOUT.sub(_blank, body)
    text = _BEGIN.sub(_blank, text)
    text = _END.sub(_blank, text)
    for pattern in (_SYSTEM, _BRACE):
        m = pattern.match(text)
        if m:
            text = (re.sub(r"[^\n]", " ", m.group(1)) + text[m.end(1):m.start(2)] +
                    re.sub(r"[^\n]", " ", m.group(2)))
    cuts = _cuts(text, rows=True)
    equations: list[tuple[int, str]] = []
    rows = _pieces(text, 0, cuts, {"row"})
    for row_start, row in rows:
        cells = _pieces(row, row_start, _cuts(row, rows=True), {"cell"})
        # align's columns come in pairs (right-aligned left side, left-aligned right side)
        paired = [(cells[k][0], " ".join(c for _, c in cells[k:k + 2]))
                  for k in range(0, len(cells), 2)]
        for offset, piece in _joined(paired):
            for part_offset, part in _joined(_pieces(piece, offset,
                                                     _cuts(piece, rows=False), {"join"})):
                flat = re.sub(r"[ \t]+", " ", part).strip()  # its lines kept (entries' lines)
                if not flat:
                    continue
                lead = len(part) - len(part.lstrip())
                if equations and (flat.startswith("=") or not _has_equals(flat)):
                    equations[-1] = (equations[-1][0], equations[-1][1] + " " + flat)
                else:
                    equations.append((part_offset + lead, flat))
    return equations
