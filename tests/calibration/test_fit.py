"""The calibration fit on synthetic logs from the model itself (known truth, known noise):
coverage of the reported standard errors, identifiability and its reasons, outliers, the time
offset, and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.calibration import Options, calibrate
from symkin.calibration.identify import identifiable
from symkin.calibration.log import Log, PoseStream, WheelStream
from symkin.calibration.odometry import arc_increments, integrate
from symkin.calibration.synthetic import synthetic_log
from symkin.calibration.unknowns import default_unknowns, nominal_radii
from symkin.errors import SymkinError
from symkin.runtime import casadi_module


class _Robot:
    """A preset's model and generated CasADi module, built once per test module."""

    def __init__(self, name: str):
        self.model = derive(load_robot(name))
        self.module = casadi_module(self.model)
        self.radii = nominal_radii(self.model.robot)


_ROBOTS: dict[str, _Robot] = {}


def robot(name: str) -> _Robot:
    if name not in _ROBOTS:
        _ROBOTS[name] = _Robot(name)
    return _ROBOTS[name]


def _truth(r: _Robot, length: str | None) -> dict[str, float]:
    """Radii +-1 % (alternating), the misalignments a log can identify +-0.02 rad (one the
    model holds would bias what it acts as: a differential drive's delta scales its wheel's
    radius by cos delta), one length 1 % long."""
    truth = {f"radius_{w.name}": radius * (1 + 0.01 * (-1) ** i)
             for i, (w, radius) in enumerate(zip(r.model.robot.driven, r.radii))}
    kept, _ = identifiable(r.model, r.module, default_unknowns(r.model, offset=False))
    for k, u in enumerate(kept):
        if u.kind == "misalignment":
            truth[u.name] = 0.02 * (-1) ** k
    if length:
        truth[length] = 1.01 * float(r.model.robot.parameter(length).value)
    return truth


def test_arc_increments_are_the_exact_se2_motion_and_match_a_fine_integration():
    """A twist held for dt: the closed-form arc (and its series below 1e-4 rad of turn)
    equals 10^5 midpoint substeps to 1e-9 m."""
    twists = np.array([[0.5, 0.3, 0.2, -0.1], [0.0, 0.2, -0.1, 0.05],
                       [1.2, 0.0, 2e-6, -3.0]])
    dt = np.array([0.5, 0.5, 0.5, 0.2])
    dx, dy, dth = (np.ravel(v) for v in arc_increments(twists, dt[None, :]))
    for k in range(4):
        n = 100_000
        h = dt[k] / n
        heading = (np.arange(n) + 0.5) * h * twists[2, k]
        x = np.sum((np.cos(heading) * twists[0, k] - np.sin(heading) * twists[1, k]) * h)
        y = np.sum((np.sin(heading) * twists[0, k] + np.cos(heading) * twists[1, k]) * h)
        assert dx[k] == pytest.approx(x, abs=1e-9)
        assert dy[k] == pytest.approx(y, abs=1e-9)
        assert dth[k] == pytest.approx(twists[2, k] * dt[k], abs=1e-15)
    # a circle: 100 arcs of a full turn come back to the start
    n = 100
    path = integrate(np.tile([[1.0], [0.0], [2 * math.pi]], (1, n)), np.full(n, 1 / n),
                     np.zeros(3))
    assert np.allclose(path[-1], [0.0, 0.0, 2 * math.pi], atol=1e-12)


@pytest.mark.parametrize(("name", "length", "seeds"), [
    ("diffdrive", "L", 40), ("mecanum", "L", 24), ("ackermann", "W", 30)])
def test_estimates_cover_the_truth_within_two_standard_errors(name, length, seeds):
    """Over seeds (60 s at 50 Hz, pose noise 2 mm and 0.002 rad, a 30 ms time offset), the
    truth lies within 2 reported standard errors of the estimate in about 95 % of the cases
    (pooled over the unknowns); the estimates are unbiased (mean error within a quarter of a
    standard error) and the reported errors are the scatter's (ratio within 0.75-1.35)."""
    r = robot(name)
    truth = _truth(r, length)
    truth_all = dict(truth, time_offset=0.03)
    errors: dict[str, list[float]] = {}
    stderrs: dict[str, list[float]] = {}
    for seed in range(seeds):
        log = synthetic_log(r.model, truth, 60.0, rate=50, seed=seed, time_offset=0.03,
                            module=r.module)
        cal = calibrate(r.model, log, module=r.module)
        for u in cal.unknowns:
            errors.setdefault(u.name, []).append(cal.estimate[u.name]
                                                 - truth_all.get(u.name, u.nominal))
            stderrs.setdefault(u.name, []).append(cal.stderr[u.name])
    z = np.concatenate([np.abs(np.array(errors[n]) / np.array(stderrs[n])) for n in errors])
    coverage = float(np.mean(z < 2))
    ratio = {n: float(np.std(errors[n]) / np.mean(stderrs[n])) for n in errors}
    print(f"\n{name}: 2-sigma coverage {coverage:.3f} over {z.size} estimates; "
          f"scatter / reported error: " + ", ".join(f"{n} {v:.2f}" for n, v in ratio.items()))
    assert 0.90 <= coverage <= 0.99
    pooled = float(np.sqrt(np.mean(z**2)))
    assert 0.75 <= pooled <= 1.35
    for n in errors:
        assert abs(np.mean(errors[n])) <= 0.25 * np.mean(stderrs[n]) + 2 * np.std(
            errors[n]) / math.sqrt(seeds), n


def test_a_differential_drives_misalignment_is_named_as_not_identifiable():
    """Under the diff-drive model delta enters only through cos(delta): the sign has no
    effect and it acts as the radius does; both are said, the rest is estimated."""
    r = robot("diffdrive")
    log = synthetic_log(r.model, _truth(r, "L"), 60.0, rate=50, seed=1, module=r.module)
    cal = calibrate(r.model, log, module=r.module)
    held = {h.name: h for h in cal.held}
    assert set(held) == {"delta_left", "delta_right"}
    assert held["delta_left"].partners == ("radius_left",)
    assert "sign of it has no effect" in held["delta_left"].reason
    assert [u.name for u in cal.unknowns] == ["time_offset", "radius_left", "radius_right", "L",
                                              "body_x", "body_y", "body_yaw"]


def test_mecanum_half_lengths_enter_only_as_their_sum():
    r = robot("mecanum")
    log = synthetic_log(r.model, _truth(r, "L"), 40.0, rate=50, seed=2, module=r.module)
    cal = calibrate(r.model, log, module=r.module)
    held = {h.name: h for h in cal.held}
    assert held["W"].partners == ("L",)
    assert "no log can separate them" in held["W"].reason
    # the misalignments (admitted first) move the tracked point as a body offset would
    assert set(held) == {"W", "body_x", "body_y", "body_yaw"}
    assert all("delta_" in held[b].reason for b in ("body_x", "body_y", "body_yaw"))


def test_a_straight_line_log_cannot_separate_radius_from_track():
    """Driving straight only: the track acts only through turning; the report names it."""
    r = robot("diffdrive")

    def straight(t):
        return np.vstack([0.4 + 0.2 * np.sin(0.5 * t), 0 * t, 0 * t])

    truth = {"radius_left": 0.1, "radius_right": 0.1}
    log = synthetic_log(r.model, truth, 60.0, rate=50, seed=3, twist=straight,
                        module=r.module)
    cal = calibrate(r.model, log, Options(time_offset=0.0), module=r.module)
    held = {h.name: h for h in cal.held}
    assert "L" in held
    assert "straight-line-only log cannot separate" in held["L"].reason
    assert "radius_left" in held["L"].partners or not held["L"].partners


def test_a_log_that_does_not_move_identifies_nothing():
    r = robot("diffdrive")
    t = np.arange(0, 20, 0.02)
    still = Log("still.csv", WheelStream(t, np.zeros((t.size, 2)), "angle", ("a", "b")),
                PoseStream(t, np.zeros((t.size, 3))))
    with pytest.raises(SymkinError, match=r"^still.csv: the log identifies none of the "
                       r"parameters \(.*does not move"):
        calibrate(r.model, still, Options(time_offset=0.0), module=r.module)


def test_a_log_shorter_than_one_window_is_refused():
    r = robot("diffdrive")
    log = synthetic_log(r.model, {}, 1.0, rate=50, seed=0, module=r.module)
    with pytest.raises(SymkinError, match="hold no window of 2 s"):
        calibrate(r.model, log, Options(time_offset=0.0), module=r.module)


def test_outliers_in_the_reference_are_downweighted():
    """10 % of the pose samples off by 0.3 m (tracking glitches; a window sees one through
    its end samples): the robust fit stays within 3 standard errors of the truth with the
    glitched windows down-weighted; plain least squares on the same log is many standard
    errors off."""
    r = robot("diffdrive")
    truth = _truth(r, "L")
    log = synthetic_log(r.model, truth, 120.0, rate=50, seed=4, module=r.module)
    rng = np.random.default_rng(0)
    pose = log.pose.pose.copy()
    bad = rng.choice(pose.shape[0], pose.shape[0] // 10, replace=False)
    pose[bad, :2] += 0.3 * rng.standard_normal((bad.size, 2))
    glitched = Log(log.source, log.wheels, PoseStream(log.pose.time, pose))
    cal = calibrate(r.model, glitched, Options(time_offset=0.0), module=r.module)
    plain = calibrate(r.model, glitched, Options(time_offset=0.0, huber=None),
                      module=r.module)
    assert cal.downweighted >= 0.1 * cal.windows
    worst = 0.0
    for u in cal.unknowns:
        value = truth.get(u.name, u.nominal)  # the tracked body is the base: 0
        assert abs(cal.estimate[u.name] - value) < 3 * cal.stderr[u.name], u.name
        worst = max(worst, abs(plain.estimate[u.name] - value) / cal.stderr[u.name])
    assert worst > 5
    clean = calibrate(r.model, log, Options(time_offset=0.0), module=r.module)
    assert clean.downweighted <= 0.05 * clean.windows


def test_a_time_offset_is_estimated_or_taken_as_given():
    r = robot("diffdrive")
    truth = _truth(r, "L")
    log = synthetic_log(r.model, truth, 60.0, rate=50, seed=5, time_offset=0.12,
                        module=r.module)
    cal = calibrate(r.model, log, module=r.module)
    assert abs(cal.estimate["time_offset"] - 0.12) < 3 * cal.stderr["time_offset"]
    assert cal.stderr["time_offset"] < 0.005
    fixed = calibrate(r.model, log, Options(time_offset=0.12), module=r.module)
    assert "time_offset" not in fixed.estimate
    assert abs(fixed.estimate["L"] - truth["L"]) < 3 * fixed.stderr["L"]
    # ignoring it costs accuracy: the residuals are larger
    ignored = calibrate(r.model, log, Options(time_offset=0.0), module=r.module)
    assert ignored.after.rms[2] > 1.5 * cal.after.rms[2]


def test_a_time_offset_beyond_the_search_range_is_refused():
    r = robot("diffdrive")
    log = synthetic_log(r.model, {}, 60.0, rate=50, seed=6, time_offset=0.45,
                        module=r.module)
    with pytest.raises(SymkinError, match=r"reaches the search limit of 0.2 s.*--time-offset"):
        calibrate(r.model, log, Options(max_offset=0.2), module=r.module)


def test_the_fit_reduces_the_residuals_and_the_dead_reckoning_error():
    r = robot("diffdrive")
    log = synthetic_log(r.model, _truth(r, "L"), 120.0, rate=50, seed=7, module=r.module)
    cal = calibrate(r.model, log, module=r.module)
    before, after = cal.before.path_error(cal.reference), cal.after.path_error(cal.reference)
    assert after[0] < before[0] / 10
    assert all(a < b for a, b in zip(cal.after.rms, cal.before.rms))
    # the noise scales are the synthetic noise's: 2 mm per pose -> sqrt(2) 2 mm per window
    assert cal.sigma[0] == pytest.approx(math.sqrt(2) * 0.002, rel=0.25)


def test_chosen_parameters_and_unknown_names():
    r = robot("diffdrive")
    log = synthetic_log(r.model, _truth(r, "L"), 40.0, rate=50, seed=8, module=r.module)
    cal = calibrate(r.model, log, Options(params=["L"], time_offset=0.0), module=r.module)
    assert [u.name for u in cal.unknowns] == ["L"]
    with pytest.raises(SymkinError, match=r"--params: 'track' is not a parameter.*known: r, "
                       r"L, delta_left, delta_right, radius_left, radius_right"):
        calibrate(r.model, log, Options(params=["track"]), module=r.module)


def test_a_log_whose_speeds_never_change_holds_the_time_offset_at_zero():
    """Constant wheel speeds (a circle at constant speed): a time offset shifts nothing, so
    it is held at 0 with the reason and the option that gives it."""
    r = robot("diffdrive")

    def circle(t):
        return np.vstack([0.4 + 0 * t, 0 * t, 0.5 + 0 * t])

    log = synthetic_log(r.model, {"L": 0.405}, 60.0, rate=50, seed=9, twist=circle,
                        time_offset=0.05, module=r.module)
    cal = calibrate(r.model, log, Options(params=["L"]), module=r.module)
    held = {h.name: h.reason for h in cal.held}
    assert "time_offset" in held and "give --time-offset SECONDS" in held["time_offset"]
    assert "time_offset" not in cal.estimate
    assert abs(cal.estimate["L"] - 0.405) < 3 * cal.stderr["L"]
