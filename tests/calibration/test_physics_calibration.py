"""Calibration on physics logs: a differential drive with per-wheel radius errors, a wider
track and toed-in wheels driven in MuJoCo along the excitation plan (UMBmark's 4 m square
clockwise and counter-clockwise), commanded with the nominal values. symkin's calibration of
the nominal preset from that log, against UMBmark's published one-shot correction computed
from the same run, judged on fresh validation squares."""

from __future__ import annotations

import numpy as np
import pytest

from symkin import derive, load_robot
from symkin.calibration import calibrate
from symkin.calibration.fit import odometry_path
from symkin.calibration.log import Log, PoseStream, WheelStream
from symkin.calibration.plan import excitation_plan, umbmark_square
from symkin.calibration.umbmark import return_error, umbmark_correction, umbmark_values
from symkin.description.loader import with_forward
from tests.calibration.test_umbmark import L_NOM, PHYSICAL, R_NOM, SIDE, _diffdrive_radii
from tests.conftest import require_module


def _part(log: Log, start: float, end: float) -> Log:
    """The samples of ``log`` with start <= t <= end."""
    w = (log.wheels.time >= start) & (log.wheels.time <= end)
    p = (log.pose.time >= start) & (log.pose.time <= end)
    return Log(log.source, WheelStream(log.wheels.time[w], log.wheels.values[w], "angle",
                                       log.wheels.names),
               PoseStream(log.pose.time[p], log.pose.pose[p]))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    require_module("mujoco")
    from symkin.calibration.recorder import record_log
    from symkin.verify.check import numpy_target

    physical = derive(load_robot(str(_diffdrive_radii(tmp_path_factory.mktemp("phys")))))
    module = numpy_target(physical, None)
    nominal = derive(load_robot("diffdrive"))
    plan = excitation_plan(nominal, runs=1, side=SIDE)
    boundary = min(s.start for s in plan.trajectory.segments
                   if s.name.startswith("counter-clockwise"))
    excitation = record_log(physical, plan.trajectory, 0.01, PHYSICAL, {}, "excitation.csv",
                            module=module)
    validation = [record_log(physical, umbmark_square(3.0, cw, 1, rest=0.5), 0.01, PHYSICAL,
                             {}, f"validation_{'cw' if cw else 'ccw'}.csv", module=module)
                  for cw in (True, False)]
    return nominal, excitation, boundary, validation


def _end_error(model, log, values) -> float:
    """The distance (m) between the odometry's and the reference's last positions."""
    _, path, reference = odometry_path(model, log, values)
    return float(np.hypot(*(path[-1, :2] - reference[-1, :2])))


def test_calibrated_odometry_beats_nominal_tenfold_and_umbmark(runs):
    """The contact model (the ideal diff-drive model has no sideways drift, and its delta
    acts only as a radius) calibrated from the excitation run recovers the physical radii,
    track and misalignments; on the fresh validation squares (end-point error, mean of
    clockwise and counter-clockwise) measured: nominal 0.83 m, UMBmark's one-shot
    correction 0.23 m, symkin 0.3 mm (the true values: 1.3 mm: the contact model is no exact
    copy of MuJoCo's contacts, and the fit absorbs some of the difference)."""
    nominal, excitation, boundary, validation = runs
    contact = derive(with_forward(nominal.robot, "contact"))
    cal = calibrate(contact, excitation)
    est = cal.estimate
    print("\n" + "\n".join(f"  {u.name}: {est[u.name]:.6f} +- {cal.stderr[u.name]:.2g}"
                           for u in cal.unknowns))
    # UMBmark from the same run: its clockwise and counter-clockwise squares
    cw = _part(excitation, 0.0, boundary)
    ccw = _part(excitation, boundary, excitation.wheels.time[-1])
    errors = [return_error(part, (R_NOM, R_NOM), L_NOM) for part in (cw, ccw)]
    umb = umbmark_values(umbmark_correction([errors[0]], [errors[1]], SIDE, L_NOM), R_NOM,
                         L_NOM)
    true = {"radius_left": PHYSICAL["r_left"], "radius_right": PHYSICAL["r_right"],
            "L": PHYSICAL["L"], "delta_left": PHYSICAL["delta_left"],
            "delta_right": PHYSICAL["delta_right"]}
    # calibrate found the same squares and computed the same correction
    check = cal.umbmark
    assert (check.clockwise, check.counter_clockwise) == (1, 1)
    for name, value in umb.items():
        assert check.values[name] == pytest.approx(value, rel=1e-4), name
    cases = {"nominal": (nominal, {}), "umbmark": (nominal, umb),
             "symkin": (contact, {k: v for k, v in est.items() if k != "time_offset"}),
             "true": (contact, true)}
    size = {name: float(np.mean([_end_error(m, v, values) for v in validation]))
            for name, (m, values) in cases.items()}
    print("  validation end-point error (m): " + ", ".join(f"{k} {v:.4f}"
                                                          for k, v in size.items()))
    assert size["nominal"] > 0.3
    assert size["symkin"] <= size["nominal"] / 10
    assert size["symkin"] <= size["umbmark"]
    assert est["radius_left"] == pytest.approx(PHYSICAL["r_left"], abs=5e-5)
    assert est["radius_right"] == pytest.approx(PHYSICAL["r_right"], abs=5e-5)
    assert est["L"] == pytest.approx(PHYSICAL["L"], abs=5e-4)
    assert est["delta_left"] == pytest.approx(PHYSICAL["delta_left"], abs=2e-4)
    assert est["delta_right"] == pytest.approx(PHYSICAL["delta_right"], abs=2e-4)


def test_the_ideal_model_names_what_it_cannot_fit(runs):
    """The same log under the paper's ideal model: the misalignments are held, with the
    reason and the pointer to the contact model."""
    nominal, excitation, _, _ = runs
    cal = calibrate(nominal, excitation)
    held = {h.name: h.reason for h in cal.held}
    assert set(held) == {"delta_left", "delta_right"}
    assert "--model contact" in held["delta_left"]
