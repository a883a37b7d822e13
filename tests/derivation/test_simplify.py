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
