"""``wheel_angles``: each steered wheel's steering angle from the steering inputs, in every
target (NumPy, C in double and float, direct and ``_prepared``, CasADi), against references
written here: car4's exact Ackermann from its own wheelbase and track, a parallel-steering
kart's input itself, a swerve's inputs; the input's limit as the other functions check it."""

import math
import warnings

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import casadi as casadi_target
from symkin.targets import numpy as numpy_target
from symkin.verify.check import run_check
from tests.conftest import model_of, require_tool
from tests.targets.c_harness import CLibrary

ca = pytest.importorskip("casadi")

# bicycle angles (rad): 0, both signs, up to 90 % of car4's 35 deg limit
STEERING = [0.0, 0.05, 0.3, -0.2, -0.45, 0.55, -0.55]
TOLERANCE = {"double": 1e-14, "float": 2e-6}
SENTINEL = 12345.0


def ackermann(sigma: float, wheelbase: float, track: float) -> list[float]:
    """[left, right] exact-Ackermann angles of the front wheels for the bicycle angle sigma:
    both axles through the turn centre on the rear axle line, at L / tan(sigma) from the
    centre line; the left wheel (y = +T/2) is the inner one of a left turn."""
    if sigma == 0.0:
        return [0.0, 0.0]
    radius = wheelbase / math.tan(sigma)
    return [math.atan(wheelbase / (radius - track / 2)),
            math.atan(wheelbase / (radius + track / 2))]


@pytest.fixture(scope="module")
def modules(tmp_path_factory):
    """name -> (NumPy module, CasADi module, {precision: C library}) of a model."""
    cache = {}

    def get(name, model=None):
        if name not in cache:
            model = model or model_of(name)
            folder = tmp_path_factory.mktemp(f"wheel-angles-{name}")
            (py,) = write_files(folder / "numpy", numpy_target.render(model))
            (cas,) = write_files(folder / "casadi", casadi_target.render(model))
            require_tool("gcc")
            libraries = {p: CLibrary(model, folder / f"c-{p}", p) for p in ("double", "float")}
            cache[name] = (load_module(py), load_module(cas), libraries)
        return cache[name]

    return get


def car4_geometry() -> tuple[float, float, float]:
    """car4's wheelbase W, track T and steering limit, read from the preset."""
    robot = model_of("car4").robot
    (steering,) = robot.steering
    return (float(robot.parameter("W").value), float(robot.parameter("T").value),
            float(steering.limit))


def every_target(name, modules, steering, params=None):
    """{target: angles} of one steering vector, with the C status required to be OK."""
    mod, cas, libraries = modules(name)
    out = {"numpy": mod.wheel_angles(steering, params),
           "numpy prepared": mod.wheel_angles(steering, mod.prepare(params)),
           "casadi": np.array(cas.wheel_angles(steering, cas.params_vector(params))).ravel(),
           "casadi prepared": np.array(cas.wheel_angles_prepared(
               steering, cas.prepare(cas.params_vector(params)))).ravel()}
    for precision, lib in libraries.items():
        for prepared in (False, True):
            status, angles = lib.call("wheel_angles", np.asarray(steering, float),
                                      params=params, prepared=prepared)
            assert status == lib.OK, (precision, prepared, steering)
            out[f"c {precision}" + (" prepared" if prepared else "")] = angles
    return out


def test_car4_wheel_angles_are_exact_ackermann_in_every_target(modules):
    wheelbase, track, _ = car4_geometry()
    assert (wheelbase, track) == (0.6, 0.4)
    for sigma in STEERING:
        expected = ackermann(sigma, wheelbase, track)
        for target, angles in every_target("car4", modules, [sigma]).items():
            tolerance = TOLERANCE["float" if "float" in target else "double"]
            np.testing.assert_allclose(angles, expected, rtol=tolerance, atol=tolerance,
                                       err_msg=f"{target}, sigma = {sigma}")
    # a left turn: the left (inner) wheel steeper than the input, the right one less steep
    left, right = ackermann(0.3, wheelbase, track)
    assert left > 0.3 > right > 0 and math.degrees(left) == pytest.approx(19.03, abs=0.01)


def test_car4_wheel_angles_with_other_parameters_and_batches(modules):
    """Other parameter values (per call and per sample) and leading sample axes: NumPy
    broadcasts, C and CasADi take one sample's parameters."""
    mod, cas, libraries = modules("car4")
    params = {"W": 0.9, "T": 0.55}
    for sigma in (0.4, -0.3):
        expected = ackermann(sigma, 0.9, 0.55)
        for angles in every_target("car4", modules, [sigma], params).values():
            np.testing.assert_allclose(angles, expected, rtol=2e-6, atol=2e-6)
    steering = np.array(STEERING).reshape(7, 1)
    wheelbases = np.linspace(0.5, 0.8, 7)
    got = mod.wheel_angles(steering, {"W": wheelbases})
    expected = [ackermann(s, w, 0.4) for s, w in zip(STEERING, wheelbases)]
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(mod.wheel_angles(steering, mod.prepare({"W": wheelbases})),
                               expected, rtol=1e-14, atol=1e-15)
    batch = np.array(STEERING[1:]).reshape(2, 3, 1)
    assert mod.wheel_angles(batch).shape == (2, 3, 2)
    np.testing.assert_allclose(mod.wheel_angles(batch)[1, 2], mod.wheel_angles(batch[1, 2]),
                               rtol=0, atol=0)
    mapped = np.array(cas.wheel_angles.map(7)(steering.T, cas.params_vector())).T
    np.testing.assert_allclose(mapped, [ackermann(s, 0.6, 0.4) for s in STEERING],
                               rtol=1e-14, atol=1e-15)


def test_a_steering_input_beyond_its_limit_is_flagged_in_every_target(modules):
    """Beyond the input's 35 deg: NumPy and CasADi warn once and return the angles, C returns
    ERR_STEER_LIMIT and writes nothing. Within it nothing is flagged, although the inner
    wheel then turns beyond 35 deg: only the inputs have a declared limit."""
    mod, cas, libraries = modules("car4")
    wheelbase, track, limit = car4_geometry()
    assert limit == pytest.approx(math.radians(35))
    for sigma in (1.01 * limit, -1.01 * limit, 1.2):
        with pytest.warns(mod.SteeringLimitWarning,
                          match=r"^wheel_angles: steering input steer beyond its limit of "
                                r"35\.00 deg in 1 of 1 samples"):
            np.testing.assert_allclose(mod.wheel_angles([sigma]),
                                       ackermann(sigma, wheelbase, track), rtol=1e-14)
        with pytest.warns(cas.SteeringLimitWarning, match=r"^wheel_angles: steering input "
                                                          r"steer = -?\d+\.\d\d deg beyond"):
            cas.wheel_angles([sigma])
        with pytest.warns(cas.SteeringLimitWarning, match=r"^wheel_angles_prepared: "):
            cas.wheel_angles_prepared([sigma], cas.prepare(cas.params_vector()))
        for lib in libraries.values():
            for prepared in (False, True):
                status, out = lib.call("wheel_angles", np.array([sigma]), fill=SENTINEL,
                                       prepared=prepared)
                assert status == lib.ERR_STEER_LIMIT and np.all(out == SENTINEL)
    within = 0.97 * limit
    assert math.degrees(ackermann(within, wheelbase, track)[0]) == pytest.approx(40.96, abs=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mod.wheel_angles([within])
        cas.wheel_angles([within])
        every_target("car4", modules, [-within])


def test_parallel_steering_gives_the_input_itself(modules, tmp_path):
    """The kart of docs/guide/describing.md: both front wheels at the input's angle."""
    from tests.docs.examples import toml_blocks

    path = tmp_path / "kart.toml"
    path.write_text(next(b for b in toml_blocks() if 'name = "kart"' in b))
    model = derive(load_robot(path))
    modules("kart", model)
    for sigma in (0.0, 0.25, -0.4):
        for target, angles in every_target("kart", modules, [sigma]).items():
            assert np.array_equal(angles, [sigma, sigma]) or target.startswith("c float"), target
            np.testing.assert_allclose(angles, [sigma, sigma], rtol=1e-7, atol=0)


def test_independent_steering_gives_the_inputs_and_a_robot_without_steering_has_none(
        numpy_of):
    swerve = numpy_of("swerve4")
    steering = np.array([[0.1, -0.2, 0.3, -1.5], [0.0, 0.5, -0.5, 2.0]])
    assert np.array_equal(swerve.wheel_angles(steering), steering)
    ackermann_bicycle = numpy_of("ackermann")  # one wheel on its own input
    assert ackermann_bicycle.wheel_angles([0.2]).tolist() == [0.2]
    for name in ("diffdrive", "mecanum", "skid4"):
        assert not hasattr(numpy_of(name), "wheel_angles"), name


def test_check_compares_wheel_angles_in_every_target():
    rows = run_check(model_of("car4"), samples=6, seed=3, targets=["numpy", "casadi", "c"])
    found = {(r.check, r.target): r for r in rows if r.check.startswith("wheel_angles")}
    assert set(found) == {(f, t) for f in ("wheel_angles", "wheel_angles_prepared")
                          for t in ("numpy", "casadi", "c")}
    assert all(r.passed and r.error < 1e-15 for r in found.values()), found


@pytest.mark.parametrize("name", ["car4", "swerve4"])
def test_wheel_angles_are_what_the_mujoco_servos_are_set_to(name, numpy_of):
    """The physics engine steers each wheel's hinge to ``mjcf.layout.Steering``'s angle (the
    coupling evaluated numerically, no generated code): the same angles."""
    from symkin.targets.mjcf.layout import Steering

    robot = model_of(name).robot
    values = {k: float(v) for k, v in robot.nominal().items()}
    servo = Steering(robot, values)
    rng = np.random.default_rng(5)
    for steering in rng.uniform(-0.55, 0.55, (6, len(robot.steer_inputs))):
        np.testing.assert_allclose(numpy_of(name).wheel_angles(steering),
                                   servo.angles(steering), rtol=1e-15, atol=1e-16)
