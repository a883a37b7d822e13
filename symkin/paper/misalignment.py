"""Section 5.3, wheel misalignment: Table 6 and Figure 15 under the paper model with, beside the
paper's cos delta correction and the misalignment neglected, the consistent case (the
misalignment modelled by the contact model and inverted, at the crab heading); Table 6c: the
paper's cases under the contact model."""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.paper import numbers
from symkin.paper.physics_settings import START_WORDS, simulator
from symkin.paper.settings import Files, Findings, Models, Modules, PaperSettings
from symkin.sim import plots, study
from symkin.sim.plots import Curve, Panel
from symkin.sim.study import STARTS
from symkin.sim.trajectories import Trajectory

INVERTED = "misalignment modelled by the contact model, inverted"  # Table 6's last row


def section(models: Models, modules: Modules, trajectory: Trajectory,
            settings: PaperSettings, files: Files,
            contact: tuple[KinematicModel, ModuleType] | None = None,
            inverted: tuple[KinematicModel, ModuleType] | None = None,
            findings: Findings | None = None) -> list[str]:
    """Section 5.3: what misalignment means in the model, Table 6 and Figure 15 (the paper
    model); with ``inverted`` (the differential drive under the contact model with its
    contact inverse, and its module) Table 6's consistent case: the contact IK at the true
    delta along the crab heading, started at it, kinematic (the contact model) and physics;
    with ``contact`` (the contact model with the rolling IK, Table 6's commands) Table 6c:
    the paper's cases under the contact model. Table 6's RMSEs go into ``findings``
    ("table6/<case>/<kinematic, rest or moving>")."""
    d_left, d_right = settings.misalignment
    true = {"delta_left": d_left, "delta_right": d_right}
    model, mod = models["diffdrive"], modules["diffdrive"]
    dt = settings.dt
    # case -> (the simulated robot's parameters, the IK's parameters)
    setups = {
        "nominal mounting": (None, None),
        "misalignment modelled in the IK": (true, None),
        "misalignment present, neglected in the IK": (true, {}),
    }
    cases = {label: study.run_trajectory(model, mod, trajectory, dt, "euler", *setup)
             for label, setup in setups.items()}
    simulate = simulator(settings)
    by_start = {start: {label: study.run_trajectory_in(simulate, model, mod, trajectory, dt,
                                                       *setup, start=start)
                        for label, setup in setups.items()} for start in STARTS}
    physics = dict(by_start[settings.start])  # Table 6c, the figure and its data
    contact_cases = {} if contact is None else {
        label: study.run_trajectory(*contact, trajectory, dt, "euler", *setup)
        for label, setup in setups.items()}
    consistent = {} if inverted is None else {
        "kinematic": study.run_trajectory(*inverted, trajectory, dt, "euler", true),
        "physics": study.run_trajectory_in(simulate, *inverted, trajectory, dt, true,
                                           start=settings.start)}
    if consistent:  # Table 6's RMSE columns of both starts
        other = settings.other_start
        by_start[settings.start][INVERTED] = consistent["physics"]
        by_start[other][INVERTED] = study.run_trajectory_in(simulate, *inverted, trajectory,
                                                            dt, true, start=other)
    ik = [f"{s.name} = {sp.sstr(e)}" for s, e in zip(model.speeds, model.ik.expanded())]
    fk = [f"{s} = {sp.sstr(e)}" for s, e in zip(
        model.twist, sp.Matrix(model.jsharp.expanded()) * sp.Matrix(model.speeds))]
    sigma = sp.sstr(model.sigma.tolist())
    md = ["", "## 5.3 Wheel misalignment", "",
          f"Differential drive on the circle; mounting misalignments delta_L = "
          f"{math.degrees(d_left):g} deg and delta_R = {math.degrees(d_right):g} deg "
          "(exaggerated on purpose, as in the paper) in the simulated robot, and either "
          "modelled in the IK that computes the commands or neglected (nominal IK).", "",
          "**What misalignment means in the model.** A wheel's misalignment delta is added "
          "to its axle angle, beta -> beta + delta (rad). A positive delta turns the "
          "wheel counter-clockwise seen from above: with delta_L = "
          f"{math.degrees(d_left):+g} deg and delta_R = {math.degrees(d_right):+g} deg "
          f"{_pointing(d_left, d_right)} (Figure 15, right: nominal mounting dashed). The "
          "misalignment enters the rolling rows J, so the IK with the "
          f"misalignment modelled (the paper's local IK of Section 5.3) is `{'`, `'.join(ik)}`. "
          "The admissible motions Sigma keep the fixed wheels' no-sideways-slip constraints "
          f"at their nominal mounting, Sigma = {sigma} (vy = 0): exactly misaligned fixed "
          "wheels would over-constrain the body (a real robot resolves the conflict by "
          "slip). The simulated robot's FK is then J# = Sigma (J Sigma)^-1: "
          f"`{'`, `'.join(fk)}`: each wheel drives the body as if its speed were v / cos(delta) "
          "along x; its sideways component is the slip the ideal model leaves out. Modelled, "
          "the IK's cos(delta) cancels it; neglected, each side runs 1/cos(delta) too fast "
          f"({1 / math.cos(d_left):.5f} and {1 / math.cos(d_right):.5f}), and the unequal "
          "factors turn the robot off the circle.", "",
          "**Table 6.** Position RMSE [m] of the misalignment cases: the kinematic model "
          "integrated with Euler, and the robot built with the same misalignment in MuJoCo, "
          "both fed the same open-loop commands; the physics runs started "
          f"{START_WORDS['rest']} and {START_WORDS['moving']}, the other physics columns "
          f"of the runs started {START_WORDS[settings.start]}."
          + ("" if inverted is None else _inverted_caption(inverted, trajectory, true)),
          "",
          "| case | kinematic | physics from rest | physics moving | final error, kinematic "
          "[m] | final error, physics [m] | cross-track, kinematic [m] | cross-track, physics "
          "[m] | heading, kinematic [deg] | heading, physics [deg] |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    rmse = {}
    rows = list(cases.items()) + ([(INVERTED, consistent["kinematic"])] if consistent else [])
    for label, run in rows:
        other = consistent["physics"] if label == INVERTED else physics[label]
        m, p = run.metrics(), other.metrics()
        if label != INVERTED:  # the verdict's: physics started moving (see _verdict)
            rmse[label] = (float(m["rmse"]),
                           float(by_start["moving"][label].metrics()["rmse"]))
        starts = " | ".join(f"{float(by_start[k][label].metrics()['rmse']):.3e}"
                            for k in STARTS)
        if findings is not None:
            findings[f"table6/{label}/kinematic"] = float(m["rmse"])
            findings.update({f"table6/{label}/{k}": float(by_start[k][label].metrics()["rmse"])
                             for k in STARTS})
        md.append(f"| {label} | {float(m['rmse']):.3e} | {starts} | "
                  f"{float(m['final']):.3e} | {float(p['final']):.3e} | "
                  + _path_columns(run, other) + " |")
    moving = {} if not consistent else {"kinematic": consistent["kinematic"],
                                        "physics": by_start["moving"][INVERTED]}
    md += ["", *_verdict(rmse, moving, _drift(
        (d_left, d_right), physics["misalignment present, neglected in the IK"]))]
    reference = cases["nominal mounting"]
    robot = plots.footprint(model, true)
    panels = []
    for title, runs, extra in (("kinematic", cases, consistent.get("kinematic")),
                               ("physics (MuJoCo)", physics, consistent.get("physics"))):
        curves = [Curve("ideal", reference.reference, reference.times)] + [
            Curve(label, run.poses, run.times) for label, run in runs.items()]
        if extra is not None:
            curves.append(Curve(INVERTED, extra.poses, extra.times))
        panels.append(Panel(title, curves, robot,
                            robot_on="misalignment present, neglected in the IK",
                            layout=runs is physics))
    files["fig15_misalignment.png"] = plots.plot_panels(
        "Figure 15: differential drive, circle, wheel misalignment", panels, footprints=3)
    keys = ("nominal", "modelled", "neglected")
    files["fig15_misalignment.csv"] = study.csv_text(
        ["t", "ideal_x", "ideal_y", "ideal_theta",
         *[f"{key}_{c}" for key in keys for c in ("x", "y", "theta")],
         *[f"physics_{key}_{c}" for key in keys for c in ("x", "y", "theta")],
         *[f"contact_{key}_{c}" for key in keys if contact_cases for c in ("x", "y", "theta")],
         *[f"{key}_inverted_{c}" for key in consistent for c in ("x", "y", "theta")]],
        [reference.times, *[reference.reference[:, k] for k in range(3)],
         *[run.poses[:, k] for run in cases.values() for k in range(3)],
         *[run.poses[:, k] for run in physics.values() for k in range(3)],
         *[run.poses[:, k] for run in contact_cases.values() for k in range(3)],
         *[run.poses[:, k] for run in consistent.values() for k in range(3)]])
    md += ["", "![Figure 15](fig15_misalignment.png)",
           "*Figure 15. Left: the kinematic runs; right: the same cases in MuJoCo. In each, "
           "the ideal path (black, dashed) and the cases (nominal mounting: wide blue "
           "band; misalignment modelled (cos delta): orange circles; neglected: green "
           "triangles"
           + ("; modelled by the contact model, inverted: red squares" if consistent else "")
           + f"), the misaligned robot (wheels at {math.degrees(d_left):+g} and "
           f"{math.degrees(d_right):+g} deg) drawn along the neglected "
           "case; under each, the position errors over time. Data: columns nominal_*, "
           "modelled_*, neglected_* (kinematic, paper model), physics_* "
           + ("and contact_* (kinematic, contact model: Table 6c) " if contact_cases else "")
           + ("and kinematic_inverted_* (contact model), physics_inverted_* "
              if consistent else "")
           + "of `fig15_misalignment.csv`.*"]
    if contact is not None:
        md += _misalignment_contact(contact[0], cases, physics, contact_cases, consistent)
    return md


def _inverted_caption(inverted: tuple[KinematicModel, ModuleType], trajectory: Trajectory,
                      true: dict[str, float]) -> str:
    """What Table 6's last row runs: the contact IK at the true delta along the crab
    heading (its angle at t = 0), started at it."""
    model, module = inverted
    crabbed = study.commanded_trajectory(model, module, trajectory, true)
    crab = float(trajectory.state(0.0)[0][2] - crabbed.state(0.0)[0][2])
    return (f" The last row is the consistent case: the differential drive described with "
            f"forward = \"contact\" (lateral_weight = 1, as Table 6c), its contact inverse "
            f"u = K^+ xi evaluated at the true delta, along the circle with the heading "
            f"offset from the tangent by the crab angle {math.degrees(crab):.2f} deg (the angle "
            "between the body's velocity and its x axis that the contact model predicts for "
            "this turn), started at that heading; its kinematic column integrates the contact "
            "model, its physics column is MuJoCo fed these commands.")


def _path_columns(kinematic: study.Run, physics: study.Run) -> str:
    """Table 6's cross-track RMSE (m) and heading RMSE (deg) cells, kinematic then physics."""
    k, p = kinematic.path_metrics(), physics.path_metrics()
    return (f"{float(k['cross_track']):.3e} | {float(p['cross_track']):.3e} | "
            f"{math.degrees(float(k['heading'])):.3g} | "
            f"{math.degrees(float(p['heading'])):.3g}")


def _pointing(d_left: float, d_right: float) -> str:
    """Where the misaligned wheels point, in words."""
    def side(d: float) -> str:
        return "to the left of" if d > 0 else "to the right of" if d < 0 else "along"

    if side(d_left) == side(d_right):
        return f"both wheels point {side(d_left)} straight ahead"
    return (f"the left wheel points {side(d_left)} straight ahead and the right one "
            f"{side(d_right)} it")


def _drift(deltas: tuple[float, float], run: study.Run) -> str:
    """Which way the misaligned wheels point and which way the physics run drifts (its final
    y, m), in words."""
    turned = ("both wheels turned to the left" if min(deltas) > 0 else
              "both wheels turned to the right" if max(deltas) < 0 else
              "the wheels turned opposite ways")
    side = "left" if run.poses[-1, 1] > 0 else "right"
    return f"{turned} make the robot drift to the {side}, final y = " \
        f"{numbers.metres(run.poses[-1, 1])} m"


def _verdict(rmse: dict[str, tuple[float, float]], consistent: dict[str, study.Run],
             drift: str) -> list[str]:
    """Table 6's finding, recomputed from its numbers (kinematic, physics RMSE by case; the
    physics runs started moving: from rest, the lag while the robot accelerates would hide
    what the misalignment does)."""
    nominal, modelled, neglected = rmse.values()
    ratio, ratio_physics = neglected[0] / modelled[0], neglected[1] / modelled[1]
    holds = ratio_physics > 2.0 and modelled[1] < 2.0 * nominal[1]
    text = (f"Neglecting the misalignment multiplies the kinematic RMSE by {ratio:.1f}; "
            "modelled (cos delta), it is the ideal-mounting error. That kinematic result holds "
            "by construction: the IK and the FK that integrates its commands come from the "
            "same idealised model (J and J# = Sigma (J Sigma)^-1 at the same delta), so "
            "FK(IK(xi)) = xi whatever delta is, and the row measures the integration only. "
            "In physics (the runs started moving: from rest, the lag while the robot "
            "accelerates would hide what the misalignment does) the factor is "
            f"{ratio_physics:.1f} (modelled {modelled[1]:.3e} m, "
            f"neglected {neglected[1]:.3e} m, nominal mounting {nominal[1]:.3e} m): the "
            "paper's finding " + ("holds in physics too." if holds else
                                  "does not hold in physics: with the cos delta correction "
                                  "the error is "
                                  + ("lower" if modelled[1] < neglected[1] else "higher")
                                  + " than neglected and far from the ideal-mounting error, "
                                  "because the correction leaves out the sideways slip that "
                                  "misaligned fixed wheels force on the body; the physics run "
                                  f"has it ({drift})."))
    if not consistent:
        return [text]
    kinematic = float(consistent["kinematic"].metrics()["rmse"])
    physics = float(consistent["physics"].metrics()["rmse"])
    removes = physics < 2.0 * nominal[1]
    best = physics < min(modelled[1], neglected[1])
    text += (f" Modelled by the contact model and inverted, the kinematic RMSE is "
             f"{kinematic:.3e} m (under the contact model, {kinematic / nominal[0]:.2f} times "
             "the ideal-mounting run's: IK and FK come from the same contact model too, so this "
             "shows only that the crab heading makes the reference achievable), and in physics "
             f"{physics:.3e} m: {neglected[1] / physics:.1f} times less than neglected and "
             f"{modelled[1] / physics:.1f} times less than the cos delta correction"
             + ("" if best else " (not the smallest physics error of the three)")
             + (", within twice the ideal-mounting error." if removes else
                f", but still {physics / nominal[1]:.1f} times the ideal-mounting error "
                f"{nominal[1]:.3e} m.")
             + " On this robot, this circle and this misalignment, "
             + ("modelling the misalignment pays in physics only when the inverted model "
                "includes the sideways slip." if best and not holds else
                "the numbers are as the table shows."))
    return [text]


def _contact_fk(model: KinematicModel) -> list[str]:
    """The contact model's FK xi = J# u at lateral_weight = 1, as text (sin^2 = 1 - cos^2 of
    the misalignments, cancelled and factored: the short form of its expanded entries)."""
    weight = model.robot.lateral_weight
    squares = {sp.sin(d) ** 2: 1 - sp.cos(d) ** 2 for d in model.robot.misalignments}
    fk = sp.Matrix(model.jsharp.expanded()) * sp.Matrix(model.speeds)
    return [f"{s} = {sp.sstr(sp.factor(sp.cancel(e.xreplace({weight: 1}).xreplace(squares))))}"
            for s, e in zip(model.twist, fk)]


def _misalignment_contact(model: KinematicModel, cases: dict[str, study.Run],
                          physics: dict[str, study.Run], contact: dict[str, study.Run],
                          consistent: dict[str, study.Run]) -> list[str]:
    """Table 6c: the cases of Table 6 under the contact model, against the physics runs."""
    def versus(run: study.Run, other: study.Run) -> float:
        return float(np.sqrt(np.mean(study.position_errors(run.poses, other.poses) ** 2)))

    md = ["", f"**Table 6c.** The cases of Table 6 under the contact model (`--model "
          f"contact`: the differential drive with forward = \"contact\", lateral_weight = "
          "1): every wheel's rolling and sliding rows at its actual, misaligned angle, the body "
          "twist the least-squares fit of the contact-point velocities, "
          f"`{'`, `'.join(_contact_fk(model))}`. The commands are those of Table 6's first "
          "three rows (the rolling IK u = J xi, `--ik rolling`, the same in both models; the "
          "contact model's own inverse is Table 6's last row), the physics column is Table "
          "6's. *Model vs physics*: "
          "the position RMSE [m] between the kinematic and the physics run of a case (the "
          "model's prediction error), under each model; *final y*: the lateral position at "
          "the end (the circle ends at y = 0).", "",
          "| case | kinematic, contact model | physics | final error, contact model [m] | "
          "final y, contact model [m] | final y, paper model [m] | final y, physics [m] | "
          "contact model vs physics | paper model vs physics |",
          "|---|---|---|---|---|---|---|---|---|"]
    rmse = {}
    for label, run in contact.items():
        m, p = run.metrics(), physics[label].metrics()
        rmse[label] = float(m["rmse"])
        md.append(f"| {label} | {float(m['rmse']):.3e} | {float(p['rmse']):.3e} | "
                  f"{float(m['final']):.3e} | {numbers.metres(run.poses[-1, 1])} | "
                  f"{numbers.metres(cases[label].poses[-1, 1])} | "
                  f"{numbers.metres(physics[label].poses[-1, 1])} | "
                  f"{versus(run, physics[label]):.3e} | "
                  f"{versus(cases[label], physics[label]):.3e} |")
    nominal, modelled, neglected = (rmse[k] for k in contact)
    misaligned = list(contact)[1:]  # the cases after nominal mounting
    better = [label for label in misaligned
              if versus(contact[label], physics[label]) < versus(cases[label], physics[label])]
    left = [label for label in misaligned if contact[label].poses[-1, 1] > 1e-6
            and physics[label].poses[-1, 1] > 1e-6]
    removes = modelled < 2.0 * nominal
    md += ["", "Under the contact model the paper's correction " + (
        "removes the error too: modelled in the rolling IK, the misalignment leaves "
        f"an RMSE of {modelled:.3e} m (nominal mounting {nominal:.3e} m; neglected "
        f"{neglected:.3e} m)." if removes else
        f"does not remove the error: modelled in the rolling IK (cos delta), the "
        f"misalignment leaves an RMSE of "
        f"{modelled:.3e} m, {modelled / nominal:.1f} times the ideal-mounting error (neglected: "
        f"{neglected:.3e} m). The rolling IK corrects only the rolling rows (each wheel's speed "
        "for its turned plane); the sliding rows of the turned wheels still push the body "
        "sideways, and no wheel speeds cancel that at the tangent heading: the two wheel "
        "speeds reach a plane of body twists that holds the sideways-free twists of a single "
        "turning radius only."
        + ("" if not consistent else
           " The contact model's inverse turns the heading instead, by the crab angle, so that "
           "the sideways velocity it predicts lies along the path: Table 6's last row, "
           f"{float(consistent['kinematic'].metrics()['rmse']):.3e} m under the contact "
           "model.")) + (
        f" With nominal mounting both models are the same run. With the misalignment, the "
        f"contact model is closer to the physics run than the paper model in {len(better)} "
        f"of the {len(misaligned)} cases" + (f" ({'; '.join(better)})" if better else "")
        + (f"; like the physics run, it ends to the left of the start (final y > 0) in "
           f"{len(left)} of them, while the paper model has no sideways velocity at all "
           "(vy = 0)." if left else "."))]
    return md
