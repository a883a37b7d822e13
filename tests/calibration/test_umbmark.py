"""UMBmark (Borenstein & Feng 1996): the formulas' signs checked on a kinematic simulation with
known diameter and wheelbase errors, then the correction measured in MuJoCo on a differential
drive with per-wheel radius errors, a wider track and misaligned wheels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.calibration.log import Log, PoseStream, WheelStream
from symkin.calibration.plan import umbmark_square
from symkin.calibration.umbmark import (
    return_error,
    umbmark_correction,
    umbmark_refine,
    umbmark_values,
)
from symkin.sim.integrators import arc_step
from tests.conftest import ROOT, require_module

R_NOM, L_NOM, SIDE = 0.10, 0.40, 4.0
PHYSICAL = {"r_left": 0.1008, "r_right": 0.0995, "L": 0.405,
            "delta_left": math.radians(0.3), "delta_right": math.radians(0.3)}


def _kinematic_run(module, clockwise: bool, r_left: float, r_right: float, track: float,
                   dt: float = 0.01) -> Log:
    """The diffdrive commanded by its nominal IK along the square (wheel rates v / r_nom),
    moving as wheels of radii r_left, r_right on a track ``track`` do (exact arcs): its
    wheel angles and true poses as a log."""
    square = umbmark_square(SIDE, clockwise, 1, rest=0.5)
    steps = int(round(square.duration / dt))
    t = np.arange(steps + 1) * dt
    q, qdot = square.state(t)
    rates = np.asarray(module.ik_global(q, qdot, None)) / R_NOM  # rad/s (K, 2)
    poses, angles = [np.zeros(3)], [np.zeros(2)]
    for k in range(steps):
        v_left, v_right = rates[k, 0] * r_left, rates[k, 1] * r_right
        twist = np.array([(v_left + v_right) / 2, 0.0, (v_right - v_left) / track])
        poses.append(arc_step(poses[-1], twist, dt))
        angles.append(angles[-1] + rates[k] * dt)
    return Log("kinematic", WheelStream(t, np.array(angles), "angle", ("left", "right")),
               PoseStream(t, np.array(poses)))


@pytest.mark.parametrize(("diameter", "wheelbase"), [(2e-4, 1.001), (-2e-4, 0.999),
                                                     (3e-4, 0.9985)])
def test_formulas_recover_diameter_ratio_and_wheelbase_to_first_order(diameter, wheelbase,
                                                                        numpy_of):
    """Mean diameter nominal, D_R / D_L = (1 - e) / (1 + e), b = wheelbase x b_nom: the
    recovered E_d - 1 and E_b - 1 within 5 % of the truth (measured: 0.5 % and 2 %); the
    paper's formulas with epsilon = true - odometry, x along the start heading, y left."""
    module = numpy_of("diffdrive")
    r_left, r_right = R_NOM * (1 + diameter), R_NOM * (1 - diameter)
    track = L_NOM * wheelbase
    cw = return_error(_kinematic_run(module, True, r_left, r_right, track), (R_NOM, R_NOM),
                      L_NOM)
    ccw = return_error(_kinematic_run(module, False, r_left, r_right, track),
                       (R_NOM, R_NOM), L_NOM)
    result = umbmark_correction([cw], [ccw], SIDE, L_NOM)
    e_d = r_right / r_left
    assert result.E_d - 1 == pytest.approx(e_d - 1, rel=0.05)
    assert result.E_b - 1 == pytest.approx(wheelbase - 1, rel=0.05)
    assert result.track_actual == pytest.approx(track, rel=1e-4)
    assert result.c_right / result.c_left == pytest.approx(result.E_d, rel=1e-12)
    assert result.c_left + result.c_right == pytest.approx(2.0, rel=1e-12)
    values = umbmark_values(result, R_NOM, L_NOM)
    assert values == {"radius_left": result.c_left * R_NOM,
                      "radius_right": result.c_right * R_NOM, "L": result.E_b * L_NOM}


def test_return_errors_follow_the_first_order_analysis(numpy_of):
    """Type A only (b 0.1 % wide: the robot under-turns by alpha = 0.1 % of 90 deg at each
    corner): epsilon_cw = -2 L alpha (1, 1), epsilon_ccw = -2 L alpha (1, -1)."""
    module = numpy_of("diffdrive")
    alpha = 1e-3 * math.pi / 2 / 1.001
    for clockwise, y_sign in ((True, 1.0), (False, -1.0)):
        x, y = return_error(_kinematic_run(module, clockwise, R_NOM, R_NOM, 1.001 * L_NOM),
                            (R_NOM, R_NOM), L_NOM)
        assert x == pytest.approx(-2 * SIDE * alpha, rel=0.02)
        assert y == pytest.approx(-2 * SIDE * alpha * y_sign, rel=0.02)


def _diffdrive_radii(folder):
    """The diffdrive preset with a radius parameter per wheel (r_left, r_right)."""
    text = (ROOT / "symkin/description/presets/diffdrive.toml").read_text()
    text = text.replace('name = "diffdrive"', 'name = "diffdrive_radii"')
    text = text.replace("[parameters.r]", "[parameters.r_left]")
    text = text.replace("[parameters.L]", '[parameters.r_right]\nvalue = 0.10\nunit = "m"\n'
                        'latex = "r_R"\ndescription = "right wheel radius"\n\n[parameters.L]')
    left, right = text.split('name = "right"')
    text = left.replace('radius = "r"', 'radius = "r_left"') + 'name = "right"' + \
        right.replace('radius = "r"', 'radius = "r_right"')
    path = folder / "diffdrive_radii.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def mujoco_runs(tmp_path_factory):
    """The calibration squares (4 m, once each way), a fresh validation square (3 m,
    clockwise), all commanded with the nominal values, in MuJoCo."""
    require_module("mujoco")
    from symkin.calibration.recorder import record_log
    from symkin.verify.check import numpy_target

    model = derive(load_robot(str(_diffdrive_radii(tmp_path_factory.mktemp("umbmark")))))
    module = numpy_target(model, None)

    def run(side, clockwise, command_params=None, source="run"):
        return record_log(model, umbmark_square(side, clockwise, 1, rest=0.5), 0.01,
                          PHYSICAL, command_params or {}, source, module=module)

    return {"cw": run(SIDE, True), "ccw": run(SIDE, False), "validation": run(3.0, True),
            "run": run}


def test_umbmark_in_mujoco_corrects_the_odometry_of_a_fresh_run(mujoco_runs):
    """Measured (r_L 0.1008, r_R 0.0995, L 0.405, both wheels turned 0.3 deg): nominal
    return error on the validation square 0.65 m; the paper's one-shot correction 0.14 m
    (its formulas are first order: the 4 m legs curve by 0.12 rad); refined on the same logs
    (5 passes) 3.4 mm, the true parameters' odometry 3.5 mm."""
    cw, ccw, validation = mujoco_runs["cw"], mujoco_runs["ccw"], mujoco_runs["validation"]
    nominal = (R_NOM, R_NOM)
    errors = {"cw": return_error(cw, nominal, L_NOM), "ccw": return_error(ccw, nominal, L_NOM)}
    result = umbmark_correction([errors["cw"]], [errors["ccw"]], SIDE, L_NOM)
    values = umbmark_values(result, R_NOM, L_NOM)
    once = (values["radius_left"], values["radius_right"])
    fit = umbmark_refine([cw], [ccw], SIDE, R_NOM, L_NOM)
    assert fit.passes[0] == result
    size = {name: float(np.hypot(*return_error(validation, radii, track)))
            for name, radii, track in (("nominal", nominal, L_NOM),
                                       ("one-shot", once, values["L"]),
                                       ("refined", fit.radii, fit.track),
                                       ("true", (PHYSICAL["r_left"], PHYSICAL["r_right"]),
                                        PHYSICAL["L"]))}
    print(f"\ncalibration return errors (m): cw {errors['cw']}, ccw {errors['ccw']}")
    print(f"one-shot: E_d {result.E_d:.6f}, E_b {result.E_b:.6f}, {values}")
    print(f"refined: radii {fit.radii}, track {fit.track:.6f}, "
          f"E_d {fit.radii[1] / fit.radii[0]:.6f} (true {0.0995 / 0.1008:.6f})")
    print("validation return error (m): " + ", ".join(f"{k} {v:.4f}" for k, v in size.items()))
    assert size["nominal"] > 0.3
    assert size["one-shot"] < size["nominal"] / 3  # measured 4.7
    assert size["refined"] < size["nominal"] / 30  # measured 190
    assert fit.radii[1] / fit.radii[0] == pytest.approx(0.0995 / 0.1008, abs=5e-4)
    # the mean radius stays nominal, so the track absorbs the 0.15 % larger mean wheel
    effective = PHYSICAL["L"] * R_NOM / (0.5 * (PHYSICAL["r_left"] + PHYSICAL["r_right"]))
    assert fit.track == pytest.approx(effective, abs=1e-3)


def test_driving_the_square_with_the_corrected_values_returns_to_the_start(mujoco_runs):
    """UMBmark's own check: the robot commanded with the corrected radii and track (as its
    odometry would steer it) ends within a few millimetres of its start (measured 2.5 mm),
    where the nominal commands end 1.2 m away."""
    cw, ccw = mujoco_runs["cw"], mujoco_runs["ccw"]
    fit = umbmark_refine([cw], [ccw], SIDE, R_NOM, L_NOM)
    corrected = {"r_left": fit.radii[0], "r_right": fit.radii[1], "L": fit.track}
    driven = mujoco_runs["run"](SIDE, True, corrected, "corrected")
    nominal_end = float(np.hypot(*cw.pose.pose[-1, :2]))
    corrected_end = float(np.hypot(*driven.pose.pose[-1, :2]))
    print(f"\nend of the square: nominal commands {nominal_end:.4f} m, corrected "
          f"{corrected_end:.4f} m")
    assert nominal_end > 0.5
    assert corrected_end < nominal_end / 30
