"""symkin check's use of the target contract: rows a runner computes itself, the defaults a
runner reports, runners without functions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin.errors import SymkinError
from symkin.targets.base import BrokenRunner, Comparison
from symkin.verify import check
from tests.conftest import model_of


class _Rows:
    name = "rows"
    functions = False

    def __init__(self, comparisons, defaults=None):
        self._comparisons, self._defaults = comparisons, defaults

    def comparisons(self):
        return self._comparisons

    def defaults(self):
        return self._defaults


def test_a_comparison_passes_fails_and_its_problems_are_notices():
    notices: list[str] = []
    runner = _Rows([Comparison("same", np.ones(3), np.ones(3), 1e-12),
                    Comparison("off", np.ones(3) * 1.1, np.ones(3), 1e-12),
                    Comparison("broken", np.ones(3), np.ones(3), 1e-12, ("a wheel is off",))])
    rows = check._comparison_rows([runner, BrokenRunner("c")], notices)
    assert [(r.check, r.target, r.passed) for r in rows] == [
        ("same", "rows", True), ("off", "rows", False), ("broken", "rows", False)]
    assert math.isinf(rows[2].error)
    assert notices == ["rows: a wheel is off"]


def test_a_runner_whose_defaults_are_not_the_descriptions_is_stale():
    model = model_of("diffdrive")
    good = {p.name: float(model.robot.defaults()[p.symbol]) for p in model.robot.parameters}
    check._check_defaults(model, [_Rows([], good), _Rows([]), BrokenRunner("c")], None)
    bad = {**good, model.robot.parameters[0].name: 123.0}
    with pytest.raises(SymkinError, match="the files are stale"):
        check._check_defaults(model, [_Rows([], bad)], None)


def test_check_knows_the_targets_with_a_runner():
    assert tuple(check.CHECK_TARGETS) == ("numpy", "casadi", "c", "mjcf")
    with pytest.raises(SymkinError, match="unknown target 'latex' for check"):
        check.run_check(model_of("diffdrive"), samples=1, targets=["latex"])


def test_the_contact_ik_is_held_to_the_normal_equations_condition():
    """The contact IK solves normal equations ((K^T K)^-1 K^T): its rounding grows with
    kappa(K)^2, not with kappa(J, J#). A robot the fuzz found (C and CasADi 2.2e-11 against
    a tolerance of 2e-11 at kappa = 16) passes, each IK row held to 1e-12 kappa(K)^2 with
    kappa(K) from NumPy's SVD of the FK's columns, the other rows to 1e-12 kappa."""
    import warnings

    from symkin import derive, load_robot
    from symkin.runtime import numpy_module
    from symkin.verify.reference import draw_samples
    from tests.conftest import ROOT

    model = derive(load_robot(ROOT / "tests" / "corpus" / "good" /
                              "contact_swedish_and_fixed.toml"))
    rows = check.run_check(model, samples=3, seed=1, targets=["numpy", "casadi", "c"])
    assert all(r.passed for r in rows), [r for r in rows if not r.passed]
    mod = numpy_module(model)
    kappa_k, kappa = 0.0, 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for s in draw_samples(model, 3, seed=1):
            K = np.stack([mod.fk_local(e, s.params) for e in np.eye(2)], axis=1)
            singular = np.linalg.svd(K, compute_uv=False)
            J, Js = mod.jacobian_ik(params=s.params), mod.jacobian_fk(params=s.params)
            kappa_k = max(kappa_k, (singular[0] / singular[1]) ** 2)
            kappa = max(kappa, np.linalg.norm(J, 2) * np.linalg.norm(Js, 2))
    ik = [r for r in rows if r.check in ("ik_local", "ik_global_prepared")]
    assert ik and all(r.tolerance <= 1e-12 * kappa_k * (1 + 1e-9) for r in ik)
    assert max(r.tolerance for r in ik) == pytest.approx(1e-12 * kappa_k, rel=1e-6)
    fk = [r for r in rows if r.check == "fk_local"]
    assert max(r.tolerance for r in fk) == pytest.approx(1e-12 * kappa, rel=1e-6)
