"""A restricted parser for the value expressions of a robot description.

Grammar (nothing else is accepted; user text never reaches ``eval`` or ``sympify``)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-")* power
    power   := atom ("^" unary)?               # right-associative, binds tighter than unary minus
    atom    := NUMBER ["deg"] | NAME | FUNC "(" expr ("," expr)* ")" | "(" expr ")"

``NUMBER`` is an integer or decimal literal (``0.2``, ``1e-3``), kept exact as a rational;
``2deg`` means 2 degrees in radians. ``NAME`` is ``pi`` or a declared parameter;
``FUNC`` is one of ``sqrt sin cos tan atan2``.

Bounds (so that no text can make the parser, or anything after it, run away): at most
``MAX_LENGTH`` characters and ``MAX_DEPTH`` levels of nesting; exponents are numbers with
magnitude at most ``MAX_EXPONENT``; every number the parser builds (a literal, or a constant
subexpression such as ``10^20 * 10^20``) is zero or has a magnitude within
[1/``MAX_MAGNITUDE``, ``MAX_MAGNITUDE``], and is real and finite. Rational constants with more
than 15 digits, and exact constants whose tree has more than
``symkin.constants.MAX_EXACT_NODES`` nodes (``cos(219deg)`` in radicals), are kept as
30-digit floats: exact fractions of that size print as literals no target can read, and
radicals of that size slow every later step.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from symkin.constants import compact_constant

__all__ = ["ExpressionError", "parse_expression", "FUNCTIONS", "Degrees", "MAX_MAGNITUDE"]

MAX_LENGTH = 1000
MAX_DEPTH = 40
MAX_EXPONENT = 64
MAX_MAGNITUDE = 1e30
_EXACT_DIGITS = 15  # rationals with larger numerators or denominators become floats


class ExpressionError(ValueError):
    """A parse error; the message says what is wrong and where (0-based column)."""


class Degrees(sp.Function):
    """``x deg`` as written, for display only (``parse_expression(..., display=True)``):
    printed ``x^\\circ`` in LaTeX."""

    nargs = 1

    def _latex(self, printer: object) -> str:
        return r"%s^{\circ}" % printer._print(self.args[0])  # type: ignore[attr-defined]


FUNCTIONS: dict[str, tuple[int, object]] = {
    "sqrt": (1, sp.sqrt),
    "sin": (1, sp.sin),
    "cos": (1, sp.cos),
    "tan": (1, sp.tan),
    "atan2": (2, sp.atan2),
}

_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)(?P<deg>deg\b)?"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>[-+*/^(),]))"
)


@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "name", "op", "end"
    text: str
    pos: int
    degrees: bool = False


def _tokenize(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        match = _TOKEN.match(text, pos)
        if match is None or match.end() == pos:
            bad = text[pos:].lstrip()[:1]
            raise ExpressionError(f"unexpected character {bad!r} at column {pos}")
        kind = match.lastgroup if match.lastgroup != "deg" else "number"
        start = match.start(kind)
        tokens.append(_Token(kind, match.group(kind), start, bool(match.group("deg"))))
        pos = match.end()
    tokens.append(_Token("end", "", len(text)))
    return tokens


def _magnitude_problem(value: sp.Expr) -> str | None:
    """What is wrong with a constant ``value`` (None if it is a finite real number within the
    bounds). Exact rationals are compared exactly; anything else is evaluated to 20 digits."""
    if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        return "is undefined or infinite"
    if value.is_Rational:
        p, q = abs(int(value.p)), int(value.q)
        if p == 0:
            return None
        if p > q * int(MAX_MAGNITUDE) or p * int(MAX_MAGNITUDE) < q:
            return f"is out of range (magnitudes {1 / MAX_MAGNITUDE:g} to {MAX_MAGNITUDE:g})"
        return None
    re_part, im_part = value.evalf(20).as_real_imag()
    if not (re_part.is_Number and im_part.is_Number):
        return "cannot be evaluated"
    if im_part != 0:
        return "is not real (e.g. the square root of a negative number)"
    number = abs(float(re_part))
    if not math.isfinite(number) or number > MAX_MAGNITUDE or (
            number != 0 and number < 1 / MAX_MAGNITUDE):
        return f"is out of range (magnitudes {1 / MAX_MAGNITUDE:g} to {MAX_MAGNITUDE:g})"
    return None


def _float_large_rationals(expr: sp.Expr) -> sp.Expr:
    limit = 10**_EXACT_DIGITS
    large = {r: sp.Float(r, 30) for r in expr.atoms(sp.Rational)
             if abs(int(r.p)) > limit or int(r.q) > limit}
    return expr.xreplace(large) if large else expr


class _Parser:
    def __init__(self, text: str, names: Mapping[str, sp.Expr], display: bool):
        if len(text) > MAX_LENGTH:
            raise ExpressionError(f"longer than {MAX_LENGTH} characters")
        self.text = text
        self.names = names
        self.display = display
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    @property
    def tok(self) -> _Token:
        return self.tokens[self.i]

    def take(self, op: str | None = None) -> _Token:
        tok = self.tok
        if op is not None and (tok.kind != "op" or tok.text != op):
            found = "end of text" if tok.kind == "end" else repr(tok.text)
            raise ExpressionError(f"expected {op!r} at column {tok.pos}, found {found}")
        self.i += 1
        return tok

    def at(self, *ops: str) -> bool:
        return self.tok.kind == "op" and self.tok.text in ops

    def bounded(self, value: sp.Expr, pos: int) -> sp.Expr:
        """``value`` if it is not a constant or a constant within bounds, else an error."""
        if not self.display and value.is_number:
            problem = _magnitude_problem(value)
            if problem:
                raise ExpressionError(f"the value at column {pos} {problem}")
            return compact_constant(value)
        return value

    def parse(self) -> sp.Expr:
        if self.tok.kind == "end":
            raise ExpressionError("empty expression")
        value = self.expr()
        if self.tok.kind != "end":
            raise ExpressionError(f"unexpected {self.tok.text!r} at column {self.tok.pos}")
        return value

    def expr(self) -> sp.Expr:
        start = self.tok.pos
        value = self.term()
        while self.at("+", "-"):
            if self.take().text == "+":
                value = self.bounded(value + self.term(), start)
            else:
                value = self.bounded(value - self.term(), start)
        return value

    def term(self) -> sp.Expr:
        start = self.tok.pos
        value = self.unary()
        while self.at("*", "/"):
            op = self.take()
            rhs = self.unary()
            if op.text == "*":
                value = value * rhs
            else:
                if rhs == 0:
                    raise ExpressionError(f"division by zero at column {op.pos}")
                value = value / rhs
            value = self.bounded(value, start)
        return value

    def unary(self) -> sp.Expr:
        negative = False
        while self.at("-", "+"):  # a loop, not recursion: any number of signs is cheap
            negative ^= self.take().text == "-"
        value = self.power()
        return -value if negative else value

    def power(self) -> sp.Expr:
        base = self.atom()
        if not self.at("^"):
            return base
        op = self.take()
        self.enter(op)
        exponent = self.unary()
        self.depth -= 1
        if not exponent.is_number or not exponent.is_real:
            raise ExpressionError(f"the exponent at column {op.pos} must be a number")
        if abs(exponent) > MAX_EXPONENT:
            raise ExpressionError(
                f"exponent at column {op.pos} is too large (at most {MAX_EXPONENT})")
        if base.is_number and not self.display:
            if base == 0:
                if exponent <= 0:
                    raise ExpressionError(f"division by zero at column {op.pos}")
                return sp.Integer(0)
            # estimate the result's size before building it: 10^64^64 must never be computed
            size = float(exponent) * math.log10(abs(complex(base.evalf(20))))
            if abs(size) > math.log10(MAX_MAGNITUDE):
                raise ExpressionError(f"the power at column {op.pos} is out of range "
                                      f"(magnitudes {1 / MAX_MAGNITUDE:g} to "
                                      f"{MAX_MAGNITUDE:g})")
        return self.bounded(base**exponent, op.pos)

    def enter(self, tok: _Token) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExpressionError(f"nested deeper than {MAX_DEPTH} levels at column {tok.pos}")

    def atom(self) -> sp.Expr:
        tok = self.tok
        if tok.kind == "number":
            self.take()
            return self.number(tok)
        if tok.kind == "name":
            self.take()
            if tok.text in FUNCTIONS:
                return self.call(tok)
            if tok.text == "pi":
                return sp.pi
            if tok.text in self.names:
                return self.names[tok.text]
            known = ", ".join(sorted(self.names)) or "none"
            raise ExpressionError(
                f"unknown name {tok.text!r} at column {tok.pos} (declared parameters: {known})"
            )
        if self.at("("):
            self.enter(self.take())
            value = self.expr()
            self.take(")")
            self.depth -= 1
            return value
        found = "end of text" if tok.kind == "end" else repr(tok.text)
        raise ExpressionError(f"expected a number, name or '(' at column {tok.pos}, found {found}")

    def number(self, tok: _Token) -> sp.Expr:
        mantissa, _, exponent = tok.text.lower().partition("e")
        if len(mantissa) > 40 or (exponent and abs(int(exponent)) > 300):
            raise ExpressionError(f"number {tok.text!r} at column {tok.pos} is out of range")
        if self.display:
            value = sp.Integer(tok.text) if tok.text.isdigit() else sp.Float(tok.text)
            return Degrees(value) if tok.degrees else value
        value = self.bounded(sp.Rational(tok.text), tok.pos)
        return value * sp.pi / 180 if tok.degrees else value

    def call(self, name: _Token) -> sp.Expr:
        arity, func = FUNCTIONS[name.text]
        self.enter(self.take("("))
        args = [self.expr()]
        while self.at(","):
            self.take()
            args.append(self.expr())
        self.take(")")
        self.depth -= 1
        if len(args) != arity:
            raise ExpressionError(
                f"{name.text}() takes {arity} argument{'s' * (arity > 1)}, got {len(args)}"
            )
        if name.text == "atan2" and all(a.is_number and a == 0 for a in args):
            raise ExpressionError(f"atan2(0, 0) at column {name.pos} is undefined")
        return self.bounded(func(*args), name.pos)  # type: ignore[operator]


def parse_expression(text: str | int | float, names: Mapping[str, sp.Expr],
                     display: bool = False) -> sp.Expr:
    """Parse a description value into an exact SymPy expression.

    ``text`` may be a TOML number (kept exact: ``0.1`` becomes ``1/10``) or a string in the
    grammar above. ``names`` maps the declared parameter names to their symbols.
    ``display=True`` keeps numbers as written for printing (decimals as Floats with their
    digits, ``2deg`` as ``Degrees(2)``) and skips the bounds (the text was validated before).
    """
    if isinstance(text, bool):
        raise ExpressionError("expected a number or an expression, got a boolean")
    if isinstance(text, int):
        value: sp.Expr = sp.Integer(text)
    elif isinstance(text, float):
        if not math.isfinite(text):
            raise ExpressionError(f"{text!r} is not a finite number")
        if display:
            return sp.Float(repr(text))
        value = sp.Rational(repr(text))
    elif isinstance(text, str):
        value = _Parser(text, names, display).parse()
        if display:
            return value
    else:
        raise ExpressionError(f"expected a number or an expression, got {type(text).__name__}")
    if value.is_number:
        problem = _magnitude_problem(value)
        if problem:
            raise ExpressionError(f"the value {problem}")
    return _float_large_rationals(value)
