import math

import mpmath
import numpy as np
import sympy as sp

from symkin.derivation.evaluate import evaluate_exprs, numeric_matrix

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
