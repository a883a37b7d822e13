"""The whole-run fit (symkin.calibration.smoother) on logs of an independent simulator
(tests/calibration/independent_sim.py: its own unicycle, Simpson integration, quantised
encoders, motion-capture noise, delay and dropped samples; no symkin code): the calibrated
odometry validated on a fresh drive the simulator computes from exact wheel angles."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.calibration import Options, calibrate, read_log
from symkin.calibration.fit import odometry_path
from symkin.calibration.report import calibrated_description, format_report
from tests.calibration import independent_sim as sim

NOMINAL = """[robot]
name = "tb3"
title = "TurtleBot3 Burger (nominal)"

[parameters.r]
value = 0.033
unit = "m"
description = "wheel radius"

[parameters.L]
value = 0.158
unit = "m"
description = "track width"

[[wheels]]
name = "left"
type = "fixed"
alpha = "pi/2"
l = "L/2"
beta = 0
radius = "r"
driven = true

[[wheels]]
name = "right"
type = "fixed"
alpha = "-pi/2"
l = "L/2"
beta = "pi"
radius = "r"
driven = true
"""

TRUTH = sim.Truth()  # radii 33.5 / 33.0 mm, track 160 mm


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    path = tmp_path_factory.mktemp("tb3") / "tb3.toml"
    path.write_text(NOMINAL)
    return derive(load_robot(str(path)))


def _log(tmp_path, squares: int, slip: float = 0.0, seed: int = 0) -> str:
    run = sim.simulate(sim.umbmark_plan(squares), TRUTH, slip=slip, seed=seed)
    path = tmp_path / f"umbmark_{squares}_{seed}.csv"
    sim.write_csv(path, sim.log_rows(run, TRUTH, seed=seed + 100))
    return str(path)


def _z(cal, name: str, truth: float) -> float:
    return (cal.estimate[name] - truth) / cal.stderr[name]


def test_a_long_umbmark_log_validates_within_a_decimetre_over_a_fresh_drive(model, tmp_path):
    """1,200 s of UMBmark squares (4096-count encoders, 2 mm and 0.5 deg motion capture at
    100 Hz, 20 ms late, 1 % of samples dropped; ``make bench`` runs 2,474 s logs with and
    without slip against the windowed fit): with the default options the calibrated
    description's radii and track dead-reckon a fresh 37 m drive (arcs, and one straight
    line) within 0.1 m; every estimate within 3 standard errors; the noise found is the
    simulator's; no slip found where there is none."""
    path = _log(tmp_path, 12)
    cal = calibrate(model, read_log(path, model, counts_per_rev=4096))
    truth = {"radius_left": TRUTH.r_left, "radius_right": TRUTH.r_right, "L": TRUTH.track,
             "time_offset": sim.Sensors().delay}
    for name, value in truth.items():
        assert abs(_z(cal, name, value)) < 3, (name, cal.estimate[name], cal.stderr[name])
    run = cal.run
    assert run is not None and run.samples > 115_000
    assert run.sigma[0] == pytest.approx(0.002, rel=0.05)
    assert run.sigma[1] == pytest.approx(math.radians(0.5), rel=0.05)
    assert run.process == pytest.approx(1e-9)  # the floor: no slip in this log
    text = calibrated_description(model.robot, cal, path)
    written = tomllib.loads(text)["calibration"]
    for seed in (7, None):  # arcs both ways; one straight line
        drift = sim.validation_drift(TRUTH, written["radius_left"], written["radius_right"],
                                     written["L"], seed=seed)
        assert drift < 0.1, (seed, drift)
    nominal = sim.validation_drift(TRUTH, 0.033, 0.033, 0.158)
    assert nominal > 5.0  # what the calibration removes
    # symkin's own dead reckoning of a fresh logged drive with the calibrated description
    # (its generated wheel_speeds turn the encoder rates into speeds) ends where the
    # simulator's own odometry with the written values does, and near the truth
    calibrated = tmp_path / "tb3_calibrated.toml"
    calibrated.write_text(text)
    fresh = sim.simulate(sim.drive_plan(), TRUTH)
    rows = sim.log_rows(fresh, TRUTH, sim.Sensors(position_noise=0.0, heading_noise=0.0),
                        seed=5)  # the path starts at the first reference pose: exact here
    sim.write_csv(tmp_path / "fresh.csv", rows)
    again = derive(load_robot(str(calibrated)))
    log = read_log(str(tmp_path / "fresh.csv"), again, counts_per_rev=4096)
    delay = sim.Sensors().delay
    times, path, _ = odometry_path(again, log, {"time_offset": delay})
    k0, k1 = np.searchsorted(rows["wheel_t"], times[[0, -1]] - delay - 1e-9)
    angles = np.column_stack([rows["left"], rows["right"]])[k0:k1 + 1] * (2 * math.pi / 4096)
    own = sim.dead_reckoning(rows["wheel_t"][k0:k1 + 1], angles[:, 0], angles[:, 1],
                             written["radius_left"], written["radius_right"], written["L"],
                             path[0])
    assert np.hypot(*(path[-1, :2] - own[-1, :2])) < 0.005
    truth_end = fresh.pose[np.searchsorted(fresh.time, times[-1] - delay - 1e-9)]
    assert np.hypot(*(path[-1, :2] - truth_end[:2])) < 0.1
    report = format_report(cal)
    assert "whole-run fit: " in report and "predicted drift" in report
    # UMBmark on the same log's squares (tests/calibration/test_squares.py checks its values):
    # all twelve found; the calibration closes them far better than UMBmark's correction
    assert "UMBmark (Borenstein & Feng 1996) on the log's squares: 6 clockwise and 6 " \
        "counter-clockwise, side 4 m" in report
    e = cal.umbmark.e_max
    assert e["fit"] < 0.01 * e["umbmark"] and e["umbmark"] < e["nominal"]


def test_slip_is_found_and_the_standard_errors_stay_honest(model, tmp_path):
    """Wheels that slip as they roll (white noise of 0.02 rad/s/sqrt(Hz) at top speed): the
    slip is found (its heading variance per metre of wheel travel near the simulator's),
    and the estimates stay within 3 standard errors over two logs."""
    worst = 0.0
    for seed in range(2):
        path = _log(tmp_path, 6, slip=0.02, seed=seed)
        cal = calibrate(model, read_log(path, model, counts_per_rev=4096))
        for name, value in (("radius_left", TRUTH.r_left), ("radius_right", TRUTH.r_right),
                            ("L", TRUTH.track)):
            worst = max(worst, abs(_z(cal, name, value)))
        # per metre of mean wheel travel: 2 (r slip)^2 / (b^2 v_top) with v_top = r w_top
        expected = 2 * (TRUTH.r_left * 0.02) ** 2 / TRUTH.track**2 / 0.22
        assert cal.run.process == pytest.approx(expected, rel=0.5)
    assert worst < 3


def test_the_windowed_fit_alone_is_kept_and_said_to_be_looser(model, tmp_path):
    """--fit windows: no whole-run fit, the report says what it would add; its standard
    errors are larger than the whole run's on the same log."""
    path = _log(tmp_path, 4)
    log = read_log(path, model, counts_per_rev=4096)
    windows = calibrate(model, log, Options(fit="windows"))
    run = calibrate(model, log)
    assert windows.run is None and run.run is not None
    assert "--fit run" in format_report(windows)
    for name in ("radius_left", "radius_right", "L"):
        assert run.stderr[name] < 0.5 * windows.stderr[name], name
    assert windows.drift is not None and run.drift is not None
    assert run.drift.heading < windows.drift.heading


def test_the_predicted_drift_is_the_covariance_through_a_straight_run(model, tmp_path):
    """The report's straight-run drift is the covariance of the radii and track through a
    differential drive's closed form (omega = (v_r - v_l) / b, per metre at 1 m/s, computed
    here by hand): heading sigma per metre and the position sigma after 10 m."""
    path = _log(tmp_path, 4)
    cal = calibrate(model, read_log(path, model, counts_per_rev=4096))
    names = [u.name for u in cal.unknowns]
    k = [names.index(n) for n in ("radius_left", "radius_right", "L")]
    S = (cal.correlation * np.outer([cal.stderr[n] for n in names],
                                    [cal.stderr[n] for n in names]))[np.ix_(k, k)]
    rl, rr, b = (cal.estimate[n] for n in ("radius_left", "radius_right", "L"))
    # straight at 1 m/s nominally: both wheels' nominal tangential speed 1 m/s, scaled by
    # the radius ratios; v = (sl + sr) / 2, omega = (sr - sl) / b with s = r / 0.033
    sl, sr = rl / 0.033, rr / 0.033
    G = np.array([[0.5 / 0.033, 0.5 / 0.033, 0.0], [0.0, 0.0, 0.0],
                  [-1 / (0.033 * b), 1 / (0.033 * b), -(sr - sl) / b**2]])
    C = G @ S @ G.T
    assert cal.drift.heading == pytest.approx(math.sqrt(C[2, 2]), rel=1e-3)
    D = 10.0
    var = D**2 * (C[0, 0] + C[1, 1]) + D**3 * C[1, 2] + D**4 * C[2, 2] / 4
    assert cal.drift.position[D] == pytest.approx(math.sqrt(var), rel=1e-3)


def test_a_yawed_offset_tracked_body_is_estimated_and_the_radii_stay_unbiased(model, tmp_path):
    """Motion-capture markers 50 mm ahead, 30 mm right of the base and yawed 3 deg: the
    body's pose is estimated within 3 standard errors (windowed and whole-run fits alike),
    the radii and track stay within 3 standard errors of the truth, and the body pose does
    not reach the calibrated description. Excluded (--params -body_x,-body_y,-body_yaw),
    the yaw biases the radii by many standard errors."""
    truth = sim.Truth(body=(0.05, -0.03, math.radians(3.0)))
    run = sim.simulate(sim.umbmark_plan(4), truth, seed=0)
    path = tmp_path / "body.csv"
    sim.write_csv(path, sim.log_rows(run, truth, seed=100))
    log = read_log(str(path), model, counts_per_rev=4096)
    expected = {"body_x": 0.05, "body_y": -0.03, "body_yaw": math.radians(3.0),
                "radius_left": truth.r_left, "radius_right": truth.r_right, "L": truth.track}
    for fit in ("run", "windows"):
        cal = calibrate(model, log, Options(fit=fit))
        for name, value in expected.items():
            assert abs(_z(cal, name, value)) < 3, (fit, name, cal.estimate[name])
    assert not set(cal.values()) & {"body_x", "body_y", "body_yaw"}
    blind = calibrate(model, log, Options(params=["-body_x", "-body_y", "-body_yaw"]))
    assert "body_yaw" not in blind.estimate
    assert max(abs(_z(blind, n, expected[n])) for n in ("radius_left", "radius_right")) > 6


def test_a_straight_log_holds_the_body_offset_and_says_why(model, tmp_path):
    """Straight runs only (no turn): the tracked body's x and y are held with the reason;
    its yaw (shown by the straight runs) is estimated."""
    plan = sim.Plan([(10.3, 0.22, 0.0), (2.0, 0.0, 0.0), (10.3, -0.22, 0.0),
                     (2.0, 0.0, 0.0)] * 6)
    run = sim.simulate(plan, TRUTH, seed=3)
    path = tmp_path / "straight.csv"
    sim.write_csv(path, sim.log_rows(run, TRUTH, seed=103))
    cal = calibrate(model, read_log(str(path), model, counts_per_rev=4096),
                    Options(params=["radius_left", "radius_right", "body_x", "body_y",
                                    "body_yaw"]))
    held = {h.name: h.reason for h in cal.held}
    assert {"body_x", "body_y"} <= set(held)
    assert "barely turns" in held["body_x"]
    assert abs(_z(cal, "body_yaw", 0.0)) < 3


def test_tracking_glitches_are_named_with_their_time_and_size(model, tmp_path):
    """Five pose samples thrown 0.3 m off (a marker swap): each is named in the report with
    its time and size, largest first, and the estimates stay within 3 standard errors."""
    run = sim.simulate(sim.umbmark_plan(2), TRUTH, seed=4)
    rows = sim.log_rows(run, TRUTH, seed=104)
    rng = np.random.default_rng(5)
    picks = np.sort(rng.choice(np.arange(500, rows["pose_t"].size - 500), 5, replace=False))
    sizes = np.array([0.30, 0.25, 0.20, 0.35, 0.15])
    rows["x"][picks] += sizes
    path = tmp_path / "glitches.csv"
    sim.write_csv(path, rows)
    cal = calibrate(model, read_log(str(path), model, counts_per_rev=4096))
    found = cal.run.outliers
    assert len(found) == 5
    times = rows["pose_t"][picks]
    order = np.argsort(-sizes)
    for (t, d, _), k in zip(found, order):
        assert t == pytest.approx(times[k], abs=1e-6)
        assert d == pytest.approx(sizes[k], abs=0.01)
    report = format_report(cal)
    assert f"5 pose samples off the smoothed path (tracking glitches?), left out: at " \
           f"{times[order[0]]:.2f} s (3" in report  # 350 mm, give or take the noise
    for name, value in (("radius_left", TRUTH.r_left), ("radius_right", TRUTH.r_right),
                        ("L", TRUTH.track)):
        assert abs(_z(cal, name, value)) < 3, name


def test_streams_on_their_own_clocks_calibrate_as_one_clock_does(model, tmp_path):
    """Encoders at 50 Hz and motion capture at 125 Hz on their own clocks (t_wheels,
    t_pose; rows interleaved, the other stream's cells empty): read as two streams, the
    estimates within 3 standard errors of the truth."""
    run = sim.simulate(sim.umbmark_plan(2), TRUTH, seed=6)
    rows = sim.log_rows(run, TRUTH, sim.Sensors(wheel_rate=50.0, pose_rate=125.0), seed=106)
    path = tmp_path / "clocks.csv"
    sim.write_csv_streams(path, rows)
    log = read_log(str(path), model, counts_per_rev=4096)
    assert np.allclose(np.diff(log.wheels.time), 0.02)
    assert np.median(np.diff(log.pose.time)) == pytest.approx(0.008)
    assert log.pose.time.size == rows["pose_t"].size
    cal = calibrate(model, log)
    for name, value in (("radius_left", TRUTH.r_left), ("radius_right", TRUTH.r_right),
                        ("L", TRUTH.track), ("time_offset", 0.020)):
        assert abs(_z(cal, name, value)) < 3, (name, cal.estimate[name], cal.stderr[name])
