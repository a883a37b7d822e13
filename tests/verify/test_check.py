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
