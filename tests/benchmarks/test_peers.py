"""Issue 28's peers measure what they claim to (no timings here: correctness only).

* the hand-written NumPy fk_local and the independent J#(delta) (pinv of the wheel rows) are
  the model's, and the agreement check catches an implementation that is not;
* the C timing program compiles every implementation (symkin, CasADi of the same rows and of
  the same prepared rows, today's header, the hand-written fk_local) and they agree;
* ``--only`` and the targets table's limits.
"""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import c_vs_casadi, persample, run
from tests.conftest import model_of, require_module, require_tool


@pytest.mark.parametrize("robot", ["mecanum", "omni3", "omni4"])
def test_every_numpy_variant_agrees_with_pinv_and_the_30_digit_model(numpy_of, robot):
    model = model_of(robot)
    b = persample.batch(model, numpy_of(robot), 40, seed=3)
    hand = persample.HandFkLocal(persample.swedish_wheels(model), 40)
    for name in persample.FUNCTIONS:
        cases = persample.implementations(b, name, hand)
        assert ("hand-written" in cases) == (name == "fk_local")
        assert persample.check(b, name, cases) <= persample.TOLERANCE


def test_the_check_catches_a_wrong_implementation(numpy_of):
    model = model_of("mecanum")
    b = persample.batch(model, numpy_of("mecanum"), 20)
    cases = persample.implementations(b, "fk_local", None)
    symkin = cases["symkin"]
    cases["symkin"] = lambda: symkin() * (1 + 1e-9)
    with pytest.raises(AssertionError, match="fk_local symkin"):
        persample.check(b, "fk_local", cases)


def test_pinv_is_a_left_inverse_of_the_wheel_rows():
    wheels = persample.swedish_wheels(model_of("mecanum"))
    deltas = np.random.default_rng(0).uniform(-0.1, 0.1, (4, 5))
    J, Js = persample.jacobian(wheels, deltas), persample.jsharp_pinv(wheels, deltas)
    np.testing.assert_allclose(Js @ J, np.broadcast_to(np.eye(3), (5, 3, 3)), atol=1e-12)
    assert persample.swedish_wheels(model_of("diffdrive")) is None


def test_c_programs_compile_and_every_implementation_agrees(monkeypatch):
    require_tool("gcc")
    require_module("casadi")
    monkeypatch.setattr(c_vs_casadi, "SETS", 16)
    monkeypatch.setattr(c_vs_casadi, "CALLS", 32)
    monkeypatch.setattr(c_vs_casadi, "ROUNDS", 1)
    monkeypatch.setattr(c_vs_casadi, "WARM_UP", 0.0)
    # double only (the float program is the same program in float; the table runs both)
    rows = {r["function"]: r for r in c_vs_casadi.compare(model_of("mecanum"), ("double",))}
    assert "euler_step" in rows and "wheel_speeds" in rows
    assert set(rows["fk_local"]["ns"]) == {(impl, "double")
                                           for impl in c_vs_casadi.IMPLEMENTATIONS}
    assert ("hand-written", "double") not in rows["fk_global"]["ns"]
    for r in rows.values():  # compare() asserts the tolerances; the 30-digit check ran
        assert r["checked"] > 0 and r["check"] <= 1e-12  # the 30-digit check ran
        assert max(v for (_, real), v in r["diff"].items() if real == "double") <= 1e-12


def test_only_runs_the_parts_named(monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(run, "SECTIONS", {"a": lambda: calls.append("a"),
                                          "b": lambda: calls.append("b")})
    monkeypatch.setattr(run, "TARGETS", [])
    monkeypatch.setattr(run, "write_results", lambda *args: pytest.fail("written"))
    assert run.main(["--only", "b"]) == 0
    assert calls == ["b"]
    with pytest.raises(SystemExit):
        run.main(["--only", "c"])
    assert "unknown part(s) c" in capsys.readouterr().err


def test_targets_with_lower_and_upper_limits(monkeypatch):
    monkeypatch.setattr(run, "RESULTS", [])
    monkeypatch.setattr(run, "TARGETS", [("fast", "<= 0.5", 1.0, "slow"),
                                         ("many", ">= 2.0", 4.0, "few")])
    run.targets_table()
    (_, _, rows), = run.RESULTS
    assert rows[0][3] == "missed by 2.00x" and rows[0][4] == "slow"
    assert rows[1][3] == "met" and rows[1][4] == ""
