"""A restricted parser for the value expressions of a robot description.

Grammar (nothing else is accepted; user text never reaches ``eval`` or ``sympify``)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := atom ("^" unary)?               # right-associative, binds tighter than unary minus
    atom    := NUMBER ["deg"] | NAME | FUNC "(" expr ("," expr)* ")" | "(" expr ")"

``NUMBER`` is an integer or decimal literal (``0.2``, ``1e-3``), kept exact as a rational;
``2deg`` means 2 degrees in radians. ``NAME`` is ``pi`` or a declared parameter;
``FUNC`` is one of ``sqrt sin cos tan atan2``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

__all__ = ["ExpressionError", "parse_expression", "FUNCTIONS"]


class ExpressionError(ValueError):
    """A parse error; the message says what is wrong and where (0-based column)."""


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


class _Parser:
    def __init__(self, text: str, names: Mapping[str, sp.Expr]):
        self.text = text
        self.names = names
        self.tokens = _tokenize(text)
        self.i = 0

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

    def parse(self) -> sp.Expr:
        if self.tok.kind == "end":
            raise ExpressionError("empty expression")
        value = self.expr()
        if self.tok.kind != "end":
            raise ExpressionError(f"unexpected {self.tok.text!r} at column {self.tok.pos}")
        return value

    def expr(self) -> sp.Expr:
        value = self.term()
        while self.at("+", "-"):
            if self.take().text == "+":
                value = value + self.term()
            else:
                value = value - self.term()
        return value

    def term(self) -> sp.Expr:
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
        return value

    def unary(self) -> sp.Expr:
        if self.at("-"):
            self.take()
            return -self.unary()
        if self.at("+"):
            self.take()
            return self.unary()
        return self.power()

    def power(self) -> sp.Expr:
        base = self.atom()
        if self.at("^"):
            op = self.take()
            exponent = self.unary()
            # bound exact powers: 10^10^10 would take forever to expand
            if exponent.is_number and abs(exponent) > 64:
                raise ExpressionError(f"exponent at column {op.pos} is too large (at most 64)")
            return base**exponent
        return base

    def atom(self) -> sp.Expr:
        tok = self.tok
        if tok.kind == "number":
            self.take()
            mantissa, _, exponent = tok.text.lower().partition("e")
            if len(mantissa) > 40 or (exponent and abs(int(exponent)) > 300):
                raise ExpressionError(f"number {tok.text!r} at column {tok.pos} is out of range")
            value = sp.Rational(tok.text)
            return value * sp.pi / 180 if tok.degrees else value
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
            self.take()
            value = self.expr()
            self.take(")")
            return value
        found = "end of text" if tok.kind == "end" else repr(tok.text)
        raise ExpressionError(f"expected a number, name or '(' at column {tok.pos}, found {found}")

    def call(self, name: _Token) -> sp.Expr:
        arity, func = FUNCTIONS[name.text]
        self.take("(")
        args = [self.expr()]
        while self.at(","):
            self.take()
            args.append(self.expr())
        self.take(")")
        if len(args) != arity:
            raise ExpressionError(
                f"{name.text}() takes {arity} argument{'s' * (arity > 1)}, got {len(args)}"
            )
        return func(*args)  # type: ignore[operator]


def parse_expression(text: str | int | float, names: Mapping[str, sp.Expr]) -> sp.Expr:
    """Parse a description value into an exact SymPy expression.

    ``text`` may be a TOML number (kept exact: ``0.1`` becomes ``1/10``) or a string in the
    grammar above. ``names`` maps the declared parameter names to their symbols.
    """
    if isinstance(text, bool):
        raise ExpressionError("expected a number or an expression, got a boolean")
    if isinstance(text, int):
        return sp.Integer(text)
    if isinstance(text, float):
        if text != text or text in (float("inf"), float("-inf")):
            raise ExpressionError(f"{text!r} is not a finite number")
        return sp.Rational(repr(text))
    if not isinstance(text, str):
        raise ExpressionError(f"expected a number or an expression, got {type(text).__name__}")
    return _Parser(text, names).parse()
