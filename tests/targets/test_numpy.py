"""The generated NumPy modules: values, broadcasting, parameter batches, dask, and what they
say about bad parameters, singular configurations and steering limits."""

import warnings
from fractions import Fraction
from types import MappingProxyType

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
from tests.targets.c_harness import twist_miss


def _closed(value, expected) -> bool:
    """``value`` is the closed form within two units in the last place: the generated code
    evaluates J# u right to left (printing.order), not as the closed form's arithmetic."""
    return np.allclose(value, expected, rtol=4.5e-16, atol=0)


def _recorded(fn, *args, **kwargs):
    """(result, [warning messages]) of one call, with every warning recorded."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = fn(*args, **kwargs)
    return result, caught


def _beyond_steering_limit(model, spec, ref) -> bool:
    """Whether an IK result (the 30-digit reference) has a steering angle beyond its limit."""
    return spec.name.startswith("ik") and any(
        limit is not None and abs(ref[list(model.inputs).index(s)]) > float(limit)
        for s, limit in model.robot.steer_limits.items())


def _missed(mod, spec, args, ref, params) -> bool:
    """Whether the contact IK's result (the 30-digit ``ref``) misses the asked twist by more
    than 1e-6 relative; a miss between the module's tolerance (1e-9) and that would make the
    warning ambiguous."""
    miss = twist_miss(mod, spec, args, ref, params)
    assert not 1e-9 < miss <= 1e-6, (spec.name, miss)
    return miss > 1e-6


@pytest.mark.parametrize("name", PRESETS)
def test_every_function_matches_the_30_digit_model_with_random_misalignment(name, numpy_of):
    """Random twists ask the IK for angles beyond a steering limit too, and a misaligned
    skid-steer's contact IK for twists it cannot achieve: the module returns them, and warns
    exactly for those (where C returns ERR_STEER_LIMIT, ERR_UNACHIEVABLE)."""
    model, mod = model_of(name), numpy_of(name)
    samples = draw_samples(model, 12, seed=42)
    beyond = missed = 0
    for spec in function_specs(model):
        fn = getattr(mod, spec.name)
        for s in samples:
            ref = reference_output(model, spec, s)
            args = call_args(spec, s)
            value, caught = _recorded(call_numpy, fn, spec, args, s.params)
            err = relative_error(value, ref)
            assert err <= 1e-12, (spec.name, err)
            limit = _beyond_steering_limit(model, spec, ref)
            miss = _missed(mod, spec, [np.asarray(a, float) for a in args], ref, s.params)
            expected = [mod.SteeringLimitWarning] * limit + (
                [mod.TwistNotAchievableWarning] if miss else [])
            assert sorted((w.category for w in caught), key=str) == sorted(expected, key=str), (
                spec.name, [str(w.message) for w in caught])
            beyond, missed = beyond + limit, missed + miss
    if name == "ackermann":  # random twists often need more than its 40 deg
        assert beyond >= 5
    if name in ("skid4", "skid6"):  # a misaligned skid-steer crabs: vy is not free
        assert missed >= 5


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
        value, caught = _recorded(call_numpy, getattr(mod, spec.name), spec, lazy, lazy_params)
        assert isinstance(value, da.Array), spec.name
        assert not caught, spec.name  # lazy arrays are not inspected (that would compute)
        with warnings.catch_warnings():  # IK angles beyond a limit: compared all the same
            warnings.simplefilter("ignore", mod.SteeringLimitWarning)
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


def test_prepared_values_replace_params_in_every_function(numpy_of):
    """prepare(params) in place of params: the same values for scalar, per-sample (NumPy) and
    lazy (dask) parameters; the result of another robot's prepare is refused."""
    da = pytest.importorskip("dask.array")
    mod = numpy_of("ackermann")
    model = model_of("ackermann")
    samples = draw_samples(model, 6, seed=9)
    deltas = np.linspace(-0.05, 0.05, 6)
    for params in ({}, {"delta_front": 0.03, "L": 0.4}, {"delta_front": deltas},
                   {"delta_front": da.from_array(deltas, chunks=3)}):
        pp = mod.prepare(params)
        for spec in function_specs(model):
            args = [np.stack([s.arrays[a.name] for s in samples]) for a in spec.arguments]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", mod.SteeringLimitWarning)
                direct = call_numpy(getattr(mod, spec.name), spec, args, params)
                prepared = call_numpy(getattr(mod, spec.name), spec, args, pp)
            assert type(prepared) is type(direct), spec.name  # dask stays lazy
            assert np.allclose(np.asarray(prepared), np.asarray(direct), rtol=1e-14,
                               atol=1e-15), spec.name
    with pytest.raises(TypeError, match="or the result of prepare"):
        mod.fk_local(np.zeros(3), numpy_of("mecanum").prepare())


def test_prepare_warns_of_a_singular_geometry(numpy_of):
    mod = numpy_of("mecanum")
    with pytest.warns(mod.SingularWarning, match="prepare: singular geometry"):
        pp = mod.prepare({"L": 0.2, "W": -0.2})  # L + W = 0: J^T J is singular
    assert not np.all(np.isfinite(np.array(pp, dtype=float)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mod.prepare({"L": 0.2, "W": 0.3})


def test_per_sample_parameters_build_no_matrix_per_sample(numpy_of, monkeypatch):
    """With per-sample misalignments, fk_global multiplies J# and u row by row: no array of
    the functions' making has more dimensions than the batch plus one (no (N, 3, 4))."""
    mod = numpy_of("mecanum")
    n = 50
    rng = np.random.default_rng(4)
    pose, u = rng.normal(size=(n, 3)), rng.normal(size=(n, 4))
    params = {name: rng.uniform(-0.05, 0.05, n) for name in mod.PARAM_NAMES
              if name.startswith("delta")}
    shapes = []

    class Recording:
        def __getattr__(self, name):
            attribute = getattr(np, name)
            if not callable(attribute) or isinstance(attribute, type):
                return attribute

            def recorded(*args, **kwargs):
                value = attribute(*args, **kwargs)
                for v in value if isinstance(value, (list, tuple)) else (value,):
                    shapes.append(np.shape(v))
                return value
            return recorded

    expected = mod.fk_global(pose, u, params)
    monkeypatch.setattr(mod, "np", Recording())
    for values in (params, mod.prepare(params)):
        shapes.clear()
        assert np.allclose(mod.fk_global(pose, u, values), expected, rtol=1e-14, atol=1e-15)
        assert shapes and max(len(s) for s in shapes) <= 2, shapes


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
    from symkin.runtime import load_module
    from symkin.targets import numpy as numpy_target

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


# --- parameters: a mapping of finite real numbers, errors naming the key -------------------

@pytest.mark.parametrize("value, error, message", [
    (None, TypeError, r"params\['L'\]: expected a number or an array of numbers \(m\), got None"),
    ("0.4", TypeError, r"params\['L'\]: expected a number or an array of numbers \(m\), got '0.4'"),
    (0.4j, TypeError, r"params\['L'\]: expected a number or an array of numbers \(m\), got 0\.4j"),
    (True, TypeError, r"params\['L'\]: expected a number .*, got True"),
    ([0.3, None], TypeError, r"params\['L'\]: expected a number .*, got \[0\.3, None\]"),
    ([[0.3], [0.3, 0.4]], TypeError, r"params\['L'\]: expected a number .*, got \[\[0\.3\]"),
    (np.array([0.3, 0.4j]), TypeError, r"params\['L'\]: expected a number .*, got array\("),
    (float("nan"), ValueError, r"params\['L'\]: expected a finite number \(m\), got nan"),
    (-np.inf, ValueError, r"params\['L'\]: expected a finite number \(m\), got -inf"),
    (10**400, ValueError, r"params\['L'\]: expected a finite number \(m\), got 1000"),
    (np.array([0.3, np.inf]), ValueError,
     r"params\['L'\]: expected finite values \(m\), got array\(\[0\.3, inf\]\)"),
])
def test_a_parameter_value_that_is_not_a_finite_real_number_is_refused(value, error, message,
                                                                      numpy_of):
    mod = numpy_of("diffdrive")
    for call in (lambda: mod.fk_local([1.0, 2.0], {"L": value}),
                 lambda: mod.jacobian_ik({"delta_left": 0.0, "L": value})):
        with pytest.raises(error, match=message):
            call()


def test_params_must_be_a_mapping(numpy_of):
    mod = numpy_of("diffdrive")
    with pytest.raises(TypeError, match=r"^params must be a mapping \{name: number or array\} "
                                        r"or the result of prepare\(\), e\.g\. \{'r': 0\.1\}, "
                                        r"got list \[0\.1, 0\.2\]$"):
        mod.fk_local([1.0, 2.0], [0.1, 0.2])
    with pytest.raises(TypeError, match=r"params must be a mapping .* got tuple \(0\.4,\)"):
        mod.jacobian_fk((0.4,))
    with pytest.raises(KeyError, match=r"unknown parameter\(s\) \['width', 3\]; known: \['r', "):
        mod.fk_local([1.0, 2.0], {"L": 0.5, "width": 1.0, 3: 0.0})
    # any mapping will do
    assert _closed(mod.fk_local([1.0, 2.0], MappingProxyType({"L": 0.5})), [1.5, 0.0, 2.0])


@pytest.mark.parametrize("value", [0.5, 1 / 2, np.float32(0.5), np.float64(0.5), np.int64(1) / 2,
                                   Fraction(1, 2), np.array(0.5), [0.5]])
def test_every_kind_of_real_number_is_a_parameter_value(value, numpy_of):
    """u = [1, 2] m/s on a differential drive with L = 0.5 m: vx = 1.5 m/s, omega = 2 rad/s."""
    mod = numpy_of("diffdrive")
    twist = mod.fk_local([1.0, 2.0], {"L": value})
    assert twist.shape == np.shape(value) + (3,)  # a parameter array is a batch dimension
    assert _closed(twist.reshape(3), [1.5, 0.0, 2.0])
    assert _closed(mod.fk_local([1.0, 2.0], {"L": 1}), [1.5, 0.0, 1.0])  # an int


def test_inputs_must_be_real_numbers(numpy_of):
    mod = numpy_of("diffdrive")
    with pytest.raises(TypeError,
                       match=r"^u must be an array of real numbers, got \[None, 1\.0\]$"):
        mod.fk_local([None, 1.0])
    with pytest.raises(TypeError, match=r"^twist must be an array of real numbers, got array\("):
        mod.ik_local(np.array([1.0, 0.0, 1j]))
    with pytest.raises(TypeError, match=r"^pose must be an array of real numbers, got "):
        mod.fk_global([[0.0, 0.0, 0.0], [0.0, 0.0]], [1.0, 1.0])
    # integer arrays and lists are numbers
    assert np.array_equal(mod.fk_local(np.array([1, 2])), mod.fk_local([1.0, 2.0]))


# --- singular configurations: one SingularWarning naming the function ----------------------

def test_singular_parameters_give_one_warning_naming_the_function_and_nan(numpy_of):
    """A differential drive with L = 0 (the wheels on one point) has no defined rotation."""
    mod = numpy_of("diffdrive")
    assert issubclass(mod.SingularWarning, RuntimeWarning)
    twist, caught = _recorded(mod.fk_local, [1.0, 2.0], {"L": 0.0})
    # one warning (not NumPy's divide/invalid RuntimeWarnings), naming the function
    assert [(w.category, str(w.message)) for w in caught] == [
        (mod.SingularWarning, "fk_local: singular configuration, 2 of 3 results are not finite")]
    assert caught[0].filename == __file__  # reported where the user called
    # not finite (NaN or inf: J# u is evaluated as adj(G) (J^T u) / det, printing.order)
    assert not np.isfinite(twist[[0, 2]]).any() and twist[1] == 0.0
    # a batch of track widths: only the L = 0 sample is singular
    L = np.array([0.4, 0.0, 0.5])
    twists, caught = _recorded(mod.fk_local, [1.0, 2.0], {"L": L})
    assert [str(w.message) for w in caught] == [
        "fk_local: singular configuration, 2 of 9 results are not finite"]
    assert _closed(twists[[0, 2]], [[1.5, 0.0, 2.5], [1.5, 0.0, 2.0]])
    assert not np.isfinite(twists[1, [0, 2]]).any()
    J, caught = _recorded(mod.jacobian_fk, {"L": 0})
    assert [str(w.message) for w in caught] == [
        "jacobian_fk: singular configuration, 4 of 6 results are not finite"]
    assert np.array_equal(J[1:], [[0.0, 0.0], [-np.inf, np.inf]])
    pose_dot, caught = _recorded(mod.fk_global, np.zeros((4, 3)), [1.0, 2.0], {"L": 0.0})
    assert [str(w.message) for w in caught] == [  # sin(0) * NaN: y_dot is NaN too
        "fk_global: singular configuration, 12 of 12 results are not finite"]
    assert not np.isfinite(pose_dot).any()
    # the IK of a differential drive does not divide: L = 0 is a valid (if odd) wheel speed
    u, caught = _recorded(mod.ik_local, [1.0, 0.0, 2.0], {"L": 0.0})
    assert not caught and np.array_equal(u, [1.0, 1.0])


def test_the_singular_warning_can_be_an_error(numpy_of):
    mod = numpy_of("diffdrive")
    with warnings.catch_warnings():
        warnings.simplefilter("error", mod.SingularWarning)
        with pytest.raises(mod.SingularWarning, match=r"^dfdu: singular configuration, "):
            mod.dfdu([0.0, 0.0, 0.0], [1.0, 2.0], {"L": 0.0})
        assert _closed(mod.fk_local([1.0, 2.0]), [1.5, 0.0, 2.5])  # regular: no error


def test_non_finite_inputs_give_nan_without_a_warning(numpy_of):
    """NaN in, NaN out (NumPy's convention): only results that finite inputs make non-finite
    are a singular configuration."""
    mod = numpy_of("diffdrive")
    u = np.array([[1.0, 2.0], [np.nan, 1.0], [np.inf, 1.0]])
    twists, caught = _recorded(mod.fk_local, u, {"L": 0.5})
    assert not caught
    assert _closed(twists[0], [1.5, 0.0, 2.0]) and not np.isfinite(twists[1:, [0, 2]]).any()
    assert (twists[:, 1] == 0).all()  # vy: J#'s row of zeros reads no input
    # a singular sample next to a NaN sample: only the singular one counts
    twists, caught = _recorded(mod.fk_local, u, {"L": np.array([0.0, 0.5, 0.5])})
    assert [str(w.message) for w in caught] == [
        "fk_local: singular configuration, 2 of 9 results are not finite"]


def test_the_documentation_names_the_warnings(numpy_of):
    mod, ack, swerve = numpy_of("diffdrive"), numpy_of("ackermann"), numpy_of("swerve4")
    assert "SingularWarning" in mod.__doc__ and "fk_local, fk_global, jacobian_fk" in mod.__doc__
    assert "dask (or other lazy) arrays stay lazy and unchecked" in mod.__doc__
    assert "SingularWarning:" in mod.fk_local.__doc__ and "SingularWarning" not in \
        mod.ik_local.__doc__
    assert "SteeringLimitWarning" not in mod.__doc__  # a differential drive does not steer
    assert "SteeringLimitWarning: a steering angle exceeds" in ack.ik_local.__doc__
    assert "SteeringLimitWarning: a steering input exceeds" in ack.jacobian_ik.__doc__
    assert "SteeringLimitWarning" not in swerve.__doc__ and not hasattr(swerve, "_LIMITED_U")


# --- steering limits: IK angles and steering inputs beyond a wheel's steer_limit -----------

def test_ik_beyond_the_steering_limit_warns_and_returns_the_angle(numpy_of):
    """A turn of radius W / tan(60 deg) needs 60 deg of steering; the Ackermann's limit is 40."""
    mod = numpy_of("ackermann")
    W, L = mod.DEFAULT_PARAMS["W"], mod.DEFAULT_PARAMS["L"]
    assert issubclass(mod.SteeringLimitWarning, UserWarning)
    omega = np.tan(np.radians(60)) / W
    u, caught = _recorded(mod.ik_local, [1.0, 0.0, omega])
    assert [(w.category, str(w.message)) for w in caught] == [(
        mod.SteeringLimitWarning, "ik_local: steering angle steer beyond its limit of 40.00 deg "
        "in 1 of 1 samples (worst 60.00 deg)")]
    assert caught[0].filename == __file__
    assert np.allclose(u, [1 - L / 2 * omega, 1 + L / 2 * omega, np.radians(60)], rtol=1e-14)
    # a batch: 10 deg (fine), -50 deg and 60 deg (beyond), exactly 40 deg (at the limit: fine)
    angles = np.radians([10.0, -50.0, 60.0, 40.0])
    twists = np.stack([np.ones(4), np.zeros(4), np.tan(angles) / W], axis=-1)
    u, caught = _recorded(mod.ik_local, twists)
    assert [str(w.message) for w in caught] == [
        "ik_local: steering angle steer beyond its limit of 40.00 deg in 2 of 4 samples "
        "(worst 60.00 deg)"]
    assert np.allclose(u[:, 2], angles, rtol=1e-14)
    # the world-frame IK: the same twist seen from a pose turned by 1 rad
    theta = 1.0
    qdot = [np.cos(theta), np.sin(theta), np.tan(np.radians(-50)) / W]
    u, caught = _recorded(mod.ik_global, [0.5, -0.2, theta], qdot)
    assert [str(w.message) for w in caught] == [
        "ik_global: steering angle steer beyond its limit of 40.00 deg in 1 of 1 samples "
        "(worst -50.00 deg)"]
    assert np.isclose(u[2], np.radians(-50), rtol=1e-14)
    _, caught = _recorded(mod.ik_local, [1.0, 0.0, np.tan(np.radians(39.9)) / W])
    assert not caught


def test_steering_inputs_beyond_the_limit_warn_in_every_function_that_takes_them(numpy_of):
    mod = numpy_of("ackermann")
    W = mod.DEFAULT_PARAMS["W"]
    u = [1.0, 1.0, np.radians(45)]
    twist, caught = _recorded(mod.fk_local, u)
    assert [(w.category, str(w.message)) for w in caught] == [(
        mod.SteeringLimitWarning, "fk_local: steering input steer beyond its limit of 40.00 deg "
        "in 1 of 1 samples (worst 45.00 deg)")]
    assert np.allclose(twist, [1.0, 0.0, np.tan(np.radians(45)) / W], rtol=1e-14)
    pose = [0.0, 0.0, 0.0]
    calls = {"fk_global": lambda: mod.fk_global(pose, u), "dfdq": lambda: mod.dfdq(pose, u),
             "dfdu": lambda: mod.dfdu(pose, u),
             "jacobian_ik": lambda: mod.jacobian_ik(steering=[np.radians(-45)]),
             "jacobian_fk": lambda: mod.jacobian_fk(steering=[[0.1], [np.radians(-45)]])}
    for name, call in calls.items():
        _, caught = _recorded(call)
        assert [str(w.message) for w in caught] == [
            f"{name}: steering input steer beyond its limit of 40.00 deg in 1 of "
            f"{2 if name == 'jacobian_fk' else 1} samples "
            f"(worst {'-' if name.startswith('jac') else ''}45.00 deg)"], name
    # at the limit, and within it: no warning
    for angle in (np.radians(40), np.radians(-40), 0.3):
        _, caught = _recorded(mod.fk_global, pose, [1.0, 1.0, angle])
        assert not caught
    # the tricycle's limit is 80 deg
    tri = numpy_of("tricycle")
    twist, caught = _recorded(tri.fk_local, [1.0, np.radians(85)])
    assert [str(w.message) for w in caught] == [
        "fk_local: steering input steer_front beyond its limit of 80.00 deg in 1 of 1 samples "
        "(worst 85.00 deg)"]
    assert np.allclose(twist, [np.cos(np.radians(85)), 0.0, np.sin(np.radians(85)) / 0.5],
                       rtol=1e-14, atol=1e-15)


def test_unlimited_steering_never_warns(numpy_of):
    mod = numpy_of("swerve4")
    u = np.r_[np.ones(4), np.radians([170.0, -170.0, 95.0, 0.0])]
    _, caught = _recorded(mod.fk_local, u)
    assert not caught


def test_dask_arrays_are_not_inspected_and_stay_lazy(numpy_of):
    da = pytest.importorskip("dask.array")
    mod, ack = numpy_of("diffdrive"), numpy_of("ackermann")
    u = da.from_array(np.tile([1.0, 2.0], (6, 1)), chunks=(3, 2))
    twist, caught = _recorded(mod.fk_local, u, {"L": da.from_array(np.zeros(6), chunks=3)})
    assert isinstance(twist, da.Array) and not caught
    with warnings.catch_warnings():  # NumPy's own warnings when dask computes 1/0
        warnings.simplefilter("ignore", RuntimeWarning)
        assert not np.isfinite(twist.compute()[:, 2]).any()
    steer = da.from_array(np.tile([1.0, 1.0, np.radians(45)], (4, 1)), chunks=(2, 3))
    twist, caught = _recorded(ack.fk_local, steer)
    assert isinstance(twist, da.Array) and not caught
    with pytest.raises(TypeError, match=r"params\['L'\]: expected an array of real numbers \(m\)"):
        mod.fk_local(u, {"L": da.from_array(np.full(6, 1j), chunks=3)})


@pytest.mark.parametrize("name", ["ackermann", "tricycle", "diffdrive"])
def test_check_is_not_disturbed_by_the_warnings(name):
    """``symkin check`` evaluates the IK beyond steering limits (C refuses those): the NumPy
    runner expects the warnings there and no other check raises one."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rows = run_check(model_of(name), samples=8, seed=5, targets=["numpy"])
    assert rows and all(r.passed for r in rows)
    ours = [w for w in caught if type(w.message).__name__ in ("SingularWarning",
                                                             "SteeringLimitWarning")
            or issubclass(w.category, RuntimeWarning)]
    assert not ours, [str(w.message) for w in ours]
