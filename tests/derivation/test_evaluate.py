import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from symkin.derivation.evaluate import FloatProgram, evaluate_exprs, numeric_matrix

x, y = sp.symbols("x y", real=True)


def test_values_agree_with_sympy_evalf_to_40_digits():
    exprs = [sp.cos(x) * sp.atan2(y, x) + sp.sqrt(x**2 + y**2) / 3, sp.tan(x - y) ** 3,
             sp.pi * x - sp.Rational(1, 7), sp.Heaviside(y - x, 1) * sp.sin(y)]
    env = {x: sp.Rational(1, 3), y: sp.Rational(-5, 4)}
    values = evaluate_exprs([(None, e) for e in exprs], env, 40)
    for e, v in zip(exprs, values):
        expected = e.xreplace(env).evalf(50)
        assert abs(sp.Float(v, 50) - expected) < sp.Float("1e-40"), e


def test_steps_define_symbols_for_later_steps_and_shared_nodes_are_evaluated_once():
    t = sp.Symbol("_t", real=True)
    shared = sp.sin(x) ** 2 + sp.cos(x) ** 2
    # 2^40 paths through the tree, 40 distinct nodes: only a DAG walk finishes
    deep = shared
    for _ in range(40):
        deep = sp.Add(sp.Mul(deep, deep, evaluate=False), deep, evaluate=False)
    steps = [(t, shared), (None, t - 1), (None, sp.Gt(sp.log(deep), 0, evaluate=False))]
    out = evaluate_exprs(steps, {x: 0.7}, 30)
    assert abs(out[0] - 1) < mpmath.mpf("1e-50") and abs(out[1]) < mpmath.mpf("1e-50")
    assert out[2] is True


def test_numeric_matrix_is_nan_where_the_model_leaves_the_reals():
    m = sp.Matrix([[sp.sqrt(x), sp.sqrt(y)], [1 / (x - x + y), x]])
    values = numeric_matrix(m, {x: 4, y: -1})
    assert values.shape == (2, 2) and values[0, 0] == 2.0 and values[1, 0] == -1.0
    assert math.isnan(values[0, 1]) and values[1, 1] == 4.0
    assert np.isnan(numeric_matrix(sp.Matrix([[1 / (x - 4)]]), {x: 4})).all()


def test_float_programs_agree_with_the_mpmath_walk():
    """A FloatProgram (float64, a list of operations) against the 30-digit walk: an exact
    Ackermann coupling, powers, every function it knows; NaN where the value is not real or
    not defined; None for a node it does not know."""
    d, a, b = sp.symbols("delta a b", real=True)
    L, W = sp.Rational(7, 3), sp.Float("1.25")
    exprs = [sp.atan(L * sp.tan(d) / (L - W / 2 * sp.tan(d))),
             sp.sqrt(a**2 + b**2) - sp.cos(a) * sp.sin(b) / (1 + sp.exp(-a)),
             sp.atan2(b, a) + sp.log(1 + a**2) - sp.Abs(b) ** sp.Rational(3, 2) + sp.pi]
    rng = np.random.default_rng(3)
    for expr in exprs:
        inputs = sorted(expr.free_symbols, key=str)
        program = FloatProgram.of(expr, inputs)
        assert program is not None
        for point in rng.uniform(-1.2, 1.2, (50, len(inputs))):
            (exact,) = evaluate_exprs([(None, expr)], dict(zip(inputs, point)), 17)
            assert program(tuple(point)) == pytest.approx(float(exact), rel=1e-13, abs=1e-14)
    assert math.isnan(FloatProgram.of(sp.sqrt(a), [a])((-1.0,)))
    assert math.isnan(FloatProgram.of(1 / a, [a])((0.0,)))
    assert FloatProgram.of(sp.Piecewise((a, a > 0), (0, True)), [a]) is None
    assert FloatProgram.of(sp.gamma(a), [a]) is None
    assert FloatProgram.of(a + sp.zoo, [a]) is None
