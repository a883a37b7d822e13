"""Beyond the paper: how much the physics numbers depend on the settings that decide them (the
sensitivity sweep of ``symkin.sweep.sensitivity``, run on a dask cluster), and how the
misaligned robot's error grows with the size of the misalignment, measured and predicted."""

from __future__ import annotations

import math
from collections.abc import Callable
from types import ModuleType

from symkin.derivation.model import KinematicModel
from symkin.paper.physics_settings import START_WORDS
from symkin.paper.referee import misalignment_cases
from symkin.paper.settings import PHYSICS_ROBOTS, Files, Models, Modules, PaperSettings
from symkin.sim import band_plots, study
from symkin.sim.trajectories import Trajectory
from symkin.sweep import sensitivity
from symkin.sweep.sensitivity import SETTING_NAMES

__all__ = ["section", "MISALIGNMENT_SIZES", "MISALIGNMENT_KINDS", "MATTERS", "NOTICEABLE"]

MISALIGNMENT_SIZES = (0.5, 1.0, 2.0, 5.0)  # deg
MISALIGNMENT_KINDS = ("toe-in", "parallel yaw")
MATTERS = 0.10  # a setting whose levels change an RMSE by this much (relative) matters
NOTICEABLE = 0.02  # below this, it barely matters


def _cell(result: sensitivity.CaseResult, setting: str) -> str:
    """The relative changes of the RMSE at the setting's levels, in the levels' order."""
    base = result.nominal.rmse
    cells = [("failed" if m.failed else f"{100 * (m.rmse - base) / base:+.1f}")
             for v, m in result.varied.items() if v.setting == setting]
    return " / ".join(cells) + " %" if cells else "-"


def _levels(setting: str) -> str:
    if setting == "rollers":
        return "/".join(str(n) for n in sensitivity.ROLLER_COUNTS)
    return "/".join(f"x{f:g}" for f in sensitivity.VARIATIONS[setting])


def _verdict(results: list[sensitivity.CaseResult]) -> str:
    """Which settings matter, from the largest relative change each makes in any case."""
    words = []
    for setting, name in SETTING_NAMES.items():
        effects = [(r.effect(setting), r.case.name) for r in results]
        effects = [(e, n) for e, n in effects if not math.isnan(e)]
        if not effects:
            continue
        effect, where = max(effects)
        rank = ("matters" if effect >= MATTERS else "moves the numbers a little"
                if effect >= NOTICEABLE else "barely matters")
        words.append((effect, f"the {name} {rank} (at most {100 * effect:.1f} %, {where})"))
    words.sort(reverse=True)
    return ("From the numbers: " + "; ".join(w for _, w in words) + f". A setting *matters* "
            f"when one of its levels changes an RMSE by {100 * MATTERS:g} % or more; below "
            f"{100 * NOTICEABLE:g} % it barely matters.")


def section(models: Models, modules: Modules, trajectories: dict[str, Trajectory],
            settings: PaperSettings, files: Files, client: object,
            contact: tuple[KinematicModel, ModuleType],
            progress: Callable[[int, int], None] | None = None) -> list[str]:
    """The sensitivity table (every Table 5 physics number, started ``settings.start``, with
    its band), the misalignment-size table and Figure 16 (into ``files``); the runs are tasks
    on ``client``'s cluster."""
    start = settings.start
    cases = [sensitivity.Case(f"{name}, {tname}", models[name], trajectory, start,
                              swedish_contact=settings.swedish_contact, dt=settings.dt)
             for name in PHYSICS_ROBOTS for tname, trajectory in trajectories.items()]
    diffdrive, circle = models["diffdrive"], trajectories["circle"]
    sizes = {(kind, size): misalignment_cases(diffdrive, math.radians(size))[kind]
             for kind in MISALIGNMENT_KINDS for size in MISALIGNMENT_SIZES}
    cases += [sensitivity.Case(f"diffdrive, circle, {kind} {size:g} deg", diffdrive, circle,
                               "moving", tuple(params.items()), dt=settings.dt, vary=False)
              for (kind, size), params in sizes.items()]
    results = sensitivity.sweep(client, cases, progress)
    varied, grown = results[:-len(sizes)], results[-len(sizes):]
    shown = [s for s in SETTING_NAMES if any(v.setting == s for r in varied for v in r.varied)]
    md = ["", "## Beyond the paper: sensitivity of the physics numbers", "",
          f"Every physics number of Table 5 (runs started {START_WORDS[start]}) run again "
          "with one setting changed at a time, everything else nominal (each robot's own "
          "settings, *Physics* above): " + ", ".join(
              f"{SETTING_NAMES[s]} {_levels(s)}" for s in shown)
          + " (rollers per wheel: the robots with roller wheels only). Each cell is the "
          "change of the position RMSE at the setting's levels, in that order; *band* is the "
          f"smallest and the largest RMSE over all of them. {len(varied)} numbers, "
          f"{sum(1 + len(r.varied) for r in varied)} MuJoCo runs, as tasks on a dask "
          "cluster (`--workers`, `--scheduler`).", "",
          "| robot | trajectory | physics RMSE [m] | band [m] | "
          + " | ".join(f"{SETTING_NAMES[s]} ({_levels(s)})" for s in shown) + " |",
          "|---|---|---|---|" + "---|" * len(shown)]
    for r in varied:
        name, tname = r.case.name.split(", ")
        lo, hi = r.band()
        md.append(f"| {name} | {tname} | {r.nominal.rmse:.3e} | {lo:.3e} - {hi:.3e} | "
                  + " | ".join(_cell(r, s) for s in shown) + " |")
    md += ["", _verdict(varied)]
    model, module = contact
    rows, growth = [], {kind: {"physics": [], "contact model": [], "paper model": []}
                        for kind in MISALIGNMENT_KINDS}
    for ((kind, size), params), r in zip(sizes.items(), grown):
        predicted = {
            "contact model": study.run_trajectory(model, module, circle, settings.dt, "exact",
                                                  params, {}),
            "paper model": study.run_trajectory(diffdrive, modules["diffdrive"], circle,
                                                settings.dt, "exact", params, {})}
        rmse = {k: float(run.metrics()["rmse"]) for k, run in predicted.items()}
        growth[kind]["physics"].append(r.nominal.rmse)
        for k, v in rmse.items():
            growth[kind][k].append(max(v, 1e-6))  # a log axis
        rows.append(f"| {kind} | {size:g} | {r.nominal.rmse:.3e} | {r.nominal.cross_track:.3e} "
                    f"| {rmse['contact model']:.3e} | {rmse['paper model']:.3e} |")
    md += ["", "**Misalignment size.** The differential drive on the circle with both wheels "
           "misaligned by the same angle, toe-in (the fronts turned towards the centre line) or "
           "parallel yaw (both turned counter-clockwise), unknown to the commands; physics "
           "started moving (the kinematics alone); the predictions are the kinematic models "
           "integrated exactly (the contact model, in which the misaligned wheels slip "
           "sideways, and the paper model, which keeps their nominal no-slip constraint).", "",
           "| case | misalignment [deg] | physics RMSE [m] | physics cross-track [m] | "
           "contact model RMSE [m] | paper model RMSE [m] |", "|---|---|---|---|---|---|",
           *rows]
    files["fig16_sensitivity.png"] = band_plots.plot_sensitivity(
        "Figure 16: sensitivity of the physics RMSE to the settings, and to misalignment",
        [(r.case.name, {SETTING_NAMES[s]: _range(r, s) for s in shown
                        if any(v.setting == s for v in r.varied)}) for r in varied],
        [SETTING_NAMES[s] for s in shown], growth, MISALIGNMENT_SIZES)
    md += ["", "![Figure 16](fig16_sensitivity.png)",
           "*Figure 16. Left: for every physics number of Table 5, the range of its change "
           "when one setting moves over its levels (one bar per setting). Right: the position "
           "RMSE of the misaligned differential drive against the size of the misalignment, "
           "measured in MuJoCo and predicted by the two kinematic models"
           + (" (the paper model predicts the same for both kinds: its lines coincide)"
              if _coincide(growth, "paper model") else "") + ".*"]
    return md


def _range(result: sensitivity.CaseResult, setting: str) -> tuple[float, float]:
    """The lowest and highest relative change (%) of the RMSE over the setting's levels and
    the nominal (0)."""
    base = result.nominal.rmse
    changes = [100 * (m.rmse - base) / base for v, m in result.varied.items()
               if v.setting == setting and not m.failed]
    return min([0.0, *changes]), max([0.0, *changes])


def _coincide(growth: dict[str, dict[str, list[float]]], source: str) -> bool:
    """Whether ``source`` predicts the same RMSE (to 1e-6, relative) for every kind."""
    lines = [growth[kind][source] for kind in growth]
    return all(abs(a - b) <= 1e-6 * max(abs(a), abs(b))
               for line in lines[1:] for a, b in zip(lines[0], line))
