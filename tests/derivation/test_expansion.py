"""derivation.expansion: the distribution that stands in for ``sp.expand`` gives SymPy's own
result, on every expansion the LaTeX displays of the presets and the stress robots make, and
on the leaves where it must defer to ``sp.expand``."""

import sympy as sp

from symkin import derive, load_robot
from symkin.derivation import expansion, simplify
from symkin.derivation.expansion import _distributed
from symkin.derivation.floats import with_masks
from symkin.targets.latex.document import _equations
from tests.conftest import PRESETS
from tests.targets.test_latex import STRESS, _omni


def test_expansion_equals_sympys_on_every_display_entry(tmp_path, monkeypatch):
    """Every display of every preset and stress robot rendered with each expansion checked
    against ``sp.expand`` (structurally: the same tree, not only the same value), the tidy
    caches cleared first so that every entry is expanded here."""
    seen = {"distributed": 0, "deferred": 0}

    def checked(expr):
        fast = expansion.expand(expr)
        assert fast == sp.expand(expr), expr
        seen["distributed" if _distributed(expr) is not None else "deferred"] += 1
        return fast

    monkeypatch.setattr(simplify, "expand", checked)
    specs = list(PRESETS)
    for name, angles in STRESS.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(_omni(name, angles))
        specs.append(str(path))
    simplify._tidy.cache_clear()
    for spec in specs:
        _equations(derive(load_robot(spec)))
    simplify._tidy.cache_clear()  # the results were made under the check: not kept
    assert seen["distributed"] > 200 and seen["deferred"] > 0, seen


def test_leaves_sympy_would_change_are_deferred():
    """Powers of sums, sums in a denominator or inside a function, floats and logarithms go
    to ``sp.expand``; symbols, masked floats, exact numbers, radicals and sin/cos/tan of a
    symbol are distributed, with SymPy's result."""
    x, y, t = sp.symbols("x y theta", real=True)
    deferred = [(x + y) ** 2 * t, x / (x + y) * (x + t), sp.sin(x + y) * (x + t),
                sp.Float("0.1", 30) * (x + y), sp.log(x * y) * (x + 1)]
    for expr in deferred:
        assert _distributed(expr) is None, expr
        assert expansion.expand(expr) == sp.expand(expr), expr
    distributed = [
        -(with_masks(sp.Float("0.25", 30)) * x + sp.sqrt(5) / 4 * y) * sp.sin(t)
        + (x - y) * sp.cos(t) ** 2 * (sp.sqrt(5) * x + sp.pi),
        sp.sqrt(2) * (x + sp.sqrt(10) * y) * (sp.sqrt(5) * x - y) / 3,
        x**-2 * (x + sp.tan(t)) * (x**2 - sp.Rational(1, 7)),
    ]
    for expr in distributed:
        assert _distributed(expr) is not None, expr
        assert expansion.expand(expr) == sp.expand(expr), expr
