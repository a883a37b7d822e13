r"""Reading the math people write: one side of a LaTeX equation as matrix-level items
(matrices, named model quantities, scalar expressions) with SymPy's LaTeX parser for scalars.

Symbols are read by their spelling, normalised so that the usual ways of writing one symbol
agree: ``v_1`` = ``v_{1}``, ``\dot x_m`` = ``\dot{x}_{m}`` = ``\dot{x_m}``, ``\dot\theta`` =
``\dot{\theta}``. Every symbol of a side is replaced by a placeholder before SymPy's parser
(``parse_latex``, ANTLR backend) sees it, so compound names never reach its grammar, then mapped
back through ``Spellings``. A letter before a parenthesis is a product (``W(a + b)``), except
the unit step ``H(x)`` when ``H`` names nothing else; ``\operatorname{atan}_2(y, x)`` (and
``\operatorname{atan2}``, ``\arctan_2``) is the two-argument arctangent.

Bounds: an equation has at most ``MAX_LENGTH`` characters and ``MAX_DEPTH`` levels of
braces; a number literal at most ``MAX_DIGITS`` digits; the parsed tree at most ``MAX_NODES``
nodes. Nothing is evaluated symbolically while parsing (the parser builds unevaluated trees);
``evaluate`` computes a tree in fixed precision and refuses magnitudes beyond 1e100.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping
from dataclasses import dataclass

import mpmath
import sympy as sp

__all__ = ["MathError", "canonical_symbol", "Spellings", "Item", "read_side", "parse_scalar",
           "evaluate", "split_top", "strip_layout", "MAX_LENGTH"]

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
_ACCENTS = ("dot", "ddot", "hat", "bar", "tilde", "vec", "mathbf", "boldsymbol", "mathit",
            "mathrm")
_FUNCTIONS = ("sin", "cos", "tan", "cot", "sec", "csc", "arcsin", "arccos", "arctan", "sinh",
              "cosh", "tanh", "exp", "log", "ln", "sqrt", "frac", "dfrac", "tfrac", "cdot",
              "times", "left", "right", "pi", "operatorname", "big", "Big", "bigg", "Bigg")
# spacing and layout that carry no math
_LAYOUT = re.compile(r"(?<!\\)\\(?:displaystyle|textstyle|quad|qquad|nonumber|notag|[,;:!> ])"
                     r"|\\(?:label|tag)\{[^{}]*\}|~")
_ATAN2 = re.compile(r"\\operatorname\{(?:atan|arctan)\}_\{?2\}?|\\operatorname\{a?(?:rc)?tan2\}"
                    r"|\\mathrm\{atan2\}|\\arctan_\{?2\}?|\\operatorname\{atan2\}")
_ATAN2_NAME = "y_{0}"  # the placeholder function the parser sees for atan2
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


def canonical_symbol(text: str) -> str:
    r"""The canonical spelling of a symbol written ``text`` (``v_1`` -> ``v_{1}``,
    ``\dot x_m`` -> ``\dot{x}_{m}``, ``\dot{x_m}`` -> ``\dot{x}_{m}``); raises MathError if
    ``text`` is not one symbol."""
    token, end = _symbol_at(text.strip(), 0)
    if token is None or end != len(text.strip()):
        raise MathError(f"{text!r} is not one symbol")
    return token


def _symbol_at(text: str, i: int) -> tuple[str | None, int]:
    """The symbol starting at ``i`` (canonical spelling, index past it), or (None, i)."""
    accent = None
    j = i
    m = re.match(r"\\(%s)(?![A-Za-z])" % "|".join(_ACCENTS), text[j:])
    if m:
        accent = m.group(1)
        inner, j = _argument(text, j + m.end())
        base, sub_inner = _split_sub(inner.strip())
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


@dataclass(frozen=True)
class Item:
    """One factor of a side: ``kind`` "matrix" (rows of parsed entries, each with its text),
    "named" (a model quantity: ``name`` and postfix operations), "scalar" (a parsed
    expression), "group" (a parenthesised product of items)."""

    kind: str
    value: object
    text: str
    post: tuple[str, ...] = ()  # "T" (transpose), "inv" (inverse), applied in order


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
_POST = re.compile(r"\s*\^\s*(?:\{\s*(\\top|T|-1)\s*\}|(\\top|T))")
_MATRIX = re.compile(r"\\begin\{([bpvBV]?matrix|array)\}(\{[^{}]*\})?")


def read_side(text: str, spellings: Spellings, named: set[str]) -> list[Item]:
    """One side of an equation as a product of items; ``named`` are the quantity names this
    document may use (J, jsharp, ...): a name the robot also uses as a symbol stays a symbol."""
    if len(text) > MAX_LENGTH:
        raise MathError(f"longer than {MAX_LENGTH} characters")
    # bold for vectors and matrices (\mathbf{J}, \boldsymbol{\xi}) is the same quantity, and
    # SymPy's own matrix printing, \left[\begin{matrix} ... \end{matrix}\right], a matrix
    text = re.sub(r"\\(?:mathbf|boldsymbol|bm)\{([^{}]*)\}", r"\1", text)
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
            rows = []
            for row in split_top(body.strip(), "\\"):
                if not row.strip():
                    continue
                rows.append([(parse_scalar(e, spellings), e.strip())
                             for e in split_top(row, "&")])
            if not rows or len({len(r) for r in rows}) != 1:
                raise MathError(f"the {env} has rows of different lengths")
            j = end + len(r"\end{%s}" % env)
            post, j = _postfix(text, j)
            items.append(Item("matrix", rows, text[m.start():j], post))
            i = j
            continue
        hit = None
        if depth == 0 and not (scalar and (scalar[-1].isalnum() or scalar[-1] in "_\\")):
            for pattern, name in NAMED:
                m = pattern.match(text, i)
                if m and name in named:
                    hit = (m, name)
                    break
        if hit:
            m, name = hit
            flush()
            post, j = _postfix(text, m.end())
            items.append(Item("named", name, text[i:j], post))
            i = j
            continue
        if text.startswith((r"\left(", "("), i):
            start = i + (6 if text.startswith(r"\left(", i) else 1)
            close = _close_paren(text, i)
            inner = text[start:close]
            # a parenthesised product of matrices, (J^\top J)^{-1}; plain scalars stay text
            inner_items = _try_items(inner, spellings, named) if _matrix_level(inner, named) \
                else None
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


def _matrix_level(text: str, named: set[str]) -> bool:
    """Whether ``text`` may hold a matrix or a named quantity (else it is a scalar)."""
    return r"\begin{" in text or any(name in named and pattern.search(text)
                                      for pattern, name in NAMED)


def _try_items(text: str, spellings: Spellings, named: set[str]) -> list[Item] | None:
    try:
        return read_side(text, spellings, named)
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


# ---------------------------------------------------------------------------------------------
# scalars


def _group_functions(text: str) -> str:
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
        inner = _group_functions(text[m.end():end - 1])
        out.append(text[i:m.start()] + "{" + text[m.start():m.end()] + inner + "}}")
        i = end


def _placeholders(text: str, spellings: Spellings, by_spelling: dict[str, str] | None = None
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
                out.append(" " + _ATAN2_NAME)
                if j < len(text) and text[j] == "{":
                    end = _group(text, j)
                    inner, more = _placeholders(text[j + 1:end - 1], spellings, by_spelling)
                    found.update(more)
                    out.append(inner)
                    j = end
                i = j
                continue
            m = re.match(r"\\([A-Za-z]+|.)", text[i:])
            word = m.group(1)
            if word in _ACCENTS or word in _GREEK and word != "pi":
                name, j = _symbol_at(text, i)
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
            name, j = _symbol_at(text, i)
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


def parse_scalar(text: str, spellings: Spellings) -> sp.Expr:
    """A scalar expression in LaTeX as an unevaluated SymPy tree over ``spellings``' symbols.
    Unknown symbols raise MathError naming them."""
    text = text.strip()
    if not text:
        raise MathError("an empty entry")
    depth = 0
    for c in text:
        depth += {"{": 1, "}": -1, "(": 1, ")": -1}.get(c, 0)
        if depth > MAX_DEPTH:
            raise MathError(f"braces nested deeper than {MAX_DEPTH} levels")
    text = re.sub(r"\\[dt]frac", r"\\frac", text)
    text, found = _placeholders(text, spellings)
    # "\tan \theta / (2W)": a function written without braces takes the symbol after it
    text = re.sub(r"(\\(?:sin|cos|tan|cot|sec|csc|arcsin|arccos|arctan|sinh|cosh|tanh|exp|ln|log)"
                  r"(?:\^\{[^{}]*\}|\^[0-9])?)\s+(z_\{[0-9]+\})", r"{\1{\2}}", text)
    text = _group_functions(text)
    return _resolve(_parsed(" ".join(text.split())), found, spellings)


@functools.lru_cache(maxsize=4096)
def _parsed(text: str) -> sp.Basic:
    """SymPy's parse of a placeholder text; cached, since documents repeat entries (0, 1,
    L + W) and the ANTLR parser takes some 30 ms a call. Plain integers and single symbols
    skip it."""
    from sympy.parsing.latex import parse_latex
    from sympy.parsing.latex.errors import LaTeXParsingError

    simple = re.fullmatch(r"(-?)\s*(?:([0-9]+)|(z_\{[0-9]+\}))", text)
    if simple:
        sign, number, symbol = simple.groups()
        value = sp.Integer(number) if number else sp.Symbol(symbol)
        return sp.Mul(-1, value, evaluate=False) if sign else value
    try:
        with _quiet():
            return parse_latex(text)
    except (LaTeXParsingError, Exception) as exc:  # the ANTLR parser raises several kinds
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise MathError(f"SymPy's LaTeX parser cannot read it ({message})") from None


class _quiet:
    """ANTLR prints syntax errors on stderr before raising: keep the report clean."""

    def __enter__(self) -> None:
        import contextlib
        import io

        self._redirect = contextlib.redirect_stderr(io.StringIO())
        self._redirect.__enter__()

    def __exit__(self, *exc: object) -> None:
        self._redirect.__exit__(*exc)


_ALLOWED = (sp.Add, sp.Mul, sp.Pow, sp.Symbol, sp.Number, sp.sin, sp.cos, sp.tan, sp.cot,
            sp.sec, sp.csc, sp.asin, sp.acos, sp.atan, sp.atan2, sp.sinh, sp.cosh, sp.tanh,
            sp.exp, sp.log, sp.Heaviside, sp.Abs, sp.sign)


def _resolve(tree: sp.Basic, found: dict[str, str], spellings: Spellings) -> sp.Expr:
    count = 0
    unknown: list[str] = []

    def walk(node: sp.Basic) -> sp.Basic:
        nonlocal count
        count += 1
        if count > MAX_NODES:
            raise MathError(f"more than {MAX_NODES} terms")
        if isinstance(node, sp.Symbol):
            if node.name == "pi":
                return sp.pi
            spelling = found.get(node.name)
            if spelling is None:
                raise MathError(f"cannot read {node.name!r}")
            symbol = spellings.get(spelling)
            if symbol is None:
                unknown.append(spelling)
                return node
            return symbol
        if isinstance(node, sp.core.function.AppliedUndef):
            name = type(node).__name__
            args = [walk(a) for a in node.args]
            if name == _ATAN2_NAME and len(args) == 2:
                return sp.atan2(*args, evaluate=False)
            spelling = found.get(name)
            if spelling is not None and len(args) == 1:
                symbol = spellings.get(spelling)
                if symbol is None and spelling == "H":
                    return sp.Heaviside(args[0], 1, evaluate=False)
                if symbol is None:
                    unknown.append(spelling)
                    symbol = sp.Symbol(name)
                return sp.Mul(symbol, args[0], evaluate=False)
            raise MathError(f"cannot read the call {spelling or name}(...) with "
                            f"{len(args)} arguments")
        if node.is_Atom:
            if node in (sp.pi, sp.E) or isinstance(node, sp.Number):
                return node
            raise MathError(f"cannot use {node}")
        if not isinstance(node, _ALLOWED):
            raise MathError(f"cannot check {type(node).__name__} (only arithmetic, powers, "
                            "trigonometric functions, atan2 and the unit step)")
        return node.func(*[walk(a) for a in node.args], evaluate=False)

    out = walk(tree)
    if unknown:
        names = ", ".join(dict.fromkeys(unknown))
        raise MathError(f"unknown symbol {names}: not the robot's; define it (a 'define' "
                        "equation or NAME=EXPR in the marker)")
    return out


# ---------------------------------------------------------------------------------------------
# evaluation


def evaluate(expr: sp.Basic, env: Mapping[sp.Symbol, mpmath.mpf]) -> mpmath.mpf:
    """``expr`` at ``env`` in mpmath's current precision; MathError for a symbol without a
    value, a magnitude beyond 1e100 or a value that is not real."""
    if isinstance(expr, sp.Symbol):
        if expr not in env:
            raise MathError(f"{expr} has no value")
        return env[expr]
    if isinstance(expr, sp.Number) or expr in (sp.pi, sp.E):
        return mpmath.mpf(sp.Float(expr, mpmath.mp.dps + 5))
    args = [evaluate(a, env) for a in expr.args]
    f = expr.func
    try:
        if f is sp.Add:
            value = mpmath.fsum(args)
        elif f is sp.Mul:
            value = mpmath.fprod(args)
        elif f is sp.Pow:
            base, exponent = args
            if abs(exponent) > 1000:
                raise MathError("an exponent beyond 1000")
            value = mpmath.power(base, exponent)
        elif f is sp.atan2:
            value = mpmath.atan2(*args)
        elif f is sp.Heaviside:
            value = mpmath.mpf(1) if args[0] >= 0 else mpmath.mpf(0)
        elif f is sp.sign:
            value = mpmath.sign(args[0])
        elif f is sp.Abs:
            value = abs(args[0])
        else:
            value = _MPMATH[f](*args)
    except ZeroDivisionError:
        raise MathError("a division by zero at the sample point") from None
    if isinstance(value, mpmath.mpc):
        if value.imag != 0:
            raise MathError("a value that is not real at the sample point")
        value = value.real
    if abs(value) > MAX_MAGNITUDE:
        raise MathError("a value beyond 1e100 at the sample point")
    return value


_MPMATH = {sp.sin: mpmath.sin, sp.cos: mpmath.cos, sp.tan: mpmath.tan, sp.cot: mpmath.cot,
           sp.sec: mpmath.sec, sp.csc: mpmath.csc, sp.asin: mpmath.asin, sp.acos: mpmath.acos,
           sp.atan: mpmath.atan, sp.sinh: mpmath.sinh, sp.cosh: mpmath.cosh,
           sp.tanh: mpmath.tanh, sp.exp: mpmath.exp, sp.log: mpmath.log}
