r"""Scalars of the math people write: a LaTeX scalar read into an unevaluated SymPy tree over
the document's symbols (placeholders first, then SymPy's LaTeX parser, ANTLR backend, then
the placeholders mapped back through ``Spellings``), and such a tree evaluated in fixed
precision. Nothing is evaluated symbolically while parsing; ``evaluate`` refuses magnitudes
beyond ``MAX_MAGNITUDE`` (1e100)."""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping

import mpmath
import sympy as sp

from symkin.verify.latex_symbols import (
    ATAN2_NAME,
    MAX_DEPTH,
    MAX_MAGNITUDE,
    MAX_NODES,
    MathError,
    Spellings,
    group_functions,
    symbol_placeholders,
)

__all__ = ["parse_scalar", "evaluate"]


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
    text, found = symbol_placeholders(text, spellings)
    # "\tan \theta / (2W)": a function written without braces takes the symbol after it
    text = re.sub(r"(\\(?:sin|cos|tan|cot|sec|csc|arcsin|arccos|arctan|sinh|cosh|tanh|exp|ln|log)"
                  r"(?:\^\{[^{}]*\}|\^[0-9])?)\s+(z_\{[0-9]+\})", r"{\1{\2}}", text)
    text = group_functions(text)
    text, numbers = _number_placeholders(text, len(found))
    return _resolve(_parsed(" ".join(text.split())), {**found, **numbers}, spellings)


# a number as SymPy's grammar reads one (DIGIT+ ('.' DIGIT+)?), not after \frac, whose
# unbraced operands are single digits, nor in a subscript (the placeholders z_{N}, y_{0}),
# after a letter, or inside a number with thousands commas
_NUMBER_TEXT = re.compile(r"(?<![A-Za-z0-9,.])(?<!\\frac)(?<!\\frac )(?<!_\{)(?<!_)"
                          r"[0-9]+(?:\.[0-9]+)?(?![0-9]|,[0-9]{3})")
_NUMBER = "#"  # marks a number placeholder's spelling (no symbol's spelling starts with it)


def _number_placeholders(text: str, start: int) -> tuple[str, dict[str, str]]:
    """Every number of ``text`` as a placeholder ``z_{N}``, N from ``start``; returns (text,
    placeholder -> '#' + the number). The grammar's ``number`` rule reads a number digit by
    digit with full-context prediction: a 30-digit float took SymPy's ANTLR parser about a
    tenth of a second, most of the time of checking a document with many of them."""
    numbers: dict[str, str] = {}

    def placeholder(match: re.Match) -> str:
        name = "z_{%d}" % (start + len(numbers))
        numbers[name] = _NUMBER + match.group(0)
        return f" {name} "

    return _NUMBER_TEXT.sub(placeholder, text), numbers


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
            if spelling.startswith(_NUMBER):  # as the grammar converts it: sympy.Number
                return sp.Number(spelling.removeprefix(_NUMBER))
            symbol = spellings.get(spelling)
            if symbol is None:
                unknown.append(spelling)
                return node
            return symbol
        if isinstance(node, sp.core.function.AppliedUndef):
            name = type(node).__name__
            args = [walk(a) for a in node.args]
            if name == ATAN2_NAME and len(args) == 2:
                return sp.atan2(*args, evaluate=False)
            spelling = found.get(name)
            if spelling is not None and spelling.startswith(_NUMBER) and len(args) == 1:
                # "2 (a + b)": the parser reads a letter before a parenthesis as a call
                return sp.Mul(sp.Number(spelling.removeprefix(_NUMBER)), args[0],
                              evaluate=False)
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
