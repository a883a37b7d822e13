"""The physics Monte Carlo tolerance analysis: ``samples`` robots with random mounting errors,
each a MuJoCo run of the nominal commands, as tasks on a cluster.

Sample i's misalignments come from its own generator, ``numpy.random.default_rng((seed, i))``
(every wheel's delta ~ N(0, spread^2), rad, in the description's wheel order), so a sample is
the same robot whichever worker runs it and however many there are: the statistics of a run
are identical on one worker, on many, and on an external cluster of the same machines.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim import study
from symkin.sim.trajectories import Trajectory
from symkin.sweep import cluster, runs

__all__ = ["PhysicsMonteCarlo", "sample_misalignments", "physics_monte_carlo"]


def sample_misalignments(model: KinematicModel, spread: float, seed: int, index: int
                         ) -> dict[str, float]:
    """Sample ``index``'s mounting errors {parameter: rad}, each ~ N(0, spread^2)."""
    names = study.misalignment_names(model)
    if not names:
        raise SymkinError(f"{model.robot.name}: no wheel has a mounting misalignment "
                          "parameter to draw")
    draws = np.random.default_rng((seed, index)).normal(0.0, spread, len(names))
    return {name: float(v) for name, v in zip(names, draws)}


@dataclass(frozen=True)
class PhysicsMonteCarlo:
    """Per-sample metrics (``runs.METRICS``: arrays (samples,), NaN for a failed sample) and
    the failures: (sample, its misalignments, the message)."""

    samples: int
    spread: float  # rad
    metrics: dict[str, np.ndarray]
    failures: list[tuple[int, dict[str, float], str]] = field(default_factory=list)

    def statistics(self, metric: str = "final") -> dict[str, float]:
        """``study.error_statistics`` of ``metric`` over the samples that ran."""
        values = self.metrics[metric]
        values = values[np.isfinite(values)]
        if values.size == 0:
            raise SymkinError(f"all {self.samples} physics samples failed: "
                              f"{self.failures[0][2]}")
        return study.error_statistics(values)


def physics_monte_carlo(client: object, model: KinematicModel, spread: float, samples: int,
                        seed: int = 0, trajectory: Trajectory | None = None,
                        primitive: str | None = None, dt: float = 0.01,
                        duration: float = 10.0, start: str = "rest",
                        swedish_contact: str | None = None,
                        progress: Callable[[int, int], None] | None = None
                        ) -> PhysicsMonteCarlo:
    """``samples`` MuJoCo runs on ``client``'s cluster (``cluster.open_cluster``): robot i
    built with ``sample_misalignments(model, spread, seed, i)``, commanded with the nominal
    model (the misalignment unknown to the commands), along ``trajectory`` or the motion
    primitive ``primitive`` for ``duration`` s; see ``runs.execute`` for the metrics."""
    if samples < 1:
        raise SymkinError(f"--samples must be at least 1, got {samples}")
    blob = runs.pack_model(model)
    draws = [sample_misalignments(model, spread, seed, i) for i in range(samples)]
    tasks = [runs.PhysicsRun(blob, trajectory, primitive, duration, dt, start,
                             tuple(d.items()), (), swedish_contact) for d in draws]

    def label(i: int) -> str:
        return (f"{model.robot.name}: physics sample {i} ("
                + ", ".join(f"{k} = {np.degrees(v):.3f} deg" for k, v in draws[i].items())
                + ")")

    results = cluster.run_tasks(client, runs.execute, tasks, label, progress)
    metrics = {k: np.array([getattr(r, k) for r in results]) for k in runs.METRICS}
    failures = [(i, draws[i], r.error) for i, r in enumerate(results) if r.failed]
    return PhysicsMonteCarlo(samples, spread, metrics, failures)
