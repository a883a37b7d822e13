"""Calibration benchmarks: the speed of a 10-minute log, and the whole-run fit against the
windowed one on long logs of the tests' independent simulator
(``tests/calibration/independent_sim.py``: a TurtleBot3-like differential drive with radii
33.5 / 33.0 mm and a 160 mm track against 33 mm and 158 mm nominal, 4096-count encoders,
motion capture at 100 Hz with 2 mm and 0.5 deg of noise, 20 ms late, 1 % of samples dropped).

``python -m benchmarks.calibration`` prints the fits' table alone, ``... speed`` the speed
table.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from symkin import derive, load_robot

__all__ = ["speed_table", "fits_table"]

SQUARES = 25  # UMBmark squares of 4 m: a 2,474 s log
SLIPS = (0.0, 0.01, 0.03)  # rad/s per sqrt(Hz) of each wheel's rolling at top speed
SEEDS = 3  # logs per slip level


def speed_table(table: Callable, targets: list) -> None:
    """Issue 13: calibrating a 10-minute log at 100 Hz (synthetic: the model's own motion
    with pose noise) within 30 s, per robot and model; with the estimates' errors."""
    from symkin.calibration import Options, calibrate
    from symkin.calibration.synthetic import synthetic_log
    from symkin.calibration.unknowns import nominal_radii
    from symkin.description.loader import with_forward
    from symkin.runtime import casadi_module

    rows = []
    worst = 0.0
    for name, contact in (("diffdrive", False), ("diffdrive", True), ("mecanum", False),
                          ("ackermann", False)):
        robot = load_robot(name)
        model = derive(with_forward(robot, "contact") if contact else robot)
        module = casadi_module(model)
        truth = {f"radius_{w.name}": r * (1 + 0.01 * (-1) ** i)
                 for i, (w, r) in enumerate(zip(model.robot.driven,
                                                nominal_radii(model.robot)))}
        log = synthetic_log(model, truth, 600.0, rate=100.0, seed=1, time_offset=0.02,
                            module=module)
        start = time.perf_counter()
        cal = calibrate(model, log, Options(), module=module)
        elapsed = time.perf_counter() - start
        worst = max(worst, elapsed)
        z = max(abs(cal.estimate[u.name] - truth.get(u.name, 0.02 if u.kind == "time_offset"
                                                      else u.nominal)) / cal.stderr[u.name]
                for u in cal.unknowns)
        rows.append([f"{name}{' (contact)' if contact else ''}", f"{log.wheels.time.size:,}",
                     str(len(cal.unknowns)), str(cal.windows), str(cal.iterations),
                     f"{elapsed:.2f}", f"{elapsed / 30:.2f}", f"{z:.2f}"])
    table("Calibration of a 10-minute log at 100 Hz (synthetic; 2 s windows, then the "
          "whole-run fit), time / the 30 s budget; worst |estimate - truth| / standard error",
          ["robot", "samples", "unknowns", "windows", "iterations", "s", "/ 30 s",
           "worst z"], rows)
    targets.append(("calibration of a 10-minute 100 Hz log, worst robot, s / 30 s",
                    "<= 1", worst / 30, "the machine is loaded (compare with the other rows)"))



def fits_table(table: Callable) -> None:
    """Issue 26: after long UMBmark logs (no slip, and two levels of slip; ``SEEDS`` logs
    each), each fit's time, worst |estimate - truth| / standard error (radii, track), the
    RMS over the logs of the final position error of the calibrated odometry over a fresh
    37 m drive (arcs both ways; one straight line) computed by the simulator from exact
    wheel angles, and the mean heading drift per metre the standard errors predict."""
    import math

    import numpy as np

    from symkin.calibration import Options, calibrate, read_log
    from tests.calibration import independent_sim as sim
    from tests.calibration.test_whole_run import NOMINAL

    truth = sim.Truth()
    values = {"radius_left": truth.r_left, "radius_right": truth.r_right, "L": truth.track}
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        description = Path(folder) / "tb3.toml"
        description.write_text(NOMINAL)
        model = derive(load_robot(str(description)))
        for slip in SLIPS:
            found: dict[str, list[tuple[float, float, float, float, float]]] = {
                "windows": [], "run": []}
            for seed in range(SEEDS):
                run = sim.simulate(sim.umbmark_plan(SQUARES), truth, slip=slip, seed=seed)
                path = Path(folder) / f"umbmark_{slip}_{seed}.csv"
                sim.write_csv(path, sim.log_rows(run, truth, seed=100 + seed))
                log = read_log(str(path), model, counts_per_rev=4096)
                for fit in found:
                    start = time.perf_counter()
                    cal = calibrate(model, log, Options(fit=fit))
                    elapsed = time.perf_counter() - start
                    z = max(abs(cal.estimate[n] - v) / cal.stderr[n] for n, v in values.items())
                    radii = [cal.estimate[n] for n in values]
                    found[fit].append((elapsed, z, sim.validation_drift(truth, *radii),
                                       sim.validation_drift(truth, *radii, seed=None),
                                       math.degrees(cal.drift.heading)))
            for fit, results in found.items():
                r = np.array(results)
                rows.append([f"{slip:g}", fit, f"{r[:, 0].mean():.1f}", f"{r[:, 1].max():.2f}",
                             f"{math.sqrt(np.mean(r[:, 2]**2)) * 1e3:.1f}",
                             f"{math.sqrt(np.mean(r[:, 3]**2)) * 1e3:.1f}",
                             f"{r[:, 4].mean():.2g}"])
    table(f"Calibration fits after {SEEDS} logs of {SQUARES} UMBmark squares from the "
          "independent simulator (2,474 s at 100 Hz each): mean time, s; worst |estimate - "
          "truth| / standard error of the radii and track; RMS final position error of the "
          "calibrated odometry over a fresh 37 m drive, mm; mean predicted heading drift, "
          "deg per m (1 sigma)",
          ["slip", "fit", "s", "worst z", "37 m, arcs", "37 m, straight", "deg/m"], rows)


if __name__ == "__main__":
    def _print(title: str, header: list[str], rows: list[list[str]]) -> None:
        print(title)
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for row in rows:
            print("| " + " | ".join(row) + " |")

    import sys

    if sys.argv[1:] == ["speed"]:
        speed_table(_print, [])
    else:
        fits_table(_print)
