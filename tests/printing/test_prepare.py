"""The parameter stage (symkin.printing.prepare): the binding-time split of every function."""

import numpy as np
import pytest
import sympy as sp

from symkin.printing.prepare import parameter_stage
from symkin.printing.steps import lowered_functions
from symkin.targets.c import operation_counts
from symkin.verify.reference import draw_samples
from tests.conftest import PRESETS, model_of


def _read(fn) -> set[sp.Symbol]:
    """Every symbol the expressions of a lowered function read."""
    symbols: set[sp.Symbol] = set()
    for step in fn.steps:
        for expr in [a.expr for a in step.assignments] + list(step.entries):
            symbols |= expr.free_symbols
        symbols |= set(step.vector)
    return symbols


@pytest.mark.parametrize("name", PRESETS)
def test_prepared_functions_read_only_prepared_values_and_their_arguments(name):
    """No prepared function reads a parameter except as a prepared value of the same name, and
    every prepared value is a function of the parameters alone."""
    model = model_of(name)
    stage = parameter_stage(model)
    fields = {f.symbol for f in stage.fields}
    parameters = set(model.parameters)
    for f in stage.fields:
        assert not f.expr.is_number and f.symbol.name.isidentifier()
        if f.symbol in parameters:  # a parameter read as it is keeps its name
            assert f.expr == f.symbol
    assert stage.prepare.parameters == tuple(p for p in model.parameters
                                             if p in _read(stage.prepare))
    assert _read(stage.prepare) - {a.symbol for s in stage.prepare.steps
                                   for a in s.assignments} <= parameters
    for fn in stage.functions:
        arguments = {c for a in fn.spec.arguments for c in a.components}
        assert set(fn.parameters) <= fields
        local = {a.symbol for s in fn.steps for a in s.assignments}
        local |= {b for s in fn.steps if s.bind for b in s.bind}
        assert _read(fn) <= fields | arguments | local, fn.spec.name
        assert not (_read(fn) & parameters) - fields, fn.spec.name


def test_misaligned_mecanum_fk_local_prepared_is_a_3x4_product():
    """J#(delta) is all parameters: fk_local_prepared is 3 rows of 4 products and 3 sums (21
    operations) instead of the 140 of fk_local (J# u right to left: the trigonometry, the
    Gram matrix, its adjugate and determinant, J^T u); jacobian_fk_prepared copies 12
    values."""
    model = model_of("mecanum")
    direct, prepared = operation_counts(model), operation_counts(model, prepared=True)
    assert prepared["fk_local_prepared"] == 21 and direct["fk_local"] == 140
    assert prepared["jacobian_fk_prepared"] == 0 and prepared["jacobian_ik_prepared"] == 0
    assert prepared["fk_global_prepared"] == 21 + 8  # + cos, sin, 4 products, 2 sums
    assert prepared["prepare"] <= direct["jacobian_fk"] + direct["jacobian_ik"]
    for name, ops in direct.items():
        assert prepared[f"{name}_prepared"] <= ops, name
    names = [f.symbol.name for f in parameter_stage(model).fields]
    assert names[:12] == [f"j_{i}_{j}" for i in range(4) for j in range(3)]
    assert names[12:24] == [f"jsharp_{i}_{j}" for i in range(3) for j in range(4)]


@pytest.mark.parametrize("name", ["mecanum", "swerve4", "car4", "skid4"])
def test_prepared_values_are_the_model_quantities(name, numpy_of):
    """NumPy's prepare against the 30-digit reference of every prepared value, and the
    prepared J# entries (robots without steering) against the model's J#."""
    model, mod = model_of(name), numpy_of(name)
    stage = parameter_stage(model)
    assert mod.Prepared._fields == tuple(f.symbol.name for f in stage.fields)
    for s in draw_samples(model, 4, seed=2):
        values = {sym: s.params[sym.name] for sym in model.parameters}
        pp = mod.prepare(s.params)
        reference = np.array(stage.prepare.spec.reference.evaluate(values), dtype=float)
        assert np.allclose(np.array(pp, dtype=float), reference.ravel(), rtol=1e-13,
                           atol=1e-14)
        if not model.steers:
            jsharp = np.array(model.jsharp.evaluate(values), dtype=float)
            by_name = pp._asdict()
            got = np.array([[by_name[f"jsharp_{i}_{j}"] for j in range(jsharp.shape[1])]
                            for i in range(3)])
            assert np.allclose(got, jsharp, rtol=1e-13, atol=1e-14)


def test_lowered_functions_are_unchanged_by_the_stage():
    """Building the stage leaves the direct functions as they were (it rewrites copies)."""
    model = model_of("omni3")
    before = [fn.ops for fn in lowered_functions(model)]
    parameter_stage(model)
    assert [fn.ops for fn in lowered_functions(model)] == before


@pytest.mark.parametrize("name", PRESETS)
def test_no_prepared_function_costs_more_than_its_direct_form(name):
    model = model_of(name)
    direct, prepared = operation_counts(model), operation_counts(model, prepared=True)
    assert all(prepared[f"{fn}_prepared"] <= ops for fn, ops in direct.items()), prepared


def test_prepared_names_never_take_a_users_name(tmp_path):
    """Parameters named like the stage's own fields (k0, k1) keep their names; the factors
    are renamed around them, and the prepared functions still compute the direct ones."""
    import re

    from symkin import derive, load_robot
    from symkin.files import write_files
    from symkin.runtime import load_module
    from symkin.targets import numpy as numpy_target
    from tests.conftest import ROOT

    text = (ROOT / "symkin" / "description" / "presets" / "ackermann.toml").read_text()
    text = re.sub(r"\bW\b", "k0", re.sub(r"\bL\b", "k1", text))
    (tmp_path / "ackermann.toml").write_text(text)
    model = derive(load_robot(tmp_path / "ackermann.toml"))
    stage = parameter_stage(model)
    names = [f.symbol.name for f in stage.fields]
    assert len(set(names)) == len(names)
    for f in stage.fields:
        if f.symbol.name in ("k0", "k1"):  # the parameter itself, read as it is
            assert f.expr == f.symbol
    assert {"k0_2", "k1_2"} <= set(names) and not any("__" in name for name in names)
    (path,) = write_files(tmp_path / "out", numpy_target.render(model))
    mod = load_module(path)
    twist = np.array([[0.3, 0.1, 0.2], [0.5, -0.2, 0.1]])
    params = {"k0": 0.7, "delta_front": 0.02}
    assert np.allclose(mod.ik_local(twist, mod.prepare(params)), mod.ik_local(twist, params),
                       rtol=1e-15, atol=1e-15)
