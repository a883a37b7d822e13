"""The generated NumPy modules: values, broadcasting, parameter batches, dask."""

import numpy as np
import pytest

from symkin.printing.functions import function_specs
from symkin.verify.check import run_check
from symkin.verify.reference import (
    call_args,
    call_numpy,
    draw_samples,
    reference_output,
    relative_error,
)
from tests.conftest import PRESETS, model_of


@pytest.mark.parametrize("name", PRESETS)
def test_every_function_matches_the_30_digit_model_with_random_misalignment(name, numpy_of):
    model, mod = model_of(name), numpy_of(name)
    samples = draw_samples(model, 12, seed=42)
    for spec in function_specs(model):
        fn = getattr(mod, spec.name)
        for s in samples:
            err = relative_error(call_numpy(fn, spec, call_args(spec, s), s.params),
                                 reference_output(model, spec, s))
            assert err <= 1e-12, (spec.name, err)


@pytest.mark.parametrize("name", PRESETS)
def test_identities_of_the_generated_module(name, numpy_of):
    rows = run_check(model_of(name), samples=6, seed=3)
    failed = [r for r in rows if not r.passed]
    assert not failed, failed
    assert any(r.check.startswith("FK(IK") for r in rows)


def test_module_constants(numpy_of):
    mod = numpy_of("mecanum")
    assert mod.PARAM_NAMES == ("r", "L", "W", "delta_front_left", "delta_front_right",
                               "delta_rear_left", "delta_rear_right")
    assert mod.DEFAULT_PARAMS["W"] == 0.225 and mod.DEFAULT_PARAMS["delta_rear_left"] == 0.0
    assert mod.INPUT_NAMES == ("v_front_left", "v_front_right", "v_rear_left", "v_rear_right")
    assert mod.N_INPUTS == 4
    ack = numpy_of("ackermann")
    assert ack.INPUT_NAMES == ("v_rear_left", "v_rear_right", "steer")
    assert ack.STEER_NAMES == ("steer",)


def test_broadcasting_over_leading_batch_dimensions(numpy_of):
    mod = numpy_of("mecanum")
    rng = np.random.default_rng(0)
    twist = rng.normal(size=(2, 5, 3))
    pose = rng.normal(size=(2, 5, 3))
    u = mod.ik_local(twist)
    assert u.shape == (2, 5, 4)
    assert mod.fk_local(u).shape == (2, 5, 3)
    assert np.allclose(mod.fk_local(u), twist, atol=1e-14)
    assert mod.fk_global(pose, u).shape == (2, 5, 3)
    assert mod.ik_global(pose, twist).shape == (2, 5, 4)
    assert mod.dfdq(pose, u).shape == (2, 5, 3, 3)
    assert mod.dfdu(pose, u).shape == (2, 5, 3, 4)
    assert mod.jacobian_ik().shape == (4, 3) and mod.jacobian_fk().shape == (3, 4)
    # each batch element equals the unbatched call
    assert np.allclose(mod.dfdu(pose[1, 2], u[1, 2]), mod.dfdu(pose, u)[1, 2], atol=0)


def test_parameter_batches_and_constant_entries_broadcast(numpy_of):
    mod = numpy_of("diffdrive")
    deltas = np.linspace(-0.1, 0.1, 7)
    Js = mod.jacobian_fk({"delta_left": deltas})
    assert Js.shape == (7, 3, 2)
    # nominal J# has constant entries (1/2, 0): they broadcast instead of collapsing
    nominal = mod.jacobian_fk({"L": np.array([0.3, 0.4, 0.5])})
    assert nominal.shape == (3, 3, 2)
    assert np.allclose(nominal[:, 0, :], 0.5) and np.allclose(nominal[:, 1, :], 0.0)
    assert np.allclose(nominal[:, 2, 1], 1 / np.array([0.3, 0.4, 0.5]))
    # a batch of misalignments against a batch of inputs of the same length
    u = np.tile([1.0, 1.2], (7, 1))
    twist = mod.fk_local(u, {"delta_left": deltas, "delta_right": -deltas})
    for i, d in enumerate(deltas):
        single = mod.fk_local(u[i], {"delta_left": d, "delta_right": -d})
        assert np.allclose(twist[i], single, rtol=1e-15, atol=0)


def test_dfdq_has_structural_zeros_broadcast(numpy_of):
    mod = numpy_of("omni3")
    A = mod.dfdq(np.zeros((4, 3)), np.ones((4, 3)))
    assert A.shape == (4, 3, 3)
    assert np.all(A[..., :, :2] == 0) and np.all(A[..., 2, :] == 0)


def test_bad_arguments_raise_clear_errors(numpy_of):
    mod = numpy_of("mecanum")
    with pytest.raises(ValueError, match=r"twist must have shape \(\.\.\., 3\)"):
        mod.ik_local(np.zeros(4))
    with pytest.raises(KeyError, match="unknown parameter"):
        mod.ik_local(np.zeros(3), {"Lx": 1.0})


@pytest.mark.parametrize("name", PRESETS)
def test_every_function_runs_on_dask_arrays(name, numpy_of):
    da = pytest.importorskip("dask.array")
    model, mod = model_of(name), numpy_of(name)
    samples = draw_samples(model, 8, seed=2)
    for spec in function_specs(model):
        args = [np.stack([s.arrays[a.name] for s in samples]) for a in spec.arguments]
        lazy = [da.from_array(a, chunks=(4, a.shape[1])) for a in args]
        params = {"delta_" + model.robot.wheels[0].name: np.linspace(-0.1, 0.1, 8)}
        lazy_params = {k: da.from_array(v, chunks=4) for k, v in params.items()}
        value = call_numpy(getattr(mod, spec.name), spec, lazy, lazy_params)
        assert isinstance(value, da.Array), spec.name
        expected = call_numpy(getattr(mod, spec.name), spec, args, params)
        assert np.allclose(value.compute(), expected, rtol=1e-13, atol=1e-15), spec.name


def test_dask_arrays_run_unchanged_and_stay_lazy(numpy_of):
    da = pytest.importorskip("dask.array")
    mod = numpy_of("mecanum")
    rng = np.random.default_rng(1)
    twist = rng.normal(size=(1000, 3))
    pose = rng.normal(size=(1000, 3))
    deltas = rng.uniform(-0.1, 0.1, 1000)
    params = {"delta_front_left": da.from_array(deltas, chunks=250)}
    lazy_twist = da.from_array(twist, chunks=(250, 3))
    lazy_pose = da.from_array(pose, chunks=(250, 3))
    u = mod.ik_local(lazy_twist, params)
    assert isinstance(u, da.Array)
    qdot = mod.fk_global(lazy_pose, u, params)
    B = mod.dfdu(lazy_pose, u, params)
    assert isinstance(qdot, da.Array) and isinstance(B, da.Array)
    numpy_params = {"delta_front_left": deltas}
    u_np = mod.ik_local(twist, numpy_params)
    assert np.allclose(u.compute(), u_np, rtol=1e-13, atol=1e-15)
    assert np.allclose(qdot.compute(), mod.fk_global(pose, u_np, numpy_params), atol=1e-14)
    assert np.allclose(B.compute(), mod.dfdu(pose, u_np, numpy_params), atol=1e-14)


def test_angular_wheel_speed_module(numpy_of):
    tangential, angular = numpy_of("omni3"), numpy_of("omni3", "angular")
    twist = np.array([0.3, -0.2, 0.5])
    r = tangential.DEFAULT_PARAMS["r"]
    assert np.allclose(angular.ik_local(twist), tangential.ik_local(twist) / r, rtol=1e-15)
    assert angular.INPUT_UNITS == ("rad/s",) * 3


def test_swerve_strafe_and_standstill_have_defined_steering(numpy_of):
    mod = numpy_of("swerve4")
    with np.errstate(all="raise"):
        strafe = mod.ik_local(np.array([0.0, 1.0, 0.0]))
        still = mod.ik_local(np.zeros(3))
    assert np.allclose(np.abs(strafe[4:]), np.pi / 2) and np.allclose(np.abs(strafe[:4]), 1)
    assert np.all(still == 0)


def test_user_names_like_cse_temporaries_do_not_collide(tmp_path):
    """SymPy's default CSE names x0, x1 collided with user parameters; ours start with '_'."""
    from symkin import derive, load_robot
    from symkin.description import preset_path
    from symkin.files import write_files
    from symkin.targets import numpy as numpy_target
    from symkin.verify.runners import load_module

    text = preset_path("mecanum").read_text()
    text = text.replace("[parameters.L]", "[parameters.x0]").replace("[parameters.W]",
                                                                     "[parameters.x1]")
    for old, new in (('"L"', '"x0"'), ('"W"', '"x1"'), ('"-L"', '"-x0"'), ('"-W"', '"-x1"'),
                     ("(W, L)", "(x1, x0)"), ("(-W, L)", "(-x1, x0)"), ("(W, -L)", "(x1, -x0)"),
                     ("(-W, -L)", "(-x1, -x0)")):
        text = text.replace(f"x = {old}", f"x = {new}").replace(f"y = {old}", f"y = {new}")
        text = text.replace(old if old.startswith("(") else "\0", new)
    text = text.replace('latex = "L"', 'latex = "a"').replace('latex = "W"', 'latex = "b"')
    path = tmp_path / "renamed.toml"
    path.write_text(text.replace('name = "mecanum"', 'name = "renamed"'))
    model = derive(load_robot(path))
    assert {"x0", "x1"} <= {p.name for p in model.robot.parameters}
    (module_path,) = write_files(tmp_path / "out", numpy_target.render(model))
    mod = load_module(module_path)
    u = mod.ik_local(np.array([0.0, 0.0, 1.0]), {"x0": 0.2, "x1": 0.225})
    assert np.allclose(u, [-0.425, 0.425, -0.425, 0.425], atol=1e-15)
    rows = run_check(model, samples=4, seed=0)
    assert all(r.passed for r in rows)


def test_steered_matrix_functions_take_steering_by_keyword(numpy_of):
    mod = numpy_of("ackermann")
    with pytest.raises(TypeError, match="needs steering="):
        mod.jacobian_fk()
    Js = mod.jacobian_fk({"W": 0.5}, steering=[0.2])
    assert Js.shape == (3, 2) and np.isclose(Js[2, 0], np.tan(0.2) / 1.0)
    assert mod.STEER_LIMITS == {"steer": pytest.approx(np.radians(40))}


def test_parameter_lists_are_accepted_as_arrays(numpy_of):
    mod = numpy_of("diffdrive")
    assert mod.jacobian_fk({"L": [0.3, 0.4]}).shape == (2, 3, 2)
