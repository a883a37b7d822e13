"""One open-loop physics run as a task a worker can execute: the model travels pickled, the
worker generates its NumPy module once (a small cache per worker process), runs the robot in
MuJoCo and returns the run's metrics.

A run that fails in a way that is the robot's (it tips over, the simulation becomes unstable,
a steering angle beyond its limit: a ``SymkinError``) returns its message instead of metrics;
anything else raises, and the cluster retries it.
"""

from __future__ import annotations

import functools
import pickle
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim import study
from symkin.sim.trajectories import Trajectory
from symkin.targets.mjcf.settings import Changes

__all__ = ["PhysicsRun", "RunMetrics", "execute", "pack_model", "METRICS"]

METRICS = ("rmse", "final", "max", "cross_track", "heading")  # RunMetrics' numbers
_MODULES = 8  # models whose generated module a worker keeps (a run needs one)

Values = tuple[tuple[str, float], ...]  # parameter name -> value (SI), hashable


def pack_model(model: KinematicModel) -> bytes:
    """The model as a task carries it (pickled: a few kB)."""
    return pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL)


@functools.lru_cache(maxsize=_MODULES)
def _unpack(blob: bytes) -> tuple[KinematicModel, ModuleType]:
    from symkin.runtime import numpy_module

    model = pickle.loads(blob)
    return model, numpy_module(model, None)


@dataclass(frozen=True)
class PhysicsRun:
    """A MuJoCo run of ``model`` (``pack_model``) along ``trajectory`` (open loop, the global
    IK's commands) or, without one, of the motion primitive ``primitive`` for ``duration`` s,
    with commands every ``dt`` s, started ``start`` ("rest" or "moving"). The robot is built at
    ``params`` (name -> value, SI; unnamed parameters at their defaults) and commanded with
    ``command_params`` (None: ``params``; () the defaults: a misalignment unknown to the
    commands); ``swedish_contact`` ("rollers", "ideal" or None: the description's) and
    ``changes`` (``settings.vary``) choose its physics settings."""

    model: bytes
    trajectory: Trajectory | None = None
    primitive: str | None = None
    duration: float = 10.0  # s, of a primitive
    dt: float = 0.01  # s
    start: str = "rest"
    params: Values = ()
    command_params: Values | None = None
    swedish_contact: str | None = None
    changes: Changes = ()


@dataclass(frozen=True)
class RunMetrics:
    """A run's errors against its reference (``study.Run.metrics`` and ``path_metrics``):
    position ``rmse``, ``final`` and ``max`` (m), ``cross_track`` RMS (m) and ``heading`` RMS
    (rad); or, for a run that failed as the robot's own, NaNs and the ``error`` message."""

    rmse: float
    final: float
    max: float
    cross_track: float
    heading: float
    error: str | None = None

    @property
    def failed(self) -> bool:
        return self.error is not None


def execute(run: PhysicsRun) -> RunMetrics:
    """Run ``run`` in MuJoCo (in a worker). The reference of a primitive is the nominal
    robot's kinematic path (explicit Euler, the same ``dt``), as the kinematic Monte Carlo's."""
    from symkin.physics.engine import Simulator

    model, module = _unpack(run.model)
    engine = functools.partial(Simulator, swedish_contact=run.swedish_contact,
                               changes=run.changes)
    params = dict(run.params)
    commands = params if run.command_params is None else dict(run.command_params)
    try:
        if run.trajectory is not None:
            result = study.run_trajectory_in(engine, model, module, run.trajectory, run.dt,
                                             params, commands, start=run.start)
        else:
            prim = study.primitive(model, module, run.primitive)
            physics = study.run_primitive_in(engine, model, module, prim, run.dt,
                                             run.duration, params, start=run.start,
                                             command_params=commands)
            nominal = study.run_primitive(module, prim, run.dt, run.duration, "euler",
                                          commands)
            result = study.Run(physics.times, physics.poses, nominal.poses)
    except SymkinError as exc:
        return RunMetrics(*(float("nan"),) * len(METRICS), error=str(exc))
    metrics, path = result.metrics(), result.path_metrics()
    values = {**metrics, **path}
    return RunMetrics(*(float(np.asarray(values[k])) for k in METRICS))
