"""Beyond the paper: the physics runs as the referee of the misaligned kinematic models
(the paper model against the contact model), on the circle and on a straight run; then the
skid-steer section."""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.paper import numbers, referee, skid_steer, variants
from symkin.paper.settings import REFEREE_ANGLE, Models, Modules, PaperSettings
from symkin.sim import study
from symkin.sim.trajectories import Trajectory


def section(models: Models, modules: Modules, trajectory: Trajectory,
             settings: PaperSettings) -> list[str]:
    """Beyond the paper: the physics runs as the referee of the misaligned models, the
    paper (ideal) model against the contact model; then skid-steer turning."""
    angle = REFEREE_ANGLE
    d_left, d_right = settings.misalignment
    md = ["", "## Beyond the paper: which kinematic model to trust with misaligned wheels", "",
          f"The sign of a misalignment matters physically: with every wheel turned by "
          f"{math.degrees(angle):g} deg, toe-in (each wheel's front towards the x axis) and "
          "toe-out make the wheels fight and scrub, a parallel yaw (all counter-clockwise) "
          "turns the direction the robot rolls. Each case: the robot built with the "
          "misalignment in MuJoCo, commanded open loop with the nominal IK along the circle "
          "(the misalignment unknown to the controller, as on a real robot), every run "
          "started moving at the reference's initial twist. *Effect*: what "
          "the misalignment does physically, the position RMSE [m] between the misaligned and "
          "the nominal physics runs (what the engine does to every run cancels). *Model "
          "error*: the RMSE between the effect the kinematic model with the misalignment "
          "predicts (its misaligned run minus its nominal run, both integrated exactly) and "
          "the physical effect; *explained*: 1 - model error / effect (1: the model predicts "
          "the effect, 0: it predicts none of it, negative: worse than none). The paper model "
          "first, then the contact-consistent model (`forward = \"contact\"`, lateral_weight "
          "= 1: least squares over every wheel's contact-velocity residual at its actual, "
          "misaligned angle), fed the same commands.", "",
          "| robot | case | misalignment [deg] | physics vs ideal | effect | model error | "
          "explained | contact model error | contact model explained |",
          "|---|---|---|---|---|---|---|---|---|"]
    table6 = {"diffdrive": {f"Table 6 ({math.degrees(d_left):+g}, {math.degrees(d_right):+g})":
                            {"delta_left": d_left, "delta_right": d_right}}}
    explained: dict[str, list[tuple[str, float]]] = {}
    contact_explained: dict[str, list[tuple[str, float]]] = {}
    contacts = {}
    circle_runs: dict[str, tuple[study.Run, ...]] = {}  # diffdrive: physics, contact, paper
    for name in ("diffdrive", "mecanum"):
        contacts[name] = variants.derived(models[name].robot, "contact")
        for row in referee.referee(models[name], modules[name], trajectory, angle, settings.dt,
                                   table6.get(name), contact=contacts[name]):
            deltas = ", ".join(f"{math.degrees(v):+g}" for v in row.misalignment.values())
            md.append(f"| {name} | {row.case} | {deltas} | {row.physics_vs_ideal:.3e} | "
                      f"{row.effect:.3e} | {row.model_error:.3e} | {row.explained:.2f} | "
                      f"{row.contact_error:.3e} | {numbers.share(row.contact_explained)} |")
            explained.setdefault(name, []).append((row.case, row.explained))
            contact_explained.setdefault(name, []).append((row.case, row.contact_explained))
            if name == "diffdrive" and row.case in referee.SIGN_CASES:
                circle_runs[row.case] = (row.physics, row.contact_prediction, row.prediction)
    verdicts = []
    for name, cases in explained.items():
        good = [c for c, e in cases if e >= 0.8]
        bad = [c for c, e in cases if e < 0.8]
        verdicts.append(f"{name}: the current model predicts "
                        + (f"the effect of {', '.join(good)}" if good else "none of the effects")
                        + (f" but not of {', '.join(bad)}" if good and bad else "")
                        + ".")
    better = {name: [c for (c, e), (_, k) in zip(explained[name], contact_explained[name])
                     if k > e] for name in explained}
    worse = {name: [c for (c, e), (_, k) in zip(explained[name], contact_explained[name])
                    if k < e] for name in explained}
    contact_verdicts = [
        f"{name}: the contact model explains more of the effect than the paper model in "
        f"{len(better[name])} of {len(explained[name])} cases"
        + (f" ({', '.join(better[name])})" if better[name] else "")
        + (f" and less in {', '.join(worse[name])}" if worse[name] else "")
        + (" (it is the paper model here: Swedish wheels have no sliding rows, and their "
           "rolling rows are at the actual angles in both)"
           if not better[name] and not worse[name] else "") + "."
        for name in explained]
    offsets = {case: tuple(_path_offsets(run) for run in runs)
               for case, runs in circle_runs.items()}
    along = "; ".join(
        f"{case}: physics {1000 * o[0][0]:+.0f} mm along, {1000 * o[0][1]:+.0f} mm across, "
        f"the contact model {1000 * o[1][0]:+.0f} and {1000 * o[1][1]:+.0f} mm, the paper "
        f"model {1000 * o[2][0]:+.0f} and {1000 * o[2][1]:+.0f} mm"
        for case, o in offsets.items())
    md += ["", " ".join(verdicts) + " For fixed wheels the model takes Sigma from the "
           "nominal wheels, so a misalignment enters its FK only through cos(delta) "
           f"({100 * (1 - math.cos(angle)):.2g} % for {math.degrees(angle):g} deg) while the "
           "robot physically scrubs or drifts; a Swedish wheel's "
           "rolling row carries the misalignment to first order, which is why a parallel "
           "yaw of the mecanum wheels is predicted, but the rollers' fight under toe-in and "
           "toe-out is not.", "",
           " ".join(contact_verdicts) + " Along the circle neither model matches the "
           "physics run well. Half way round (t = T/2), the differential drive's offset from "
           "the reference, along the path (positive: ahead) and across it (positive: "
           f"outwards), is {along}. With toe-in and toe-out the wheels fight with saturated, "
           "sliding friction while the robot is pulled round the circle: a dynamic effect "
           "(the contact model is kinematic: each wheel's residual weighed like a viscous "
           "contact, no inertia). What the contact model does get is what the misalignment "
           "does to the rolling direction, as the straight run shows:"]
    md += _straight_table(models["diffdrive"], modules["diffdrive"], contacts["diffdrive"],
                          angle, settings.dt)
    md += skid_steer.section(settings.dt)
    return md


def _path_offsets(run: study.Run) -> tuple[float, float]:
    """A run's offset [m] from its circular reference half way through: along the path
    (positive: ahead, the angle about the circle's centre times its radius) and across it
    (positive: outside the circle)."""
    centre = np.mean(run.reference[:, :2], axis=0)
    k = (len(run.times) - 1) // 2
    p, r = run.poses[k, :2] - centre, run.reference[k, :2] - centre
    radius = float(np.hypot(*r))
    turn = math.atan2(r[0] * p[1] - r[1] * p[0], float(r @ p))
    direction = math.copysign(1.0, float(run.reference[-1, 2] - run.reference[0, 2]))
    return direction * turn * radius, float(np.hypot(*p)) - radius


def _straight_table(model: KinematicModel, module: ModuleType,
                    contact: tuple[KinematicModel, ModuleType], angle: float, dt: float
                    ) -> list[str]:
    """The differential drive's sign cases on a straight run: final pose in physics and
    under both models."""
    speed, duration = 0.5, 10.0
    rows = referee.straight_runs(model, module, contact, angle, speed, duration, dt)
    md = ["", f"**Straight run.** The differential drive commanded straight ahead at {speed:g} "
          f"m/s for {duration:g} s (the nominal IK, {numbers.short(speed * duration)} m), "
          f"each sign case at {math.degrees(angle):g} deg: the final pose, x and the lateral "
          "drift y [m], heading theta [rad], in physics and under both models (exact arcs).", "",
          "| case | x, physics | x, paper model | x, contact model | y, physics | "
          "y, paper model | y, contact model | theta, physics | theta, paper model | "
          "theta, contact model |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r.case} | " + " | ".join(
            f"{float(run[k]):.5f}" if k == 0 else numbers.metres(run[k])
            for k in range(3) for run in (r.physics, r.ideal, r.contact)) + " |")
    nominal = rows[0].physics
    cases = {r.case: r for r in rows[1:]}
    drift = cases["parallel yaw"]
    scrub = cases["toe-in"]
    # the physics distance relative to the nominal run's (the engine's own offset cancels)
    loss = scrub.physics[0] / nominal[0] - 1.0
    commanded = speed * duration
    # which model is closer to physics, in x (relative to the nominal runs) and y
    relative = [referee.StraightRow(r.case, r.misalignment,
                                    r.physics * np.array([commanded / nominal[0], 1, 1]),
                                    r.ideal, r.contact) for r in rows[1:]]
    closer = {k: [r.closer(k) for r in relative] for k in (0, 1)}
    heading = max(abs(float(r.physics[2])) for r in rows)
    md += ["", f"A parallel yaw rolls the robot along the turned wheels: physics drifts "
           f"{numbers.metres(drift.physics[1])} m to the left, the contact model "
           f"{numbers.metres(drift.contact[1])} m ({commanded:g} m x sin "
           f"{math.degrees(angle):g} deg = {numbers.metres(commanded * math.sin(angle))} m), "
           f"the paper model {numbers.metres(drift.ideal[1])} m. Toe-in and toe-out do not drift "
           "(the wheels' sideways pushes cancel) but cost distance: physics covers "
           f"{100 * loss:+.2f} % against the nominal run, the contact model "
           f"{100 * (scrub.contact[0] / commanded - 1):+.2f} % (v cos delta: the wheels' "
           f"rolling rows), the paper model {100 * (scrub.ideal[0] / commanded - 1):+.2f} % "
           "(v / cos delta: the IK's correction read backwards). Closer to physics (x against "
           f"the nominal run): in x the contact model in {closer[0].count('contact')} of "
           f"{len(relative)} cases (the paper model in {closer[0].count('ideal')}), in y the "
           f"contact model in {closer[1].count('contact')} (the paper model in "
           f"{closer[1].count('ideal')}, the rest ties at 0); the physics heading stays "
           f"within {heading:.1e} rad of 0, as both models' (the cases are symmetric)."]
    return md
