"""Reading one field of a description: plain text, a LaTeX fragment, an identifier, an
expression over the parameters (finite and real at their nominal values); every problem one
``SymkinError`` line ``<file>: <field>: <what is wrong>``. ``WheelFields`` is a wheel's table
as its kind (``symkin.wheels``) reads it."""

from __future__ import annotations

import re
from enum import Enum
from typing import Any, TypeVar

import sympy as sp

from symkin.description.domain import numeric
from symkin.description.expressions import ExpressionError, parse_expression
from symkin.description.names import check_identifier
from symkin.description.schema import TYPESETTABLE
from symkin.errors import SymkinError

E = TypeVar("E", bound=Enum)

__all__ = ["Context", "WheelFields", "latex_name"]

# one line of text every target can carry: what pdflatex typesets (printable ASCII, Latin-1,
# a few typographic marks) without the characters that end a string or a comment in generated
# code (backslash, double quote, backtick); no control, bidi or other characters
_PLAIN = TYPESETTABLE - set('\\"`')


class Context:
    """Error reporting with the file and field path; ``nominal`` holds the values of the
    parameters declared so far (every expression must be a finite real number at them)."""

    def __init__(self, source: str):
        self.source = source
        self.nominal: dict[sp.Symbol, sp.Expr] = {}

    def fail(self, where: str, message: str) -> SymkinError:
        return SymkinError(f"{self.source}: {where}: {message}")

    def table(self, value: Any, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a table, got {type(value).__name__}")
        return value

    def keys(self, table: dict[str, Any], allowed: set[str], where: str) -> None:
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise self.fail(
                f"{where}.{unknown[0]}" if where else unknown[0],
                f"unknown field (allowed: {', '.join(sorted(allowed))})",
            )

    def choice(self, text: str, kind: type[E], field: str, what: str) -> E:
        """``text`` as a member of the enum ``kind`` (by value), or one line naming ``field``:
        "unknown <what> 'text' (allowed: ...)"."""
        try:
            return kind(text)
        except ValueError:
            allowed = ", ".join(member.value for member in kind)
            raise self.fail(field, f"unknown {what} {text!r} (allowed: {allowed})") from None

    def text(self, table: dict[str, Any], key: str, where: str, default: str | None = None
             ) -> str:
        """A string field of plain text (it reaches comments and docstrings of generated code
        and the LaTeX document): one line of printable characters, no backslash, double quote
        or backtick, no control or bidi characters, nothing pdflatex cannot typeset. What
        would end or nest a comment of one language (``*/``, ``--``) is that target's to
        escape (``targets.c.printer.comment_text``, the MJCF and Markdown comments)."""
        if key not in table:
            if default is None:
                raise self.fail(f"{where}.{key}", "missing (required)")
            return default
        value = table[key]
        if not isinstance(value, str):
            raise self.fail(f"{where}.{key}", f"expected a string, got {type(value).__name__}")
        if len(value) > 300:
            raise self.fail(f"{where}.{key}", "longer than 300 characters")
        bad = next((c for c in value if c not in _PLAIN), None)
        if bad is not None:
            raise self.fail(f"{where}.{key}", f"character {bad!r} (U+{ord(bad):04X}) is not "
                            "allowed: must be one line of plain text (letters, digits, Latin-1 "
                            "letters, punctuation except backslash, double quote and backtick)")
        return value

    def latex(self, table: dict[str, Any], key: str, where: str, default: str) -> str:
        """A LaTeX math fragment (a symbol or subscript): letters, digits, braces, '_', '^',
        and commands from a short list (Greek letters, accents, math fonts)."""
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, str):
            raise self.fail(f"{where}.{key}", f"expected a string, got {type(value).__name__}")
        problem = _latex_problem(value)
        if problem:
            raise self.fail(f"{where}.{key}", problem)
        return value

    def identifier(self, table: dict[str, Any], key: str, where: str) -> str:
        name = self.text(table, key, where)
        problem = check_identifier(name)
        if problem:
            raise self.fail(f"{where}.{key}", problem)
        return name

    def expression(self, value: Any, where: str, names: dict[str, sp.Expr]) -> sp.Expr:
        """Parse a value (over ``names``); it must be a finite real number at the nominal
        values of the parameters it uses."""
        try:
            expr = parse_expression(value, names)
        except ExpressionError as exc:
            shown = f" in {value!r}" if isinstance(value, str) else ""
            raise self.fail(where, f"{exc}{shown}") from None
        at_nominal = numeric(expr, self.nominal)
        if isinstance(at_nominal, str):
            shown = f"{value!r}" if isinstance(value, str) else "the value"
            raise self.fail(where, f"{shown} {at_nominal} at the nominal parameter values")
        return expr


_LATEX_COMMANDS = frozenset(
    "alpha beta gamma delta epsilon varepsilon zeta eta theta vartheta iota kappa lambda mu nu "
    "xi pi varpi rho varrho sigma varsigma tau upsilon phi varphi chi psi omega Gamma Delta "
    "Theta Lambda Xi Pi Sigma Upsilon Phi Psi Omega ell prime mathrm mathit mathbf mathsf "
    "mathcal mathtt dot ddot hat bar tilde vec check breve acute grave perp parallel _ , ;"
    .split()
)


def _latex_problem(text: str) -> str | None:
    """What makes ``text`` unsafe or invalid as a LaTeX math fragment (None if fine)."""
    if len(text) > 80:
        return "longer than 80 characters"
    if not re.fullmatch(r"[A-Za-z0-9 _^{}\\,;.'+\-()\[\]|/*=<>]*", text):
        return ("only letters, digits, spaces, braces, '_', '^', '\\' commands and "
                "punctuation are allowed in LaTeX")
    for command in re.findall(r"\\([A-Za-z]+|.)", text):
        if command not in _LATEX_COMMANDS:
            return (f"the LaTeX command '\\{command}' is not allowed (Greek letters, accents "
                    "such as \\dot and \\hat, and \\mathrm-style fonts are)")
    depth = 0
    for c in text:
        depth += {"{": 1, "}": -1}.get(c, 0)
        if depth < 0:
            return "unbalanced braces"
    return "unbalanced braces" if depth else None


class WheelFields:
    """One ``[[wheels]]`` table as its kind reads it (``symkin.wheels.WheelTable``), with
    the names the description has declared so far."""

    def __init__(self, ctx: Context, table: dict[str, Any], where: str, name: str,
                 names: dict[str, sp.Expr], taken: set[str], inputs: dict[str, sp.Symbol]):
        self.ctx, self.table, self.where, self.name = ctx, table, where, name
        self.names, self.taken, self._inputs = names, taken, inputs

    def has(self, key: str) -> bool:
        return key in self.table

    def fail(self, key: str, message: str) -> SymkinError:
        return self.ctx.fail(f"{self.where}.{key}" if key else self.where, message)

    def expression(self, key: str) -> sp.Expr:
        if key not in self.table:
            raise self.fail(key, "missing (required)")
        return self.ctx.expression(self.table[key], f"{self.where}.{key}", self.names)

    def number(self, key: str) -> sp.Expr:
        return self.ctx.expression(self.table[key], f"{self.where}.{key}", {})

    def steering_expression(self, key: str) -> sp.Expr:
        return self.ctx.expression(self.table[key], f"{self.where}.{key}",
                                   {**self.names, **self._inputs})

    def inputs(self) -> tuple[sp.Symbol, ...]:
        return tuple(self._inputs.values())

    def new_name(self, key: str, default: str) -> str:
        name = self.table.get(key, default)
        problem = check_identifier(name)
        if problem:
            raise self.fail(key, problem)
        if name in self.taken:
            raise self.fail(key, f"{name!r} is already used")
        self.taken.add(name)
        return name


def latex_name(name: str) -> str:
    """LaTeX for a parameter without an explicit symbol: the name itself if it is one letter
    (optionally with a digit subscript), else upright text."""
    if re.fullmatch(r"[A-Za-z]", name):
        return name
    if re.fullmatch(r"[A-Za-z][0-9]+", name):
        return f"{name[0]}_{{{name[1:]}}}"
    return r"\mathrm{%s}" % name.replace("_", r"\_")
