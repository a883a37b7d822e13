r"""Reading the math people write: one side of a LaTeX equation as matrix-level items
(matrices, named model quantities, scalar expressions) with SymPy's LaTeX parser for scalars.

The symbols and the text around them are ``latex_symbols``'s, the scalars ``latex_scalars``'s
(see there for the bounds: ``MAX_LENGTH`` characters an equation, ``MAX_DEPTH`` levels of
braces, ...).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from symkin.verify.latex_scalars import parse_scalar
from symkin.verify.latex_symbols import (
    MAX_DEPTH,
    MAX_LENGTH,
    MathError,
    Spellings,
    split_top,
    symbol_at,
    unbold,
)

__all__ = ["Item", "NAMED", "read_side"]


@dataclass(frozen=True)
class Item:
    """One factor of a side: ``kind`` "matrix" (rows of parsed entries, each with its text),
    "named" (a model quantity: ``name`` and postfix operations), "scalar" (a parsed
    expression), "group" (a parenthesised product of items)."""

    kind: str
    value: object
    text: str
    post: tuple[str, ...] = ()  # "T" (transpose), "inv" (inverse), applied in order
    lines: tuple[int, ...] = ()  # a matrix: the line of each row, from the side's first


# named quantities: (regex at a factor's start, name); the longest spellings first
_ARG = r"(?:\s*(?:\\left)?\(\s*(?:\\delta|\\beta_\{?s\}?|\\beta|\\theta|q)\s*(?:\\right)?\))?"
_SUP = r"\^\s*(?:\{\s*(?:\\#|\+|\\dagger|-1)\s*\}|\\#|\+|\\dagger)"
NAMED = [
    (re.compile(r"\\frac\{\\partial\s*f\}\{\\partial\s*q\}"), "dfdq"),
    (re.compile(r"\\frac\{\\partial\s*f\}\{\\partial\s*u\}"), "dfdu"),
    (re.compile(r"J\s*" + _SUP + _ARG), "jsharp"),
    (re.compile(r"J" + _ARG + r"\s*" + _SUP), "jsharp"),
    (re.compile(r"R\s*(?:\^\s*\{?\s*(?:\\top|T)\s*\}?)\s*(?:\\left)?\(\s*\\theta\s*(?:\\right)?\)"),
     "R_T"),
    (re.compile(r"R\s*(?:\\left)?\(\s*\\theta\s*(?:\\right)?\)"), "R"),
    (re.compile(r"\\Sigma" + _ARG), "Sigma"),
    (re.compile(r"C_\{?1\}?" + _ARG), "C1"),
    (re.compile(r"\\xi_\{?m\}?|\\xi(?![A-Za-z_])"), "twist"),
    (re.compile(r"\\dot\s*\{?\s*q\s*\}?"), "pose_dot"),
    (re.compile(r"J(?![_A-Za-z])" + _ARG), "J"),
    (re.compile(r"B(?![_A-Za-z])"), "B"),
    (re.compile(r"u(?![A-Za-z_])"), "inputs"),
    (re.compile(r"q(?![A-Za-z_])"), "pose"),
]
# a named matrix's argument, as in H(0) or J(\beta_s): a number or one symbol
_ALIAS_ARG = re.compile(r"\s*(?:\\left)?\(\s*([0-9.]+|\\?[A-Za-z]+(?:_\{?[A-Za-z0-9]+\}?)?)\s*"
                        r"(?:\\right)?\)")
_VECTORS = ("twist", "pose", "pose_dot", "inputs")
_POST = re.compile(r"\s*\^\s*(?:\{\s*(\\top|T|-1)\s*\}|(\\top|T))")
_MATRIX = re.compile(r"\\begin\{([bpvBV]?matrix|array)\}(\{[^{}]*\})?")


def read_side(text: str, spellings: Spellings, named: set[str],
              aliases: Mapping[str, str] | None = None) -> list[Item]:
    """One side of an equation as a product of items; ``named`` are the quantity names this
    document may use (J, jsharp, ...): a name the robot also uses as a symbol stays a symbol;
    ``aliases`` the document's own names of them (canonical spelling -> name)."""
    if len(text) > MAX_LENGTH:
        raise MathError(f"longer than {MAX_LENGTH} characters")
    _check_depth(text)
    # bold for vectors and matrices (\mathbf{J}, \boldsymbol{\xi}) is the same quantity, and
    # SymPy's own matrix printing, \left[\begin{matrix} ... \end{matrix}\right], a matrix
    text = unbold(text)
    text = re.sub(r"\\left\s*\[\s*(\\begin\{)", r"\1", text)
    text = re.sub(r"(\\end\{[a-zA-Z]*matrix\})\s*\\right\s*\]", r"\1", text)
    items: list[Item] = []
    scalar: list[str] = []
    depth = 0  # of braces in the scalar text so far: named quantities count only outside
    i = 0

    def flush() -> None:
        nonlocal depth
        depth = 0
        # a product sign between factors (J \cdot \xi_m) is the product itself
        chunk = re.sub(r"^\s*\\(?:cdot|times)(?![A-Za-z])|\\(?:cdot|times)\s*$", "",
                       "".join(scalar)).strip()
        scalar.clear()
        if not chunk:
            return
        if chunk in ("-", "+"):
            items.append(Item("scalar", sp.Integer(-1 if chunk == "-" else 1), chunk))
            return
        if items and len(split_top(chunk, "+-")) > 1 and split_top(chunk, "+-")[0].strip():
            raise MathError(f"a sum of matrices ({chunk!r}): write it as one matrix")
        items.append(Item("scalar", parse_scalar(chunk, spellings), chunk))

    while i < len(text):
        m = _MATRIX.match(text, i)
        if m:
            flush()
            env = m.group(1)
            end = text.find(r"\end{%s}" % env, m.end())
            if end < 0:
                raise MathError(f"\\begin{{{env}}} is never ended")
            # nested matrices are not matrices of numbers
            body = text[m.end():end]
            if _MATRIX.search(body):
                raise MathError("a matrix inside a matrix")
            rows, lines = [], []
            line = text.count("\n", 0, m.end())
            for row in split_top(body, "\\"):
                if row.strip():
                    lines.append(line + row[:len(row) - len(row.lstrip())].count("\n"))
                    rows.append([(parse_scalar(e, spellings), e.strip())
                                 for e in split_top(row, "&")])
                line += row.count("\n")
            if not rows or len({len(r) for r in rows}) != 1:
                raise MathError(f"the {env} has rows of different lengths")
            j = end + len(r"\end{%s}" % env)
            post, j = _postfix(text, j)
            items.append(Item("matrix", rows, text[m.start():j], post, tuple(lines)))
            i = j
            continue
        hit = None  # (end, quantity name)
        if depth == 0 and not (scalar and (scalar[-1].isalnum() or scalar[-1] in "_\\")):
            if aliases and (text[i].isalpha() or text[i] == "\\"):
                spelling, end = symbol_at(text, i)
                if spelling in aliases:
                    name = aliases[spelling]
                    argument = _ALIAS_ARG.match(text, end)
                    if argument and name not in _VECTORS and \
                            argument.group(1).strip() not in ("\\xi", "q", "u", *aliases):
                        end = argument.end()  # H(0), J(\beta_s): the matrix's argument
                    hit = (end, name)
            for pattern, name in NAMED if hit is None else ():
                m = pattern.match(text, i)
                if m and name in named:
                    hit = (m.end(), name)
                    break
        if hit:
            end, name = hit
            flush()
            post, j = _postfix(text, end)
            items.append(Item("named", name, text[i:j], post))
            i = j
            continue
        if text.startswith((r"\left(", "("), i):
            start = i + (6 if text.startswith(r"\left(", i) else 1)
            close = _close_paren(text, i)
            inner = text[start:close]
            # a parenthesised product of matrices, (J^\top J)^{-1}; plain scalars stay text
            inner_items = _try_items(inner, spellings, named, aliases) \
                if _matrix_level(inner, named) or aliases else None
            if inner_items is not None and any(it.kind != "scalar" for it in inner_items):
                flush()
                j = close + (7 if text.startswith(r"\right)", close) else 1)
                post, j = _postfix(text, j)
                items.append(Item("group", inner_items, text[i:j], post))
                i = j
                continue
        scalar.append(text[i])
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    flush()
    if not items:
        raise MathError("an empty side")
    return items


def _check_depth(text: str) -> None:
    """Refuse nesting beyond ``MAX_DEPTH`` in one pass: reading a parenthesis scans to its
    end, so deep nesting would cost time quadratic in the length."""
    depth = 0
    for c in text:
        if c in "{([":
            depth += 1
            if depth > MAX_DEPTH:
                raise MathError(f"braces or parentheses nested deeper than {MAX_DEPTH} levels")
        elif c in "})]":
            depth -= 1


def _matrix_level(text: str, named: set[str]) -> bool:
    """Whether ``text`` may hold a matrix or a named quantity (else it is a scalar)."""
    return r"\begin{" in text or any(name in named and pattern.search(text)
                                      for pattern, name in NAMED)


def _try_items(text: str, spellings: Spellings, named: set[str],
               aliases: Mapping[str, str] | None) -> list[Item] | None:
    try:
        return read_side(text, spellings, named, aliases)
    except MathError:
        return None


def _close_paren(text: str, i: int) -> int:
    """Index of the ``)`` / ``\\right)`` that closes the parenthesis opening at ``i``."""
    depth = 0
    j = i
    while j < len(text):
        if text.startswith(r"\left(", j) or text[j] == "(":
            depth += 1
            j += 6 if text.startswith(r"\left(", j) else 1
            continue
        if text.startswith(r"\right)", j) or text[j] == ")":
            depth -= 1
            if depth == 0:
                return j
            j += 7 if text.startswith(r"\right)", j) else 1
            continue
        j += 1
    raise MathError("a '(' is never closed")


def _postfix(text: str, j: int) -> tuple[tuple[str, ...], int]:
    post = []
    while True:
        m = _POST.match(text, j)
        if not m:
            return tuple(post), j
        post.append("inv" if (m.group(1) or m.group(2)) == "-1" else "T")
        j = m.end()
