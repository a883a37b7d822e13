"""``wheel_speeds``: each driven wheel's tangential speed from its angular rate, in every
target (NumPy, C in double and float, direct and ``_prepared``, CasADi), against the radius
times the rate computed here: a calibrated description's ``radius_<wheel>`` (what a
calibration measured), the nominal radius otherwise; and through ``fk_local`` the odometry
of the calibrated robot (a differential drive's closed form, written here)."""

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import casadi as casadi_target
from symkin.targets import numpy as numpy_target
from symkin.verify.check import run_check
from tests.conftest import calibrated_diffdrive, require_tool
from tests.targets.c_harness import CLibrary

RATES = [[3.0, -2.5], [0.0, 12.0], [-7.25, -7.25]]  # rad/s, [left, right]
TOLERANCE = {"double": 1e-15, "float": 1e-6}


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """The calibrated diffdrive (radius_left 0.1008, radius_right 0.0995, L 0.405): its
    model, NumPy and CasADi modules and C libraries."""
    folder = tmp_path_factory.mktemp("wheel-speeds")
    model = derive(load_robot(str(calibrated_diffdrive(folder))))
    (py,) = write_files(folder / "numpy", numpy_target.render(model))
    (cas,) = write_files(folder / "casadi", casadi_target.render(model))
    require_tool("gcc")
    libraries = {p: CLibrary(model, folder / f"c-{p}", p) for p in ("double", "float")}
    return model, load_module(py), load_module(cas), libraries


def every_target(calibrated, rates, params=None) -> dict[str, np.ndarray]:
    _, mod, cas, libraries = calibrated
    out = {"numpy": mod.wheel_speeds(rates, params),
           "numpy prepared": mod.wheel_speeds(rates, mod.prepare(params)),
           "casadi": np.array(cas.wheel_speeds(rates, cas.params_vector(params))).ravel(),
           "casadi prepared": np.array(cas.wheel_speeds_prepared(
               rates, cas.prepare(cas.params_vector(params)))).ravel()}
    for precision, lib in libraries.items():
        for prepared in (False, True):
            status, speeds = lib.call("wheel_speeds", np.asarray(rates, float), params=params,
                                      prepared=prepared)
            assert status == lib.OK, (precision, prepared, rates)
            out[f"c {precision}" + (" prepared" if prepared else "")] = speeds
    return out


def test_a_calibrated_description_turns_rates_with_its_calibrated_radii(calibrated):
    for rates in RATES:
        expected = [0.1008 * rates[0], 0.0995 * rates[1]]
        for target, speeds in every_target(calibrated, rates).items():
            tolerance = TOLERANCE["float" if "float" in target else "double"]
            np.testing.assert_allclose(speeds, expected, rtol=tolerance, atol=tolerance,
                                       err_msg=target)


def test_other_radii_per_call_and_per_sample(calibrated):
    _, mod, _, _ = calibrated
    for speeds in every_target(calibrated, [2.0, 4.0], {"radius_left": 0.2}).values():
        np.testing.assert_allclose(speeds, [0.4, 4.0 * 0.0995], rtol=1e-6)
    radii = np.array([0.09, 0.1, 0.11])
    got = mod.wheel_speeds(np.array(RATES), {"radius_right": radii})
    np.testing.assert_allclose(got[:, 1], np.array(RATES)[:, 1] * radii, rtol=1e-15)


def test_the_calibrated_odometry_is_fk_local_of_wheel_speeds(calibrated):
    """fk_local(wheel_speeds(rates)) is the calibrated differential drive's twist (its
    misalignment set to 0 here): v = (r_r w_r + r_l w_l) / 2, omega = (r_r w_r - r_l w_l) /
    L, with the calibrated radii and track."""
    _, mod, _, _ = calibrated
    params = {"delta_left": 0.0}
    for wl, wr in RATES:
        vl, vr = 0.1008 * wl, 0.0995 * wr
        twist = mod.fk_local(mod.wheel_speeds([wl, wr], params), params)
        np.testing.assert_allclose(twist, [(vl + vr) / 2, 0.0, (vr - vl) / 0.405],
                                   rtol=1e-12, atol=1e-14)


def test_an_uncalibrated_robot_uses_its_radius_parameter(tmp_path):
    model = derive(load_robot("mecanum"))
    (py,) = write_files(tmp_path, numpy_target.render(model))
    mod = load_module(py)
    r = mod.DEFAULT_PARAMS["r"]
    np.testing.assert_allclose(mod.wheel_speeds([1.0, 2.0, 3.0, 4.0]), r * np.arange(1, 5),
                               rtol=1e-15)


def test_check_compares_wheel_speeds_in_every_target(calibrated):
    model, *_ = calibrated
    rows = run_check(model, samples=6, seed=3, targets=["numpy", "casadi", "c"])
    found = {(r.check, r.target): r for r in rows if r.check.startswith("wheel_speeds")}
    assert set(found) == {(f, t) for f in ("wheel_speeds", "wheel_speeds_prepared")
                          for t in ("numpy", "casadi", "c")}
    assert all(r.passed and r.error < 1e-15 for r in found.values()), found
