import math

import pytest
import sympy as sp

from symkin.derivation.staged import Iterated, Staged, TermNamer


def test_jacobian_through_terms_equals_direct_differentiation():
    x, y, a = sp.symbols("x y a", real=True)
    namer = TermNamer()
    t1 = namer("t1", "t_1", sp.sin(x) * a)
    t2 = namer("t2", "t_2", t1.symbol**2 + y)
    t3 = namer("t3", "t_3", a**2)  # independent of x and y: stays opaque
    staged = Staged.of(sp.Matrix([t2.symbol * t3.symbol, t1.symbol + x * y]), [t1, t2, t3])
    jac = staged.jacobian([x, y], namer)
    direct = staged.expanded().jacobian(sp.Matrix([x, y]))
    assert sp.simplify(jac.expanded() - direct) == sp.zeros(2, 2)
    assert all(not t.symbol.name.startswith("_dt3") for t in jac.terms)


def test_subs_folds_constant_terms_and_evaluate_is_high_precision():
    x = sp.Symbol("x", real=True)
    namer = TermNamer()
    t = namer("t", "t", sp.cos(x))
    staged = Staged.of(sp.Matrix([[t.symbol, 2 * t.symbol]]), [t])
    folded = staged.subs({x: 0})
    assert folded.terms == () and folded.value == sp.ImmutableMatrix([[1, 2]])
    value = staged.evaluate({x: sp.Rational(1, 3)}, digits=40)
    assert abs(value[0] - sp.cos(sp.Rational(1, 3)).evalf(40)) < sp.Float("1e-38")


def test_term_names_start_with_underscore_and_are_unique():
    namer = TermNamer()
    a, b = namer("g", "G", sp.Integer(1)), namer("g", "G", sp.Integer(2))
    assert a.symbol.name == "_g" and b.symbol.name == "_g_2"


def test_a_three_by_three_inverse_with_a_constant_determinant_divides_by_it_directly():
    """A 3 x 3 whose determinant is a number (here 2) is inverted without a Delta term."""
    from symkin.derivation.inverse import inverse

    x = sp.Symbol("x", real=True)
    a = sp.Matrix([[1, x, 0], [0, 1, 0], [0, 0, 2]])
    inv = inverse(Staged.of(a), TermNamer())
    assert not any(t.symbol.name.endswith("det") for t in inv.terms)
    assert sp.simplify(inv.expanded() - a.inv()) == sp.zeros(3, 3)


def test_an_iteration_unrolled_is_the_same_steps_one_after_the_other():
    """Heron's method for sqrt(a), x <- (x + a/x) / 2 five times from x = a: the unrolled
    Staged evaluates to the iterates computed here in floats, which converge to sqrt(2)."""
    namer = TermNamer()
    a = sp.Symbol("a", real=True)
    x = namer.symbol("x")
    half = namer("half", "h", (x + a / x) / 2)
    iterated = Iterated(Staged.of(sp.Matrix([a])), (x,), Staged.of(sp.Matrix([half.symbol]),
                                                                   [half]),
                        5, Staged.of(sp.Matrix([x, x**2])), "Heron's steps")
    unrolled = iterated.unrolled(namer)
    assert [t.symbol.name for t in unrolled.terms] == [f"_half_{k}" for k in range(1, 6)]
    value = 2.0
    for _ in range(5):
        value = (value + 2.0 / value) / 2
    got = [float(v) for v in unrolled.evaluate({a: 2})]
    assert got[0] == pytest.approx(value, rel=1e-15) and abs(value - math.sqrt(2)) < 1e-15
    assert got[1] == pytest.approx(2.0, rel=1e-15)
    assert namer.symbol("x").name == "_x_2"  # a state symbol is reserved like a term's name
