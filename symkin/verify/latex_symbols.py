r"""The symbols of the math people write, and the text around them: a symbol's canonical
spelling, the ``Spellings`` that map them to SymPy symbols, layout stripped, a text split at
its top level, and every symbol of a scalar replaced by a placeholder for SymPy's parser.

Symbols are read by their spelling, normalised so that the usual ways of writing one symbol
agree: ``v_1`` = ``v_{1}``, ``\dot x_m`` = ``\dot{x}_{m}`` = ``\dot{x_m}``, ``\dot\theta`` =
``\dot{\theta}``. Every symbol of a side is replaced by a placeholder before SymPy's parser
(``parse_latex``, ANTLR backend) sees it, so compound names never reach its grammar, then mapped
back through ``Spellings``. A letter before a parenthesis is a product (``W(a + b)``), except
the unit step ``H(x)`` when ``H`` names nothing else; ``\operatorname{atan}_2(y, x)`` (and
``\operatorname{atan2}``, ``\arctan_2``) is the two-argument arctangent.

Bounds: an equation has at most ``MAX_LENGTH`` characters and ``MAX_DEPTH`` levels of
braces; a number literal at most ``MAX_DIGITS`` digits; the parsed tree at most ``MAX_NODES``
nodes (``latex_scalars``), a value at most ``MAX_MAGNITUDE``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import mpmath
import sympy as sp

__all__ = ["MathError", "canonical_symbol", "symbol_at", "unbold", "Spellings", "split_top",
           "strip_layout",
           "symbol_placeholders", "group_functions", "ATAN2_NAME", "MAX_LENGTH", "MAX_DEPTH",
           "MAX_DIGITS", "MAX_NODES", "MAX_MAGNITUDE"]

MAX_LENGTH = 20_000
MAX_DEPTH = 60
MAX_DIGITS = 40  # a 30-digit float as symkin prints one, with room
MAX_NODES = 20_000
MAX_MAGNITUDE = mpmath.mpf(10) ** 100


class MathError(ValueError):
    """An equation that cannot be read: the message says what and where (in the equation)."""


_GREEK = ("alpha beta gamma delta epsilon varepsilon zeta eta theta vartheta iota kappa lambda "
          "mu nu xi pi rho varrho sigma varsigma tau upsilon phi varphi chi psi omega Gamma "
          "Delta Theta Lambda Xi Pi Sigma Upsilon Phi Psi Omega ell").split()
# type faces: a name in one may have several letters (\mathrm{FL}, \mathcal{V})
_FACES = ("mathbf", "boldsymbol", "bm", "pmb", "mathit", "mathrm", "mathsf", "mathtt",
          "mathcal", "mathscr", "mathfrak", "mathbb")
_ACCENTS = ("dot", "ddot", "hat", "bar", "tilde", "vec", "check", "breve", *_FACES)
# spacing and layout that carry no math
_LAYOUT = re.compile(r"(?<!\\)\\(?:displaystyle|textstyle|quad|qquad|nonumber|notag|[,;:!> ])"
                     r"|\\(?:label|tag)\{[^{}]*\}|~")
_ATAN2 = re.compile(r"\\operatorname\{(?:atan|arctan)\}_\{?2\}?|\\operatorname\{a?(?:rc)?tan2\}"
                    r"|\\mathrm\{atan2\}|\\arctan_\{?2\}?|\\operatorname\{atan2\}")
ATAN2_NAME = "y_{0}"  # the placeholder function the parser sees for atan2
_PLACEHOLDER = "z_{%d}"


def _group(text: str, i: int) -> int:
    """Index just past the brace group that starts at ``text[i] == '{'``."""
    depth = 0
    for j in range(i, len(text)):
        c = text[j]
        if c == "\\":
            continue
        if c == "{" and (j == 0 or text[j - 1] != "\\"):
            depth += 1
            if depth > MAX_DEPTH:
                raise MathError(f"braces nested deeper than {MAX_DEPTH} levels")
        elif c == "}" and text[j - 1] != "\\":
            depth -= 1
            if depth == 0:
                return j + 1
    raise MathError("a '{' is never closed")


def _argument(text: str, i: int) -> tuple[str, int]:
    """The argument at ``i`` of a macro or a sub/superscript: a brace group's content, a
    command, or one character; returns (argument, index past it)."""
    while i < len(text) and text[i] == " ":
        i += 1
    if i >= len(text):
        raise MathError("a macro or '_' / '^' at the end has no argument")
    if text[i] == "{":
        end = _group(text, i)
        return text[i + 1:end - 1], end
    if text[i] == "\\":
        m = re.match(r"\\([A-Za-z]+|.)", text[i:])
        return m.group(0), i + m.end()
    return text[i], i + 1


_BOLD = re.compile(r"\\(?:mathbf|boldsymbol|bm)\{([^{}]*)\}")


def unbold(text: str) -> str:
    r"""Bold for vectors and matrices (``\mathbf{J}``, ``\boldsymbol{\xi}``) removed: the
    same quantity."""
    return _BOLD.sub(r"\1", text)


def canonical_symbol(text: str) -> str:
    r"""The canonical spelling of a symbol written ``text`` (``v_1`` -> ``v_{1}``,
    ``\dot x_m`` -> ``\dot{x}_{m}``, ``\dot{x_m}`` -> ``\dot{x}_{m}``); raises MathError if
    ``text`` is not one symbol."""
    token, end = symbol_at(text.strip(), 0)
    if token is None or end != len(text.strip()):
        raise MathError(f"{text!r} is not one symbol")
    return token


def symbol_at(text: str, i: int) -> tuple[str | None, int]:
    """The symbol starting at ``i`` (canonical spelling, index past it), or (None, i)."""
    if i >= len(text):
        return None, i
    accent = None
    j = i
    m = re.match(r"\\(%s)(?![A-Za-z])" % "|".join(_ACCENTS), text[j:])
    if m:
        accent = m.group(1)
        inner, j = _argument(text, j + m.end())
        base, sub_inner = _split_sub(inner.strip())
        if base is None and accent in _FACES and re.fullmatch(r"[A-Za-z]+", inner.strip()):
            base = inner.strip()
        if base is None:
            return None, i
    else:
        base, j = _base_at(text, j)
        if base is None:
            return None, i
        sub_inner = None
    k = j
    while k < len(text) and text[k] == " ":
        k += 1
    sub = sub_inner
    if k < len(text) and text[k] == "_" and sub is None:
        sub, j = _argument(text, k + 1)
    name = base if accent is None else r"\%s{%s}" % (accent, base)
    if sub is not None:
        name += "_{%s}" % " ".join(sub.split())
    return name, j


def _base_at(text: str, i: int) -> tuple[str | None, int]:
    if i < len(text) and text[i].isalpha() and text[i].isascii():
        return text[i], i + 1
    m = re.match(r"\\(%s)(?![A-Za-z])" % "|".join(_GREEK), text[i:])
    if m and m.group(1) != "pi":
        return m.group(0), i + m.end()
    return None, i


def _split_sub(inner: str) -> tuple[str | None, str | None]:
    """``x_m`` inside an accent -> (``x``, ``m``); ``x`` -> (``x``, None)."""
    base, j = _base_at(inner, 0)
    if base is None:
        return None, None
    rest = inner[j:].strip()
    if not rest:
        return base, None
    if rest.startswith("_"):
        sub, end = _argument(rest, 1)
        if rest[end:].strip() == "":
            return base, sub
    return None, None


class Spellings:
    """Canonical spelling -> SymPy symbol, for the model's symbols and a document's own."""

    def __init__(self, names: Mapping[str, sp.Symbol]):
        self.names = dict(names)

    def add(self, spelling: str, symbol: sp.Symbol) -> None:
        self.names[canonical_symbol(spelling)] = symbol

    def get(self, spelling: str) -> sp.Symbol | None:
        return self.names.get(spelling)


def strip_layout(text: str) -> str:
    r"""Spacing macros, ``\label``/``\tag``, ``\fitwidth{...}`` wrappers and trailing
    punctuation removed."""
    while (start := text.find(r"\fitwidth{")) >= 0:
        end = _group(text, start + len(r"\fitwidth"))
        text = text[:start] + text[start + len(r"\fitwidth{"):end - 1] + text[end:]
    text = _LAYOUT.sub(" ", text)
    return text.strip().rstrip(".,; ").strip()


def split_top(text: str, separators: str) -> list[str]:
    """``text`` split at the characters of ``separators`` that stand outside every brace,
    parenthesis and environment (``a = b`` at ``=``; a matrix row at ``&``)."""
    parts, depth, env, start, i = [], 0, 0, 0, 0
    while i < len(text):
        c = text[i]
        if text.startswith(r"\begin{", i):
            env += 1
        elif text.startswith(r"\end{", i):
            env -= 1
        if c == "\\":
            if text.startswith("\\\\", i) and "\\" in separators and depth == 0 and env == 0:
                parts.append(text[start:i])
                start = i + 2
            i += 2
            continue
        if c in "{([":
            depth += 1
        elif c in "})]":
            depth -= 1
        elif c in separators and depth == 0 and env == 0:
            parts.append(text[start:i])
            start = i + 1
        i += 1
    parts.append(text[start:])
    return parts


def group_functions(text: str) -> str:
    r"""``\cos{...}`` wrapped in braces: SymPy's parser otherwise reads ``\cos{(a)} \tan{(b)}``
    as cos(a tan(b))."""
    out, i = [], 0
    pattern = re.compile(r"\\(?:sin|cos|tan|arctan|arcsin|arccos|sinh|cosh|tanh|exp|ln|log)"
                         r"(?:\^\{[^{}]*\})?\{")
    while True:
        m = pattern.search(text, i)
        if m is None:
            return "".join(out) + text[i:]
        end = _group(text, m.end() - 1)
        inner = group_functions(text[m.end():end - 1])
        out.append(text[i:m.start()] + "{" + text[m.start():m.end()] + inner + "}}")
        i = end


def symbol_placeholders(text: str, spellings: Spellings, by_spelling: dict[str, str] | None = None
                  ) -> tuple[str, dict[str, str]]:
    """``text`` with every symbol replaced by ``z_{N}``; returns (text, placeholder ->
    canonical spelling)."""
    out: list[str] = []
    by_spelling = {} if by_spelling is None else by_spelling
    found: dict[str, str] = {v: k for k, v in by_spelling.items()}
    i = 0
    while i < len(text):
        c = text[i]
        if c == "\\":
            atan2 = _ATAN2.match(text, i)
            if atan2:
                # "atan2{\left(a, b\right)}" (SymPy's own printing of a call): unwrapped
                j = atan2.end()
                while j < len(text) and text[j] == " ":
                    j += 1
                out.append(" " + ATAN2_NAME)
                if j < len(text) and text[j] == "{":
                    end = _group(text, j)
                    inner, more = symbol_placeholders(text[j + 1:end - 1], spellings, by_spelling)
                    found.update(more)
                    out.append(inner)
                    j = end
                i = j
                continue
            m = re.match(r"\\([A-Za-z]+|.)", text[i:])
            word = m.group(1)
            if word in _ACCENTS or word in _GREEK and word != "pi":
                name, j = symbol_at(text, i)
                if name is None:
                    raise MathError(f"cannot read the symbol at {text[i:i + 20]!r}")
            elif word == "operatorname" or word == "mathrm" or word == "text":
                arg, j = _argument(text, i + m.end())
                raise MathError(f"unknown function or text \\{word}{{{arg}}}")
            else:
                out.append(m.group(0))
                if word.isalpha():
                    out.append(" ")
                i += m.end()
                continue
        elif c.isalpha() and c.isascii():
            name, j = symbol_at(text, i)
        else:
            if c.isdigit():
                m = re.match(r"[0-9]*\.?[0-9]*", text[i:])
                if len(m.group(0).replace(".", "")) > MAX_DIGITS:
                    raise MathError(f"a number with more than {MAX_DIGITS} digits")
                out.append(m.group(0))
                i += m.end()
                continue
            out.append(c)
            i += 1
            continue
        if name not in by_spelling:
            by_spelling[name] = _PLACEHOLDER % len(by_spelling)
            found[by_spelling[name]] = name
        out.append(" " + by_spelling[name] + " ")
        i = j
    return "".join(out), found
