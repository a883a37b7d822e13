"""SymPy's C99 printer, adapted for firmware headers that compile in double or float.

Every literal goes through ``<PREFIX>_LIT(...)`` (which appends ``F`` in float mode), every
math function through a ``<PREFIX>_SIN``-style macro (``sinf`` in float mode), integer powers
become products and irrational constants become literals (no ``M_PI``, not strict C99).
"""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

from symkin.printing.code_printing import CodePrinting

__all__ = ["CCodePrinter", "MATH_FUNCTIONS", "comment_text"]

MATH_FUNCTIONS = ("sin", "cos", "tan", "atan", "atan2", "sqrt", "fabs")


# what would end or nest a /* */ comment, or turn into a trigraph under -std=c99 (??/ is a
# backslash: a line splice at a line's end; -Wtrigraphs warns of any in C++17)
_COMMENT_HAZARD = re.compile(r"/(?=\*)|\*(?=/)|\?(?=\?)")


def comment_text(text: str) -> str:
    """User text (a title, a unit, a description) made safe inside a C ``/* */`` comment and
    readable: a space parts ``/*``, ``*/`` and ``??`` (``/ *``, ``* /``, ``? ?``); line
    breaks become spaces and a backslash at the end (a line splice where the text ends a
    line) is dropped, both of which the loader refuses anyway."""
    text = " ".join(text.splitlines()).rstrip("\\")
    return _COMMENT_HAZARD.sub(lambda m: m.group() + " ", text)


def _literal_digits(value: float) -> str:
    text = format(value, ".17g")
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def _has_irrational_constant(expr: sp.Basic) -> bool:
    """Whether ``expr`` holds pi, E, a root or a function of numbers (what doprint rewrites as
    literals); a cheap test that spares the rewrite for the usual expression."""
    return bool(expr.atoms(sp.NumberSymbol)) or any(
        a.is_number for a in expr.atoms(sp.Pow, sp.Function))


class CCodePrinter(CodePrinting, C99CodePrinter):
    """C99 expressions over the macros of one generated header (``prefix``: e.g. MECANUM)."""

    def __init__(self, prefix: str) -> None:
        functions = {name: f"{prefix}_{name.upper()}" for name in MATH_FUNCTIONS}
        functions["Abs"] = f"{prefix}_FABS"
        super().__init__({"user_functions": functions})
        self.prefix = prefix

    def lit(self, text: str) -> str:
        return f"{self.prefix}_LIT({text})"

    def doprint(self, expr: object, assign_to: object = None) -> str:
        expr = sp.sympify(expr)
        # irrational constants (pi, sqrt(3), ...) as 17-digit literals
        if _has_irrational_constant(expr):
            expr = expr.replace(
                lambda e: e.is_number and not e.is_Rational and (e.is_Pow or e.is_NumberSymbol
                                                                  or e.is_Function or e.is_Mul),
                lambda e: sp.Float(e.evalf(25), 25),
            )
        return super().doprint(expr, assign_to)

    def _print_Float(self, expr: sp.Float) -> str:
        value = float(expr)
        if value < 0:
            return "-" + self.lit(_literal_digits(-value))
        return self.lit(_literal_digits(value))

    def _print_Rational(self, expr: sp.Rational) -> str:
        p, q = int(expr.p), int(expr.q)
        sign = "-" if p < 0 else ""
        return f"{sign}{self.lit(f'{abs(p)}.0')}/{self.lit(f'{q}.0')}"

    def _print_Integer(self, expr: sp.Integer) -> str:
        return self.lit(f"{int(expr)}.0")

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.as_base_exp()
        if exp == sp.Rational(1, 2):
            return f"{self.prefix}_SQRT({self._print(base)})"
        if exp == -sp.Rational(1, 2):
            return f"{self.lit('1.0')}/{self.prefix}_SQRT({self._print(base)})"
        if exp.is_Integer and 0 < abs(exp) <= 4:
            factor = self.parenthesize(base, PRECEDENCE["Mul"], strict=False)
            if abs(exp) == 1:
                return f"{self.lit('1.0')}/{factor}"
            # parenthesised: the product may follow a '/' (a/(x*x), not a/x*x)
            product = "(" + "*".join([factor] * int(abs(exp))) + ")"
            return product if exp > 0 else f"{self.lit('1.0')}/{product}"
        return f"{self.prefix}_POW({self._print(base)}, {self._print(exp)})"

    def _print_Heaviside(self, expr: sp.Heaviside) -> str:
        arg = self._print(expr.args[0])
        return f"(({arg}) >= {self.lit('0.0')} ? {self.lit('1.0')} : {self.lit('0.0')})"
