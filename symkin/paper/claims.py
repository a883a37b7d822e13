"""The paper's claims of Section 5, each quoted briefly, with symkin's numbers and a verdict
(holds, does not hold, cannot be tested) computed from the findings of the other sections.

The paper's words become thresholds, stated in the report: "significantly larger" is at least
``SIGNIFICANT`` times, "increase substantially" at least ``SUBSTANTIAL`` more, "comparable"
within ``COMPARABLE``, a shape reproduced when the cross-track RMS stays under ``SHAPE`` of the
figure eight's height.
"""

from __future__ import annotations

from symkin.paper.physics_settings import START_WORDS
from symkin.paper.settings import PHYSICS_ROBOTS, ROBOTS, Findings, PaperSettings
from symkin.sim.study import STARTS
from symkin.sim.trajectories import Trajectory

__all__ = ["section", "SIGNIFICANT", "SUBSTANTIAL", "COMPARABLE", "SHAPE"]

SIGNIFICANT = 2.0  # "significantly larger": at least twice
SUBSTANTIAL = 0.25  # "increase substantially": by a quarter or more
COMPARABLE = 0.10  # "comparable": within 10 %
SHAPE = 0.10  # the lemniscate's shape kept: cross-track RMS below a tenth of its height b

NEGLECTED = "misalignment present, neglected in the IK"
MODELLED = "misalignment modelled in the IK"
NOMINAL = "nominal mounting"


def _verdict(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def _mm(value: float) -> str:
    return f"{1000 * value:.3g} mm"


def section(findings: Findings, trajectories: dict[str, Trajectory],
            settings: PaperSettings) -> list[str]:
    """The claims table, from ``findings`` (filled by open_loop, misalignment and swedish)."""
    f = findings
    start = settings.start
    runs = [(n, t) for n in PHYSICS_ROBOTS for t in trajectories]
    rows = []

    ratios = {s: [f[f"{n}/{t}/{s}"] / f[f"{n}/{t}/euler"] for n, t in runs] for s in STARTS}
    above = {s: sum(r >= SIGNIFICANT for r in ratios[s]) for s in STARTS}
    rows.append(("5.2", "significantly larger deviations are observed in the [physics] "
                 "simulations",
                 "; ".join(f"physics / kinematic RMSE {min(ratios[s]):.2g}-{max(ratios[s]):.2g} "
                           f"started {START_WORDS[s]} ({above[s]} of {len(runs)} at least "
                           f"x{SIGNIFICANT:g})" for s in STARTS),
                 "; ".join(f"{_verdict(above[s] == len(runs))} started {START_WORDS[s]}"
                           for s in STARTS)))

    circle = [f[f"{n}/circle/exact"] / f[f"{n}/circle/euler"] for n in ROBOTS]
    rows.append(("5.2", "the errors between the ideal and kinematic trajectories remain small "
                 "and are primarily attributed to numerical integration effects",
                 f"circle: Euler {_mm(f['diffdrive/circle/euler'])}, the exact arc leaves "
                 f"{max(circle):.1e} of it; lemniscate: Euler "
                 f"{_mm(f['diffdrive/lemniscate/euler'])}, exact arc "
                 f"{_mm(f['diffdrive/lemniscate/exact'])} (the hold of the commands)",
                 _verdict(max(circle) < 0.01)))

    kinematic = f["diffdrive/lemniscate/euler"] / f["diffdrive/circle/euler"] - 1
    grown = [n for n in PHYSICS_ROBOTS
             if f[f"{n}/lemniscate/{start}"] >= (1 + SUBSTANTIAL) * f[f"{n}/circle/{start}"]]
    rows.append(("5.2", "for the lemniscate trajectory, the RMSE values increase substantially "
                 "in both kinematic and realistic simulations",
                 f"kinematic {_mm(f['diffdrive/circle/euler'])} -> "
                 f"{_mm(f['diffdrive/lemniscate/euler'])} ({100 * kinematic:+.0f} %); physics "
                 f"(started {START_WORDS[start]}) by {100 * SUBSTANTIAL:g} % or more for "
                 f"{len(grown)} of {len(PHYSICS_ROBOTS)} robots"
                 + (f" ({', '.join(grown)})" if grown else ""),
                 f"kinematic: {_verdict(kinematic >= SUBSTANTIAL)}; physics: "
                 f"{_verdict(len(grown) == len(PHYSICS_ROBOTS))}"))

    deform = {n: f[f"{n}/lemniscate/{start}"] for n in ROBOTS}
    worst = max(deform, key=deform.get)
    rows.append(("5.2", "in the Ackermann platform, the more pronounced trajectory deformation "
                 "[on the lemniscate]",
                 "physics RMSE on the lemniscate (started " + START_WORDS[start] + "): "
                 + ", ".join(f"{n} {_mm(v)}" for n, v in deform.items())
                 + f"; the largest: {worst}", _verdict(worst == "ackermann")))

    difference = max(abs(f[f"{n}/{t}/{s}"] - f[f"{n}/{t}/euler"]) for n, t in runs
                     for s in STARTS)
    rows.append(("5.2", "the difference between the realistic and kinematic RMSE remains "
                 "bounded in all cases",
                 f"the largest difference: {_mm(difference)} (no bound is stated)",
                 "cannot be tested"))

    height = trajectories["lemniscate"].parameters["b"]
    track = {n: f[f"{n}/lemniscate/track_{start}"] for n in PHYSICS_ROBOTS}
    rows.append(("5.2", "all platforms reproduce the characteristic shape of the lemniscate",
                 f"cross-track RMS (started {START_WORDS[start]}) at most "
                 f"{_mm(max(track.values()))} ({max(track, key=track.get)}), against a "
                 f"height b = {height:g} m",
                 _verdict(max(track.values()) < SHAPE * height)))

    t6 = {case: {k: f[f"table6/{case}/{k}"] for k in ("kinematic", *STARTS)}
          for case in (NOMINAL, MODELLED, NEGLECTED)}
    amplified = t6[NEGLECTED][start] > t6[NEGLECTED]["kinematic"]
    rows.append(("5.3", "when misalignments are ignored ... significant deviations ... at the "
                 "purely kinematic level, which are further amplified in the realistic "
                 "simulation",
                 f"kinematic RMSE {_mm(t6[NEGLECTED]['kinematic'])} neglected against "
                 f"{_mm(t6[NOMINAL]['kinematic'])} nominal; physics (started "
                 f"{START_WORDS[start]}) {_mm(t6[NEGLECTED][start])}",
                 f"{_verdict(t6[NEGLECTED]['kinematic'] >= SIGNIFICANT * t6[NOMINAL]['kinematic'])}"
                 f"; amplified: {'yes' if amplified else 'no'}"))

    close = abs(t6[MODELLED]["kinematic"] / t6[NOMINAL]["kinematic"] - 1)
    rows.append(("5.3", "when misalignments are properly modeled, the kinematic simulation "
                 "exhibits a very small error ... comparable to the ideal mounting case",
                 f"kinematic RMSE {_mm(t6[MODELLED]['kinematic'])} modelled, "
                 f"{_mm(t6[NOMINAL]['kinematic'])} nominal ({100 * close:.1f} % apart)",
                 _verdict(close <= COMPARABLE)))

    gain = {s: t6[NEGLECTED][s] / t6[MODELLED][s] for s in STARTS}
    rows.append(("5.3", "explicitly modeling wheel misalignments significantly improves "
                 "consistency",
                 "physics RMSE neglected / modelled: " + ", ".join(
                     f"x{gain[s]:.2g} started {START_WORDS[s]}" for s in STARTS),
                 "; ".join(f"{_verdict(gain[s] >= SIGNIFICANT)} started {START_WORDS[s]}"
                           for s in STARTS)))

    share = {k: f[f"swedish/mecanum/{k}"] for k in ("rollers", "ideal", "predicted")}
    geometric = abs(share["rollers"] - share["predicted"]) < abs(1 - share["rollers"]) / 2
    rows.append(("5.4", "the four-wheel mecanum ... may exhibit effective motion constraints "
                 "in realistic simulations due to wheel-ground interaction",
                 f"sideways move: {100 * share['rollers']:.2f} % with rollers, the rollers' "
                 f"geometry predicts {100 * share['predicted']:.2f} %; an ideal Swedish "
                 f"wheel: {100 * share['ideal']:.2f} %",
                 "holds with rollers, "
                 + ("as their geometry predicts" if geometric else "beyond their geometry")
                 + "; not with ideal wheels"))

    md = ["", "## The paper's claims, checked", "",
          "Each claim of Section 5 quoted briefly, the numbers symkin measured for it (the "
          "tables above), and whether it holds. The paper's words as thresholds: "
          f"*significantly larger* at least x{SIGNIFICANT:g}, *increase substantially* by "
          f"{100 * SUBSTANTIAL:g} % or more, *comparable* within {100 * COMPARABLE:g} %, the "
          f"lemniscate's *shape* kept while the cross-track RMS is under {100 * SHAPE:g} % of "
          "its height.", "",
          "| section | claim | symkin's numbers | verdict |", "|---|---|---|---|"]
    md += [f"| {where} | \"{claim}\" | {numbers} | {verdict} |"
           for where, claim, numbers, verdict in rows]
    return md
