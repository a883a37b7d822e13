"""UMBmark on a calibration log (symkin.calibration.squares): the squares found in logs of the
independent simulator (tests/calibration/independent_sim.py), and the correction against
Borenstein & Feng's formulas applied here to the simulator's own noise-free runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.calibration import read_log
from symkin.calibration.squares import differential_drive, umbmark_check
from symkin.calibration.unknowns import nominal_radii
from symkin.runtime import casadi_module
from tests.calibration import independent_sim as sim
from tests.calibration.test_whole_run import NOMINAL

R_NOM, TRACK_NOM, SIDE = 0.033, 0.158, 4.0
SEGMENTS = 16  # per square in sim.umbmark_plan: four times leg, rest, turn, rest


@pytest.fixture(scope="module")
def tb3(tmp_path_factory):
    path = tmp_path_factory.mktemp("tb3") / "tb3.toml"
    path.write_text(NOMINAL)
    model = derive(load_robot(str(path)))
    return model, casadi_module(model)


def _logged(tmp_path, plan: sim.Plan, name: str, body=(0.0, 0.0, 0.0)):
    truth = sim.Truth(body=body)
    run = sim.simulate(plan, truth)
    path = tmp_path / f"{name}.csv"
    sim.write_csv(path, sim.log_rows(run, truth, seed=3))
    return run, path


def _paper_correction(plan: sim.Plan, run: sim.Run, squares: int) -> dict[str, float]:
    """Borenstein & Feng 1996, eqs. for alpha, beta, R, E_d, E_b and the corrections, on the
    simulator's true poses and exact wheel angles, with odometry at the nominal geometry;
    each square from its first leg's start to its fourth leg's end (the plan's times)."""
    bounds = np.cumsum([0.0] + [s[0] for s in plan.segments])
    errors = {True: [], False: []}
    for k in range(squares):
        t0, t1 = bounds[k * SEGMENTS], bounds[k * SEGMENTS + 13]  # legs 1 to 4
        inside = (run.time >= t0) & (run.time <= t1)
        pose = run.pose[inside]
        odo = sim.dead_reckoning(run.time[inside], run.angles[inside, 0],
                                 run.angles[inside, 1], R_NOM, R_NOM, TRACK_NOM, pose[0])
        dx, dy = pose[-1, :2] - odo[-1, :2]
        c, s = math.cos(pose[0, 2]), math.sin(pose[0, 2])
        errors[k % 2 == 0].append((c * dx + s * dy, -s * dx + c * dy))
    x_cw, x_ccw = np.mean(errors[True], axis=0)[0], np.mean(errors[False], axis=0)[0]
    alpha = (x_cw + x_ccw) / (-4 * SIDE)
    beta = (x_cw - x_ccw) / (-4 * SIDE)
    radius = (SIDE / 2) / math.sin(beta / 2)
    e_d = (radius + TRACK_NOM / 2) / (radius - TRACK_NOM / 2)
    e_b = (math.pi / 2) / (math.pi / 2 - alpha)
    return {"radius_left": 2 / (e_d + 1) * R_NOM, "radius_right": 2 / (1 / e_d + 1) * R_NOM,
            "L": e_b * TRACK_NOM}


def test_the_differential_drive_is_recognised_from_its_inverse_kinematics(tb3):
    model, module = tb3
    drive = differential_drive(model, module)
    assert drive is not None
    assert (drive.left, drive.right) == (0, 1)
    assert drive.track == pytest.approx(TRACK_NOM, rel=1e-12)
    assert drive.track_parameter == "L"
    mecanum = derive(load_robot("mecanum"))
    assert differential_drive(mecanum, casadi_module(mecanum)) is None


def test_umbmark_on_the_logs_squares_is_the_papers_correction_of_the_same_runs(tb3, tmp_path):
    """Six squares alternating clockwise and counter-clockwise, 4096-count encoders, motion
    capture with 2 mm and 0.5 deg of noise, 20 ms late: all six found with their side, and
    the correction within the motion capture's noise of the paper's formulas applied to the
    simulator's true poses (about 1e-5 of the radius: the return errors average six
    squares of 2 mm noise over 16 m)."""
    model, module = tb3
    plan = sim.umbmark_plan(6)
    run, path = _logged(tmp_path, plan, "six")
    log = read_log(str(path), model, counts_per_rev=4096)
    check = umbmark_check(model, module, log, np.array(nominal_radii(model.robot)),
                          {"time_offset": sim.Sensors().delay})
    assert check is not None
    assert [s.clockwise for s in check.squares] == [True, False] * 3
    for square in check.squares:
        assert square.side == pytest.approx(SIDE, rel=1e-3)
    expected = _paper_correction(plan, run, 6)
    assert check.values.keys() == expected.keys()
    for name, value in expected.items():
        assert check.values[name] == pytest.approx(value, abs=2e-6), name
    # 1.5 % between the radii curves each leg by 22 deg: the nominal squares end metres off,
    # beyond the first order the paper's formulas assume; they correct a little of it
    e = check.e_max
    assert 1.0 < e["umbmark"] < e["nominal"]


def test_a_tracked_body_off_the_base_does_not_bias_the_return_errors(tb3, tmp_path):
    """Markers 50 mm ahead and yawed 3 deg: with the body's pose (as the fit estimates it)
    the return errors are the base's, and UMBmark's correction is the same as without."""
    model, module = tb3
    body = (0.05, 0.0, math.radians(3.0))
    plan = sim.umbmark_plan(2)
    _, plain = _logged(tmp_path, plan, "plain")
    _, offset = _logged(tmp_path, plan, "offset", body)
    radii = np.array(nominal_radii(model.robot))
    values = {"time_offset": sim.Sensors().delay}
    a = umbmark_check(model, module, read_log(str(plain), model, counts_per_rev=4096), radii,
                      values)
    b = umbmark_check(model, module, read_log(str(offset), model, counts_per_rev=4096),
                      radii, {**values, "body_x": body[0], "body_y": body[1],
                              "body_yaw": body[2]})
    for name in a.values:
        assert b.values[name] == pytest.approx(a.values[name], abs=5e-6), name


def test_logs_without_squares_in_both_directions(tb3, tmp_path):
    """A drive of arcs holds no square (no UMBmark); one clockwise square is found, and the
    correction is not computed (it needs both directions)."""
    model, module = tb3
    radii = np.array(nominal_radii(model.robot))
    _, arcs = _logged(tmp_path, sim.drive_plan(20.0), "arcs")
    assert umbmark_check(model, module, read_log(str(arcs), model, counts_per_rev=4096),
                         radii, {}) is None
    _, one = _logged(tmp_path, sim.umbmark_plan(1), "one")
    check = umbmark_check(model, module, read_log(str(one), model, counts_per_rev=4096),
                          radii, {})
    assert check is not None and check.clockwise == 1 and check.counter_clockwise == 0
    assert check.values == {}
    assert "umbmark" not in check.e_max and check.e_max["nominal"] > 0.05
