"""The generated CasADi modules, used the way CasADi users use them."""

import math
import time

import numpy as np
import pytest

from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import casadi as casadi_target
from symkin.targets.base import flags_ignored
from symkin.verify.check import run_check
from symkin.verify.reference import draw_samples
from tests.conftest import PRESETS, model_of

ca = pytest.importorskip("casadi")


@pytest.fixture(scope="module")
def casadi_of(tmp_path_factory):
    cache = {}

    def get(name):
        if name not in cache:
            folder = tmp_path_factory.mktemp(f"casadi-{name}")
            (path,) = write_files(folder, casadi_target.render(model_of(name)))
            cache[name] = load_module(path)
        return cache[name]

    return get


@pytest.mark.parametrize("name", PRESETS)
def test_every_function_matches_the_30_digit_model(name):
    rows = run_check(model_of(name), samples=8, seed=4, targets=["casadi"])
    assert rows and all(r.passed for r in rows), [r for r in rows if not r.passed]


def test_functions_have_named_inputs_and_outputs_in_numpy_order(casadi_of):
    mod = casadi_of("ackermann")
    f = mod.fk_global
    assert [f.name_in(i) for i in range(f.n_in())] == ["pose", "u", "params"]
    assert f.name_out(0) == "pose_dot"
    j = mod.jacobian_fk
    assert [j.name_in(i) for i in range(j.n_in())] == ["params", "steering"]
    assert mod.euler_step.name_in() == ["pose", "u", "dt", "params"]
    assert mod.jacobian_fk.size_out(0) == (3, 2)


def test_params_vector_defaults_and_rejects_unknown_keys(casadi_of):
    mod = casadi_of("mecanum")
    v = mod.params_vector({"delta_rear_left": 0.01})
    assert v.shape == (7, 1)
    assert float(v[mod.PARAM_NAMES.index("W")]) == 0.225
    assert float(v[mod.PARAM_NAMES.index("delta_rear_left")]) == 0.01
    with pytest.raises(KeyError, match=r"unknown parameter\(s\) \['width'\]; known: \['r', "):
        mod.params_vector({"width": 1.0})


@pytest.mark.parametrize("value, error, message", [
    (None, TypeError, r"^params\['L'\]: expected a number \(m\), got None$"),
    ("0.4", TypeError, r"^params\['L'\]: expected a number \(m\), got '0\.4'$"),
    (0.4j, TypeError, r"^params\['L'\]: expected a number \(m\), got 0\.4j$"),
    (True, TypeError, r"^params\['L'\]: expected a number \(m\), got True$"),
    ([0.4], TypeError, r"^params\['L'\]: expected a number \(m\), got \[0\.4\]$"),
    (np.array([0.4, 0.5]), TypeError, r"^params\['L'\]: expected a number \(m\), got array\("),
    (float("nan"), ValueError, r"^params\['L'\]: expected a finite number \(m\), got nan$"),
    (np.inf, ValueError, r"^params\['L'\]: expected a finite number \(m\), got inf$"),
    (10**400, ValueError, r"^params\['L'\]: expected a finite number \(m\), got 1000"),
])
def test_params_vector_refuses_what_is_not_a_finite_number(value, error, message, casadi_of):
    mod = casadi_of("diffdrive")
    with pytest.raises(error, match=message):
        mod.params_vector({"L": value})
    with pytest.raises(error, match=message):  # a dict given to a function goes the same way
        mod.fk_local([1.0, 2.0], {"L": value})


def test_params_vector_wants_a_mapping_and_takes_any_real_number(casadi_of):
    mod = casadi_of("diffdrive")
    with pytest.raises(TypeError, match=r"^params must be a mapping \{name: number\}, e\.g\. "
                                        r"\{'r': 0\.1\}, got list \[0\.1, 0\.2\]$"):
        mod.params_vector([0.1, 0.2])
    v = mod.params_vector({"r": np.float32(0.25), "L": 1, "delta_left": np.array(0.5),
                           "delta_right": ca.DM(-0.5)})
    assert np.array_equal(np.array(v).ravel(), [0.25, 1.0, 0.5, -0.5])
    # a scalar symbol (an Opti parameter): the vector is symbolic, the rest the defaults
    opti = ca.Opti()
    L = opti.parameter()
    p = mod.params_vector({"L": L})
    assert isinstance(p, ca.MX) and p.shape == (4, 1)
    opti.set_value(L, 0.5)
    assert np.allclose(opti.value(mod.fk_local([1.0, 2.0], p)), [1.5, 0.0, 2.0], rtol=1e-15)


def test_the_parameters_may_be_left_out_and_default(casadi_of):
    """u = [1, 2] m/s on the differential drive (L = 0.4 m): vx = 1.5 m/s, omega = 2.5 rad/s."""
    mod = casadi_of("diffdrive")
    assert isinstance(mod.fk_local, ca.Function)  # for Opti, map and save
    u, pose = [1.0, 2.0], [0.0, 0.0, np.pi / 2]
    explicit = np.array(mod.fk_local(u, mod.params_vector())).ravel()
    # within two units in the last place (J# u evaluated right to left: printing.order)
    assert np.allclose(explicit, [1.5, 0.0, 2.5], rtol=4.5e-16, atol=0)
    for value in (mod.fk_local(u), mod.fk_local(u, None), mod.fk_local(u=u)["twist"],
                  mod.fk_local(u=u, params=None)["twist"], mod.fk_local.call([u])[0]):
        assert np.array_equal(np.array(value).ravel(), explicit)
    # a dict is params_vector(dict)
    assert np.allclose(np.array(mod.fk_local(u, {"L": 0.5})).ravel(), [1.5, 0.0, 2.0],
                       rtol=4.5e-16, atol=0)
    assert np.allclose(np.array(mod.fk_global(pose, u)).ravel(), [0.0, 1.5, 2.5], atol=1e-15)
    assert np.allclose(np.array(mod.euler_step(pose, u, 0.1)).ravel(),
                       [0.0, 0.15, np.pi / 2 + 0.25], atol=1e-15)
    J = np.array(mod.jacobian_fk())  # params alone: f() is f(None)
    assert np.array_equal(J, np.array(mod.jacobian_fk(mod.params_vector())))
    assert np.array_equal(J[2], [-2.5, 2.5])
    # MX functions too, and symbolic calls with the defaults
    mx = mod.functions("MX")
    assert np.array_equal(np.array(mx["fk_local"](u)).ravel(), explicit)
    X, U = ca.SX.sym("X", 3), ca.SX.sym("U", 2)
    step = ca.Function("step", [X, U], [mod.euler_step(X, U, 0.1)])
    assert np.allclose(np.array(step(pose, u)).ravel(), [0.0, 0.15, np.pi / 2 + 0.25],
                       atol=1e-15)


def test_leaving_out_params_where_it_is_ambiguous_says_what_to_write(casadi_of):
    mod, ack = casadi_of("diffdrive"), casadi_of("ackermann")
    with pytest.raises(TypeError, match=r"^jacobian_fk\(params, steering\) takes 2 inputs \(None "
                                        r"only for params\), got 1: pass None as params for the "
                                        r"defaults, e\.g\. jacobian_fk\(None, steering\); "
                                        r"params is params_vector\(\{\.\.\.\}\)"):
        ack.jacobian_fk([0.1])
    with pytest.raises(TypeError, match=r"^fk_local\(u, params\) takes 2 inputs \(None only for "
                                        r"params\), got 0: params may be left out; params is "
                                        r"params_vector\("):
        mod.fk_local()
    with pytest.raises(TypeError, match=r"^fk_global\(pose, u, params\) takes 3 inputs .* got 4"):
        mod.fk_global([0, 0, 0], [1, 2], mod.params_vector(), 1)
    with pytest.raises(TypeError, match=r"^euler_step\(pose, u, dt, params\) takes 4 inputs "
                                        r"\(None only for params\), got 3"):
        mod.euler_step([0, 0, 0], [1, 2], None)  # dt is None
    # steering with the default parameters: tan(0.2) / W for the yaw rate per wheel speed
    expected = np.array(ack.jacobian_fk(ack.params_vector(), [0.2]))
    assert np.array_equal(np.array(ack.jacobian_fk(None, [0.2])), expected)
    assert np.array_equal(np.array(ack.jacobian_fk(steering=0.2)["Jsharp"]), expected)
    assert np.allclose(expected[2], np.tan(0.2) / ack.DEFAULT_PARAMS["W"] / 2, rtol=1e-14)


@pytest.mark.parametrize("name", PRESETS)
def test_defaults_give_the_numbers_of_params_vector_in_every_function(name, casadi_of):
    mod = casadi_of(name)
    s = draw_samples(model_of(name), 1, seed=6)[0]
    p = mod.params_vector()
    for function in mod.functions().values():
        names = function.name_in()
        if "params" not in names:  # a _prepared variant: takes prepare(params) instead
            continue
        args = [s.arrays.get(n, 0.1) for n in names]  # dt = 0.1
        index = names.index("params")
        given = [p if k == index else a for k, a in enumerate(args)]
        left = [None if k == index else a for k, a in enumerate(args)]
        with flags_ignored(mod):  # the sample's twist may need more steering than allowed
            assert np.array_equal(np.array(function(*left)), np.array(function(*given))), \
                function.name()


@pytest.mark.parametrize("name", ["diffdrive", "mecanum", "ackermann", "swerve4"])
def test_casadi_linearisation_equals_dfdq_and_dfdu(name, casadi_of):
    mod = casadi_of(name)
    pose, u, p = ca.SX.sym("pose", 3), ca.SX.sym("u", mod.N_INPUTS), ca.SX.sym("p", mod.N_PARAMS)
    f = mod.fk_global(pose, u, p)
    linear = ca.Function("lin", [pose, u, p], [ca.jacobian(f, pose), ca.jacobian(f, u)])
    worst = 0.0
    for s in draw_samples(model_of(name), 10, seed=8):
        pv = mod.params_vector(s.params)
        A_ad, B_ad = (np.array(m) for m in linear(s.arrays["pose"], s.arrays["u"], pv))
        A = np.array(mod.dfdq(s.arrays["pose"], s.arrays["u"], pv))
        B = np.array(mod.dfdu(s.arrays["pose"], s.arrays["u"], pv))
        worst = max(worst, np.max(np.abs(A - A_ad)) / max(1, np.max(np.abs(A_ad))),
                    np.max(np.abs(B - B_ad)) / max(1, np.max(np.abs(B_ad))))
    assert worst <= 1e-10


def test_map_over_a_batch_agrees_with_numpy(casadi_of, numpy_of):
    mod, np_mod = casadi_of("mecanum"), numpy_of("mecanum")
    rng = np.random.default_rng(3)
    n = 2000
    pose, u = rng.normal(size=(n, 3)), rng.normal(size=(n, 4))
    params = {"delta_front_left": 0.02, "delta_rear_right": -0.01}
    mapped = mod.fk_global.map(n)
    value = np.array(mapped(pose.T, u.T, ca.repmat(mod.params_vector(params), 1, n))).T
    assert np.allclose(value, np_mod.fk_global(pose, u, params), rtol=1e-13, atol=1e-14)


def test_mx_functions_and_saved_files_give_the_same_values(casadi_of, tmp_path):
    mod = casadi_of("swerve4")
    mx = mod.functions("MX")
    s = draw_samples(model_of("swerve4"), 1, seed=1)[0]
    pv = mod.params_vector(s.params)
    sx_value = np.array(mod.dfdu(s.arrays["pose"], s.arrays["u"], pv))
    assert np.allclose(np.array(mx["dfdu"](s.arrays["pose"], s.arrays["u"], pv)), sx_value,
                       rtol=1e-14, atol=1e-15)
    paths = mod.save(tmp_path)
    # the eleven functions (wheel_angles: swerve4 steers; wheel_speeds), prepare, and the
    # eleven _prepared variants
    assert sorted(p.name for p in paths)[0] == "swerve4_dfdq.casadi" and len(paths) == 23
    loaded = ca.Function.load(str(tmp_path / "swerve4_dfdu.casadi"))
    assert np.allclose(np.array(loaded(s.arrays["pose"], s.arrays["u"], pv)), sx_value,
                       rtol=1e-14, atol=1e-15)
    prepare = ca.Function.load(str(tmp_path / "swerve4_prepare.casadi"))
    prepared = ca.Function.load(str(tmp_path / "swerve4_dfdu_prepared.casadi"))
    assert np.allclose(np.array(prepared(s.arrays["pose"], s.arrays["u"], prepare(pv))),
                       sx_value, rtol=1e-14, atol=1e-15)


def test_opti_tracks_the_circle_with_the_differential_drive(casadi_of, capsys):
    """A short-horizon optimal-control problem on the generated model, solved by IPOPT."""
    mod = casadi_of("diffdrive")
    radius, period, dt, steps = 1.0, 10.0, 0.1, 30  # 3 s of the paper's circle
    w = 2 * math.pi / period
    t = np.arange(steps + 1) * dt
    ref = np.stack([radius * np.sin(w * t), radius * (1 - np.cos(w * t))])
    opti = ca.Opti()
    X = opti.variable(3, steps + 1)
    U = opti.variable(mod.N_INPUTS, steps)
    p = mod.params_vector()
    cost = 0
    for k in range(steps):
        opti.subject_to(X[:, k + 1] == mod.euler_step(X[:, k], U[:, k], dt, p))
        cost += ca.sumsqr(X[:2, k + 1] - ref[:, k + 1]) + 1e-6 * ca.sumsqr(U[:, k])
    opti.subject_to(X[:, 0] == ca.DM([0, 0, 0]))
    opti.subject_to(opti.bounded(-2, U, 2))
    opti.minimize(cost)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    start = time.perf_counter()
    solution = opti.solve()
    elapsed = time.perf_counter() - start
    error = np.array(solution.value(X))[:2, 1:] - ref[:, 1:]
    rmse = float(np.sqrt(np.mean(np.sum(error**2, axis=0))))
    with capsys.disabled():
        print(f"\n  Opti/IPOPT circle tracking, diffdrive, {steps} steps of {dt} s: "
              f"RMSE {rmse:.2e} m, solve time {elapsed:.3f} s")
    assert solution.stats()["success"]
    assert rmse < 5e-3
    # the optimal wheel speeds are the circle's: v = R w, omega = w
    speeds = np.array(solution.value(U))[:, 5:-5]
    L = mod.DEFAULT_PARAMS["L"]
    assert np.allclose(speeds.mean(axis=1), [radius * w - L / 2 * w, radius * w + L / 2 * w],
                       atol=0.02)


def test_euler_step_refuses_a_negative_or_non_finite_dt_as_the_c_header_does(casadi_of):
    """A numeric dt < 0 or not finite raises ValueError (C: ERR_TIME_STEP), in euler_step and
    euler_step_prepared, positionally or by name; dt = 0 is the pose as it was; a symbolic dt
    (an MPC's decision variable) builds the expression, the optimiser bounds it."""
    mod = casadi_of("diffdrive")
    pose, u = [0.0, 0.0, np.pi / 2], [1.0, 2.0]
    prepared = mod.prepare(mod.params_vector())
    calls = (lambda dt: mod.euler_step(pose, u, dt),
             lambda dt: mod.euler_step(pose=pose, u=u, dt=dt),
             lambda dt: mod.euler_step_prepared(pose, u, dt, prepared))
    for call in calls:
        for dt in (-1, -1e-30, -math.inf, math.inf, math.nan, ca.DM(-0.5), np.float64(-2.0),
                   np.array([-1.0])):
            with pytest.raises(ValueError, match=r"^dt: expected a finite time step >= 0 \(s\)"):
                call(dt)
        for dt in (0, 0.0, -0.0):
            step = call(dt)
            step = step["pose_next"] if isinstance(step, dict) else step
            assert np.array_equal(np.array(step).ravel(), pose)
    # theta += dt * (v_R - v_L) / L = 0.1 * 1 / 0.4
    assert np.allclose(np.array(calls[2](0.1)).ravel(), [0.0, 0.15, np.pi / 2 + 0.25],
                       atol=1e-15)
    dt = ca.MX.sym("dt")
    symbolic = ca.Function("f", [dt], [mod.euler_step(pose, u, dt)])
    assert np.allclose(np.array(symbolic(0.1)).ravel(), [0.0, 0.15, np.pi / 2 + 0.25],
                       atol=1e-15)


LIMITED = [name for name in PRESETS
           if any(limit is not None for limit in model_of(name).robot.steer_limits.values())]


@pytest.mark.parametrize("name", LIMITED)
def test_steering_beyond_a_limit_warns_as_numpy_does_and_symbols_do_not(name, casadi_of):
    """A numeric call warns (SteeringLimitWarning, once) exactly where the 30-digit IK result
    or a steering input exceeds its limit, where C returns ERR_STEER_LIMIT; in every function,
    its _prepared variant too; a symbolic call (an optimiser's) never does."""
    import warnings

    from symkin.printing.functions import function_specs
    from symkin.verify.reference import call_args, reference_output

    model, mod = model_of(name), casadi_of(name)
    limits = {s.name: float(v) for s, v in model.robot.steer_limits.items() if v is not None}
    beyond = 0
    for s in draw_samples(model, 12, seed=42):
        params = mod.params_vector(s.params)
        prepared = mod.prepare(params)
        for spec in function_specs(model):
            args = dict(zip([a.name for a in spec.arguments], call_args(spec, s)))
            steering = {**dict(zip(mod.INPUT_NAMES, args.get("u", []))),
                        **dict(zip(mod.STEER_NAMES, args.get("steering", [])))}
            ref = reference_output(model, spec, s).ravel()
            if spec.name.startswith("ik"):
                steering.update(zip(mod.INPUT_NAMES, ref))
            expected = any(abs(steering.get(n, 0.0)) > lim for n, lim in limits.items())
            beyond += expected
            # the sample's own angles, then one input pushed 10 % beyond its limit
            cases = [(args, expected)]
            for vector, names in (("u", mod.INPUT_NAMES), ("steering", mod.STEER_NAMES)):
                if vector in args and not spec.name.startswith("ik"):
                    pushed = np.array(args[vector], dtype=float)
                    n = next(iter(limits))
                    pushed[names.index(n)] = -1.1 * limits[n]
                    cases.append(({**args, vector: pushed}, True))
            for given, warns in cases:
                for fn, values in ((getattr(mod, spec.name), params),
                                   (getattr(mod, spec.name + "_prepared"), prepared)):
                    stage = "params" if fn is getattr(mod, spec.name) else "prepared"
                    with warnings.catch_warnings(record=True) as caught:
                        warnings.simplefilter("always")
                        fn(**given, **{stage: values})
                    assert [w.category for w in caught] == [mod.SteeringLimitWarning] * warns, (
                        spec.name, stage, [str(w.message) for w in caught])
    assert beyond >= (5 if name == "ackermann" else 0)  # random twists need > 40 deg there
    u = ca.SX.sym("u", mod.N_INPUTS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mod.fk_local(u)  # symbolic: the optimiser's to bound
