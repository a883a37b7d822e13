"""The sensitivity of the physics numbers to the settings that decide them: every case (a robot
along a trajectory) run again with one setting changed at a time, and the misaligned robot run
at several sizes of misalignment, all as tasks on a cluster.

The settings and their levels (``VARIATIONS``): the friction coefficient x0.5 and x2, the
contact's solref time constant x0.5 (stiffer) and x2 (softer), the contact margin 0 and x2,
the motor torque limit x0.5 and x2, and for robots with roller wheels 8 and 16 rollers per
wheel (``ROLLER_COUNTS``, the nominal count left out). Each level is relative to the robot's
own nominal setting (``targets.mjcf.settings``), everything else at its nominal value.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.errors import SymkinError
from symkin.sim.trajectories import Trajectory
from symkin.sweep import cluster, runs
from symkin.targets.mjcf.settings import PhysicsSettings
from symkin.targets.mjcf.writer import physical_model

__all__ = ["Variation", "Case", "CaseResult", "VARIATIONS", "ROLLER_COUNTS", "SETTING_NAMES",
           "variations", "sweep"]

# setting -> its levels as factors of the nominal value
VARIATIONS = {"friction": (0.5, 2.0), "solref": (0.5, 2.0), "margin": (0.0, 2.0),
              "torque_limit": (0.5, 2.0)}
ROLLER_COUNTS = (8, 16)  # passive rollers per wheel, robots with roller wheels
SETTING_NAMES = {"friction": "friction", "solref": "contact time constant",
                 "margin": "contact margin", "torque_limit": "torque limit",
                 "rollers": "rollers per wheel"}


@dataclass(frozen=True)
class Variation:
    """One setting at one level: ``setting`` (a key of ``SETTING_NAMES``), ``value`` (in the
    setting's unit, ``settings.VARIABLE``) and ``label`` (e.g. "friction x0.5")."""

    setting: str
    value: float
    label: str


def _nominal(settings: PhysicsSettings, setting: str) -> float:
    if setting == "solref":
        return settings.solref[0]
    return float(getattr(settings, setting))


def variations(settings: PhysicsSettings) -> list[Variation]:
    """The variations of a robot with ``settings`` (see the module docstring)."""
    found = [Variation(name, factor * _nominal(settings, name), f"{SETTING_NAMES[name]} "
                       f"x{factor:g}") for name, levels in VARIATIONS.items()
             for factor in levels]
    if settings.swedish and settings.swedish_contact is SwedishContact.ROLLERS:
        counts = {w.rollers for w in settings.wheels}
        found += [Variation("rollers", n, f"{n} rollers per wheel") for n in ROLLER_COUNTS
                  if n not in counts]
    return found


@dataclass(frozen=True)
class Case:
    """A physics number to vary: ``model`` along ``trajectory``, started ``start``, robot
    built at ``params`` and commanded by the nominal model, Swedish wheels as
    ``swedish_contact`` (None: the description's); ``vary``: also under every variation of
    its settings (else the nominal run only)."""

    name: str  # e.g. "mecanum, lemniscate"
    model: KinematicModel
    trajectory: Trajectory
    start: str = "rest"
    params: tuple[tuple[str, float], ...] = ()
    swedish_contact: str | None = None
    dt: float = 0.01
    vary: bool = True


@dataclass(frozen=True)
class CaseResult:
    """A case's nominal run and its runs under each variation (``runs.RunMetrics``)."""

    case: Case
    nominal: runs.RunMetrics
    varied: dict[Variation, runs.RunMetrics]

    def band(self, metric: str = "rmse") -> tuple[float, float]:
        """The smallest and largest ``metric`` over the nominal run and every variation that
        ran."""
        values = [getattr(m, metric) for m in (self.nominal, *self.varied.values())
                  if not m.failed]
        return min(values), max(values)

    def effect(self, setting: str, metric: str = "rmse") -> float:
        """The largest relative change of ``metric`` that ``setting``'s levels make
        (|varied - nominal| / nominal; NaN if the setting was not varied or no run ran)."""
        base = getattr(self.nominal, metric)
        changes = [abs(getattr(m, metric) - base) / base for v, m in self.varied.items()
                   if v.setting == setting and not m.failed]
        return max(changes) if changes and base > 0 else float("nan")


def _run(case: Case, blob: bytes, variation: Variation | None) -> runs.PhysicsRun:
    changes = () if variation is None else ((variation.setting, variation.value),)
    return runs.PhysicsRun(blob, case.trajectory, None, 10.0, case.dt, case.start, case.params,
                           (), case.swedish_contact, changes)


def sweep(client: object, cases: Sequence[Case],
          progress: Callable[[int, int], None] | None = None) -> list[CaseResult]:
    """Every case nominal and under each of its robot's ``variations``, on ``client``'s
    cluster (all runs as one list of tasks, so the workers stay busy)."""
    plan: list[tuple[int, Variation | None]] = []
    tasks: list[runs.PhysicsRun] = []
    for i, case in enumerate(cases):
        values = {k: float(v) for k, v in case.model.robot.defaults().items()}
        symbols = {p.name: p.symbol for p in case.model.robot.parameters}
        values.update({symbols[k]: v for k, v in case.params})
        contact = None if case.swedish_contact is None else SwedishContact(case.swedish_contact)
        settings = physical_model(case.model, values, contact)[1]
        blob = runs.pack_model(case.model)
        for variation in (None, *(variations(settings) if case.vary else ())):
            plan.append((i, variation))
            tasks.append(_run(case, blob, variation))

    def label(k: int) -> str:
        i, variation = plan[k]
        return f"{cases[i].name}: physics run, " + (
            "nominal settings" if variation is None else variation.label)

    metrics = cluster.run_tasks(client, runs.execute, tasks, label, progress)
    nominal: dict[int, runs.RunMetrics] = {}
    varied: dict[int, dict[Variation, runs.RunMetrics]] = {i: {} for i in range(len(cases))}
    for (i, variation), m in zip(plan, metrics):
        if variation is None:
            nominal[i] = m
        else:
            varied[i][variation] = m
    for i, m in nominal.items():
        if m.failed:
            raise SymkinError(f"{cases[i].name}: the nominal physics run failed: {m.error}")
    return [CaseResult(case, nominal[i], varied[i]) for i, case in enumerate(cases)]

