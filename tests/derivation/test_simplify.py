"""symkin.derivation.simplify's bounds, directly: an entry too large for the display passes is
left as it is (its smaller sibling is tidied)."""

from __future__ import annotations

import sympy as sp

from symkin.derivation.measure import LIMITS, node_count
from symkin.derivation.simplify import tidy


def test_an_entry_above_the_node_limit_is_left_as_it_is():
    xs = sp.symbols("x0:150", real=True)
    ys = sp.symbols("y0:150", real=True)

    def entry(n: int) -> sp.Expr:
        return sp.Add(*[sp.sin(x) * y / 2 + sp.sin(x) * y / 3 for x, y in zip(xs[:n], ys[:n])])

    small, large = entry(3), entry(150)
    assert node_count(small, LIMITS["nodes"]) <= LIMITS["nodes"]
    assert LIMITS["nodes"] < node_count(large, LIMITS["number_nodes"]) <= LIMITS["number_nodes"]
    assert str(tidy(small)) == "5*(y0*sin(x0) + y1*sin(x1) + y2*sin(x2))/6"  # 5/6 out
    assert tidy(large) == large


def test_a_folding_shared_by_quantities_gives_each_what_tidy_staged_gives():
    """``Folding`` (the chain of terms folded once, the values substituted with each distinct
    subexpression once) against ``tidy_staged`` per quantity, on a model whose J#, fk_global,
    df/dq and df/du share their terms; and its substitution against SymPy's ``xreplace`` on an
    expression with repeated subexpressions and a float."""
    from symkin import derive, load_robot
    from symkin.derivation.floats import with_masks
    from symkin.derivation.simplify import Folding, _substituted, tidy_staged

    model = derive(load_robot("mecanum"))
    zero = {d: sp.Integer(0) for d in model.robot.misalignments}
    folding = Folding(zero)
    for name in ("jsharp", "fk_global", "dfdq", "dfdu", "ik_global", "jsharp"):
        for value, inline in ((True, True), (False, True), (False, False)):
            shared = folding.staged(getattr(model, name), value, inline)
            assert shared == tidy_staged(getattr(model, name), zero, value, inline), name

    a, b, c, x = sp.symbols("a b c x", real=True)
    inner = a * sp.cos(x) + sp.Float("0.25", 30) * b
    expr = with_masks(inner**2 + sp.sin(inner) * c - 2 * inner)
    rule = {a: sp.Integer(0), b: c + 1}
    assert _substituted(expr, rule, {})[0] == expr.xreplace(rule)
