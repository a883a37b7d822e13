import sympy as sp

from symkin.targets.c.printer import CCodePrinter

x, y = sp.symbols("x y", real=True)
P = CCodePrinter("R")


def test_literals_are_wrapped_and_rationals_exact():
    assert P.doprint(x / 2) == "(R_LIT(1.0)/R_LIT(2.0))*x"
    assert P.doprint(2 * x) == "R_LIT(2.0)*x"
    assert P.doprint(sp.Float(-0.25) * x) == "-R_LIT(0.25)*x"


def test_irrational_constants_become_literals_not_macros():
    text = P.doprint(sp.pi * x + sp.sqrt(3))
    assert "M_PI" not in text and "R_LIT(3.1415926535897931)" in text
    assert "R_LIT(1.7320508075688772)" in text


def test_powers_are_products_and_stay_grouped_after_a_division():
    assert P.doprint(x**2) == "(x*x)"
    assert P.doprint(y / x**2) == "y/(x*x)"
    assert P.doprint(1 / x) == "R_LIT(1.0)/x"
    assert P.doprint(sp.sqrt(x)) == "R_SQRT(x)"


def test_math_functions_go_through_macros():
    assert P.doprint(sp.atan2(y, x) + sp.sin(x)) in ("R_ATAN2(y, x) + R_SIN(x)",
                                                     "R_SIN(x) + R_ATAN2(y, x)")
    assert P.doprint(sp.Heaviside(x, 1)) == "((x) >= R_LIT(0.0) ? R_LIT(1.0) : R_LIT(0.0))"
