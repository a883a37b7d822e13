"""The printer mixin's shortcuts print what SymPy's own printers print."""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from symkin.printing.code_printing import CodePrinting, ordered_terms

x, y, z = sp.symbols("x y z", real=True)
w = sp.Symbol("w")  # complex: re(w) stays


class _C(CodePrinting, C99CodePrinter):
    pass


class _NumPy(CodePrinting, NumPyPrinter):
    pass


EXPRESSIONS = [
    x * sp.sin(y) - 3 * z**2 / (x + y) + sp.Rational(1, 3),
    sp.cos(x - y) * (x + 2 * y + z) - sp.sqrt(x**2 + y**2),
]
WITH_REAL_PARTS = [sp.re(w) + x, sp.re(w * x) ** 2 - sp.im(w)]  # NumPy prints re, C does not


def test_the_mixin_prints_what_sympy_prints():
    for ours, theirs, exprs in ((_C(), C99CodePrinter(), EXPRESSIONS),
                                (_NumPy(), NumPyPrinter(), EXPRESSIONS + WITH_REAL_PARTS)):
        for expr in exprs:
            assert ours.doprint(expr) == theirs.doprint(expr), expr


def test_the_real_part_pass_runs_only_where_re_occurs():
    printer = _NumPy()
    plain = x + sp.sin(y)
    assert printer._handle_UnevaluatedExpr(plain) is plain  # not rebuilt
    # re of a real argument is the argument (SymPy's pass), of a complex one the real part
    assert printer.doprint(sp.re(w) + sp.re(sp.UnevaluatedExpr(x))) == "numpy.real(w) + x"


def test_ordered_terms_is_sympys_order():
    expr = z**3 + x * y - 4 + sp.cos(x)
    assert list(ordered_terms(expr, None)) == expr.as_ordered_terms()
