"""The benchmarks measure what they claim to (no timings here: correctness only).

* the scaling study's n-omniwheel description loads and derives, and its J# inverts J;
* SymForce's reference functions (benchmarks/symforce_reference.py) are symkin's functions:
  the same rows as symkin's J, and the same values as symkin's NumPy module on random inputs
  (SymForce is in the optional ``bench`` group, which ``make test`` installs: skipped on a
  user's machine without it, failing in CI);
* the fitted exponents and the results.md rendering.
"""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest

from benchmarks import run, scaling
from symkin import derive
from tests.conftest import model_of, require_module


def _values(model, rng, deltas: float = 0.1) -> dict:
    """Parameter symbol -> a random value: lengths within +-20 %, misalignments within
    +-``deltas`` rad."""
    values = {}
    for p in model.robot.parameters:
        if p.misalignment_of is not None:
            values[p.symbol] = rng.uniform(-deltas, deltas)
        else:
            values[p.symbol] = float(p.value) * rng.uniform(0.8, 1.2)
    return values


@pytest.mark.parametrize("n", [3, 8, 16])
def test_scaling_description_loads(tmp_path, n):
    robot = scaling.load(n, tmp_path)
    assert len(robot.wheels) == n
    assert len(set(robot.misalignments)) == n  # every wheel its own delta
    assert all(str(w.type).endswith("swedish") and w.gamma == 0 and w.driven
               for w in robot.wheels)
    alphas = sorted(float(w.alpha) % (2 * np.pi) for w in robot.wheels)
    np.testing.assert_allclose(np.diff(alphas), 2 * np.pi / n)  # evenly on the circle


def test_scaling_robot_n5_derives_and_jsharp_inverts_j(tmp_path):
    model = derive(scaling.load(5, tmp_path))
    assert model.J.shape == (5, 3)
    rng = np.random.default_rng(5)
    for _ in range(3):
        values = _values(model, rng)
        J = np.array(model.J.xreplace(values).evalf(30).tolist(), dtype=float)
        Js = np.array(model.jsharp.evaluate(values, 30).tolist(), dtype=float)
        assert Js.shape == (3, 5)
        # J# is a left inverse (J J# is the 5x5 projector onto range(J), not I: redundant)
        np.testing.assert_allclose(Js @ J, np.eye(3), atol=1e-12)
        P = J @ Js
        np.testing.assert_allclose(P @ P, P, atol=1e-12)
        np.testing.assert_allclose(P, P.T, atol=1e-12)


def test_exponent_recovers_known_slopes():
    ns = np.arange(3, 17)
    assert scaling.exponent(ns, 0.01 * ns**2) == pytest.approx(2.0)
    assert scaling.exponent(ns, 5 + 0 * ns) == pytest.approx(0.0, abs=1e-12)
    # a constant offset bends the full-range fit; the upper half sees closer to the truth
    offset = 1.0 + 0.01 * ns**2
    assert scaling.exponent(ns, offset, lower=10) > scaling.exponent(ns, offset)


def test_results_markdown(tmp_path, monkeypatch):
    monkeypatch.setattr(run, "RESULTS", [])
    run.table("first | table", ["name", "value"], [["a", 1], ["b|c", 2.5]])
    run.table("second", ["x"], [["y"]])
    path = run.write_results(tmp_path / "results.md", {"date": "today", "python": "3.11"})
    text = path.read_text()
    assert "- date: today" in text and "- python: 3.11" in text
    assert text.index("## first \\| table") < text.index("## second")
    assert "| name | value |\n|:---|---:|\n| a | 1 |\n| b\\|c | 2.5 |" in text


# ---------------------------------------------------------------------------------------
# SymForce: the "same functions" claim


@pytest.fixture(scope="module")
def reference():
    # the bench group (make test installs it): skipped without it, failing in CI
    require_module("symforce")
    from benchmarks import symforce_reference

    return symforce_reference


def test_symforce_rows_are_symkins_rows(reference):
    """SymForce (SymEngine) receives exactly symkin's J in the symkin row form, and the same
    matrix, written otherwise, in the natural form."""
    import symengine

    model = model_of("mecanum")
    sf = reference._sf()
    L, W = sf.Symbol("L"), sf.Symbol("W")
    deltas = [sf.Symbol(name) for name in reference.PARAMETERS[2:]]
    ours = reference.jacobian(L, W, deltas, "symkin")
    natural = reference.jacobian(L, W, deltas, "natural")
    assert ours.shape == natural.shape == model.J.shape
    rng = np.random.default_rng(0)
    point = {s: rng.uniform(-0.3, 0.3) for s in deltas} | {L: 0.2, W: 0.225}
    for i in range(4):
        for j in range(3):
            assert symengine.sympify(model.J[i, j]) == ours[i, j], (i, j)
            assert float(natural[i, j].subs(point)) == pytest.approx(
                float(ours[i, j].subs(point)), abs=1e-14)


@pytest.fixture(scope="module")
def generated_python(reference, tmp_path_factory):
    """SymForce's generated Python of the eight functions, both row forms."""
    modules = {}
    for rows in reference.ROW_FORMS:
        folder = tmp_path_factory.mktemp(f"symforce-{rows}")
        files = reference.generate(folder, rows, language="python")
        for name, info in files.items():
            spec = importlib.util.spec_from_file_location(f"_sf_{rows}_{name}", info["path"])
            module = importlib.util.module_from_spec(spec)
            sys.modules[spec.name] = module
            spec.loader.exec_module(module)
            modules[rows, name] = getattr(module, name)
    return modules


@pytest.mark.parametrize("rows", ["symkin", "natural"])
@pytest.mark.parametrize("name", ["ik_local", "ik_global", "fk_local", "fk_global",
                                  "jacobian_ik", "jacobian_fk", "dfdq", "dfdu"])
def test_symforce_functions_agree_with_symkin_numpy(reference, generated_python, numpy_of,
                                                    name, rows):
    mod = numpy_of("mecanum")
    model = model_of("mecanum")
    ours = getattr(mod, name)
    theirs = generated_python[rows, name]
    rng = np.random.default_rng(11)
    for _ in range(20):
        params = {p.name: v for p, v in zip(model.robot.parameters,
                                            _values(model, rng, 0.2).values())}
        pose = np.r_[rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi)]
        args = {"twist": rng.uniform(-1, 1, 3), "pose": pose, "pose_dot": rng.uniform(-1, 1, 3),
                "u": rng.uniform(-1, 1, 4)}
        names = {"ik_local": ["twist"], "ik_global": ["pose", "pose_dot"], "fk_local": ["u"],
                 "fk_global": ["pose", "u"], "jacobian_ik": [], "jacobian_fk": [],
                 "dfdq": ["pose", "u"], "dfdu": ["pose", "u"]}[name]
        expected = np.asarray(ours(*(args[a] for a in names), params))
        delta = np.array([params[p] for p in reference.PARAMETERS[2:]])
        got = np.asarray(theirs(*(args[a] for a in names), params["L"], params["W"], delta))
        np.testing.assert_allclose(got.reshape(expected.shape), expected, rtol=1e-11,
                                   atol=1e-12)


def test_latex_stress_robot_is_the_latex_tests_omni40(tmp_path):
    """benchmarks.scaling's 40-wheel robot is the stress robot of tests/targets/test_latex.py:
    the same wheels (placement, orientation, rollers) and parameter values."""
    from symkin import load_robot
    from tests.targets.test_latex import STRESS, _omni

    path = tmp_path / "omni40.toml"
    path.write_text(_omni("omni40", STRESS["omni40"]))
    ours, theirs = scaling.load(scaling.STRESS_N, tmp_path), load_robot(str(path))
    assert len(ours.wheels) == len(theirs.wheels) == 40
    for a, b in zip(ours.wheels, theirs.wheels):
        assert (a.alpha - b.alpha).equals(0) and a.beta == b.beta and a.gamma == b.gamma
        assert str(a.l) == str(b.l) and str(a.radius) == str(b.radius)
    assert {p.name: p.value for p in ours.parameters if p.misalignment_of is None} == {
        p.name: p.value for p in theirs.parameters if p.misalignment_of is None}


def test_clear_caches_empties_the_display_memo_tables():
    """Every timed run starts cold: the masks' and the printers' memo tables are emptied too."""
    import sympy as sp

    from symkin.derivation.floats import with_masks, without_masks
    from symkin.printing.code_printing import ordered_terms

    x = sp.Symbol("x")
    without_masks(with_masks(sp.Float("0.5", 30) * x + 1))
    ordered_terms(x + 1, "lex")
    scaling.clear_caches()
    assert all(f.cache_info().currsize == 0 for f in (with_masks, without_masks, ordered_terms))
