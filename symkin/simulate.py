"""One simulation of a robot, as ``symkin simulate`` runs it: a motion primitive or an open-loop
reference trajectory integrated with the kinematic model (``symkin.sim``) or run in MuJoCo
(``symkin.physics``), or a Monte Carlo tolerance analysis of the kinematic model.

This module sits above both engines: ``symkin.physics`` is not to import ``symkin.sim``, nor
the reverse, so the choice between them is made here. ``SimulateOptions`` holds what the command
line gives; ``validate`` refuses bad options before any work, ``prepare`` derives the model and
reads the parameters, ``simulate`` and ``monte_carlo`` run. Error messages name the command's
options (``--dt``, ``--T``, ``--set``, ...), which the options' fields mirror.
"""

from __future__ import annotations

import contextlib
import functools
import math
import warnings
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING

import symkin.derivation as derivation
from symkin.derivation.model import KinematicModel
from symkin.description.schema import Robot
from symkin.errors import SymkinError

if TYPE_CHECKING:
    from symkin.sim.plots import Curve
    from symkin.sim.study import Run

__all__ = ["SimulateOptions", "Setup", "Simulation", "MonteCarloSummary", "ENGINES",
           "INTEGRATORS", "TRAJECTORY_NAMES", "FORWARD_MODELS", "IK_RULES", "STARTS",
           "SWEDISH_CONTACTS", "DEFAULT_DURATION",
           "validate", "prepare", "simulate", "monte_carlo", "monte_carlo_chunk",
           "check_nominal_commands",
           "misalignment_spread"]

# the choices, named here without importing the NumPy stack (the command line offers them at
# every start); the same as symkin.sim's own (tests/cli/test_simulate.py says so)
ENGINES = ("kinematic", "mujoco")
INTEGRATORS = ("euler", "rk4", "exact")  # symkin.sim.integrators.INTEGRATORS
TRAJECTORY_NAMES = ("circle", "lemniscate")  # symkin.sim.trajectories.TRAJECTORIES
FORWARD_MODELS = ("paper", "contact")  # symkin.sim.study.MODELS
IK_RULES = ("rolling", "contact")  # symkin.sim.study.IK_RULES
STARTS = ("rest", "moving")  # symkin.sim.study.STARTS
SWEDISH_CONTACTS = ("rollers", "ideal")  # symkin.description.schema.SwedishContact
DEFAULT_DURATION = 10.0  # s, of a primitive
PROGRESS_STEPS = 100_000  # a kinematic run of fewer steps is quick: no progress line

Step = Callable[[str], AbstractContextManager[object]]  # a progress line around a stage


@dataclass(frozen=True)
class SimulateOptions:
    r"""One simulation. ``primitive`` or ``trajectory`` (exactly one): a motion primitive's
    name or letter, or a reference trajectory ("circle", "lemniscate"). ``dt`` the step, s;
    ``duration`` s (None: 10 s for a primitive, the trajectory's own). ``integrator`` the
    kinematic engine's (None: "euler"); ``engine`` "kinematic" or "mujoco". ``assignments``
    ``NAME=VALUE`` parameters of the simulated robot; ``neglect_misalignment``: the commands
    from the nominal model; ``hold_heading``: :math:`\theta = 0` along the trajectory.
    ``misalign_spread`` (an angle, e.g. "1deg"): a Monte Carlo run of ``samples`` robots,
    seeded with ``seed``. ``model``: the forward kinematics simulated (None: the robot's own
    rule, "paper" or "contact", see ``symkin.sim.study.model_robot``). ``ik``: the inverse
    that computes the commands (None: the contact inverse whenever the simulated model is the
    contact model and the robot has no steered wheels, unless its description says
    inverse = "rolling"; "rolling": :math:`u = J\xi`, today's commands; "contact":
    :math:`u = K^{+}\xi`).
    MuJoCo only: ``start`` (None: "rest"; "moving": at the reference's initial twist, see
    ``symkin.sim.study.run_trajectory_in``) and ``swedish_contact`` (None: the description's
    ``[physics] swedish_contact``; "rollers" or "ideal"). A physics Monte Carlo run's samples
    are tasks on dask.distributed (``symkin.sweep``): on a local cluster of ``workers``
    processes (None: the machine's cores) or on the cluster of ``scheduler`` (an address)."""

    primitive: str | None = None
    trajectory: str | None = None
    dt: float = 0.01
    duration: float | None = None
    integrator: str | None = None
    engine: str = "kinematic"
    assignments: tuple[str, ...] = ()
    neglect_misalignment: bool = False
    hold_heading: bool = False
    misalign_spread: str | None = None
    samples: int = 1000
    seed: int = 0
    model: str | None = None
    ik: str | None = None
    start: str | None = None
    swedish_contact: str | None = None
    workers: int | None = None
    scheduler: str | None = None

    @property
    def mujoco(self) -> bool:
        return self.engine == "mujoco"

    @property
    def monte_carlo(self) -> bool:
        return self.misalign_spread is not None

    def total_duration(self) -> float:
        """The simulated time, s: ``duration``, else the primitive's or trajectory's own."""
        if self.duration:
            return self.duration
        if self.trajectory is None:
            return DEFAULT_DURATION
        from symkin.sim.trajectories import TRAJECTORIES

        return TRAJECTORIES[self.trajectory]().duration


def _check_times(options: SimulateOptions) -> None:
    """A positive step and duration, a whole number of steps within the integrator's limit,
    a valid seed and sample count."""
    from symkin.timegrid import MAX_STEPS

    dt, duration = options.dt, options.duration
    if not (math.isfinite(dt) and dt > 0):
        raise SymkinError(f"--dt must be a positive number of seconds, got {dt}")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise SymkinError(f"--T must be a positive number of seconds, got {duration}")
    total = options.total_duration()
    steps = total / dt
    if steps > MAX_STEPS:
        raise SymkinError(f"a duration of {total} s with --dt {dt} is {steps:.3g} "
                          f"steps (at most {MAX_STEPS:,})")
    if steps < 1 or abs(round(steps) - steps) > 1e-9 * steps:
        raise SymkinError(f"the duration {total} s (--T) is not a whole number of "
                          f"--dt {dt} steps")
    if options.seed < 0 or options.samples < 1:
        raise SymkinError(f"--seed must be >= 0 and --samples at least 1, got {options.seed}, "
                          f"{options.samples}")


def misalignment_spread(options: SimulateOptions) -> float:
    """``misalign_spread``, the Monte Carlo's standard deviation of every wheel's mounting
    error, in radians (positive)."""
    from symkin.description.expressions import ExpressionError, parse_expression

    try:
        spread = float(parse_expression(options.misalign_spread, {}))
    except ExpressionError as exc:
        raise SymkinError(f"--misalign-spread {options.misalign_spread!r}: {exc}") from None
    if not spread > 0:
        raise SymkinError("--misalign-spread must be a positive angle, e.g. 1deg")
    return spread


def validate(options: SimulateOptions, outputs: Sequence[str] = ()) -> None:
    """Refuse options that cannot run together, before any work (SymkinError, one line).
    ``outputs``: the options of the files the caller would write (``--csv``), which a Monte
    Carlo run does not produce. With the MuJoCo engine, its bindings must be importable."""
    if (options.primitive is None) == (options.trajectory is None):
        raise SymkinError("give exactly one of --primitive NAME and --trajectory NAME")
    _check_times(options)
    if options.monte_carlo:
        given = [*outputs, *(o for o, v in (("--set", options.assignments),
                                            ("--hold-heading", options.hold_heading),
                                            ("--neglect-misalignment",
                                             options.neglect_misalignment)) if v)]
        if given:
            raise SymkinError(f"{given[0]} is not available with --misalign-spread (the "
                              "Monte Carlo run reports the distribution of the final error)")
    if options.mujoco and options.integrator is not None:
        raise SymkinError("--integrator applies to the kinematic engine; MuJoCo integrates "
                          "with its own (implicitfast, physics.timestep)")
    if not (options.mujoco and options.monte_carlo):
        for flag, value in (("--workers", options.workers), ("--scheduler", options.scheduler)):
            if value is not None:
                raise SymkinError(f"{flag} applies to a physics Monte Carlo run (--engine "
                                  "mujoco --misalign-spread): its samples run on dask")
    from symkin.sweep.cluster import check_options

    check_options(options.workers, options.scheduler)
    if options.mujoco and options.model is not None:
        raise SymkinError("--model chooses the kinematic model's forward kinematics; MuJoCo "
                          "simulates the robot's wheel contacts (--engine kinematic)")
    for flag, value in (("--start", options.start),
                        ("--swedish-contact", options.swedish_contact)):
        if value is not None and not options.mujoco:
            raise SymkinError(f"{flag} applies to the physics engine (--engine mujoco): the "
                              "kinematic model has neither acceleration nor wheel contacts")
    if options.mujoco:
        from symkin.physics import engine

        engine.mujoco_module()  # says how to install it
        if options.monte_carlo:
            from symkin.sweep import cluster

            cluster.distributed_module()
    if options.monte_carlo:
        misalignment_spread(options)


@dataclass(frozen=True)
class Setup:
    """The simulated model (its forward kinematics as ``SimulateOptions.model`` says), its
    generated NumPy module, and the ``--set`` parameters {name: value (SI)}."""

    model: KinematicModel
    module: ModuleType
    params: dict[str, float]


def prepare(robot: Robot, options: SimulateOptions) -> Setup:
    """Derive the robot's model and read the assignments against it."""
    from symkin.description.assignments import parse_assignments
    from symkin.runtime import numpy_module as numpy_target
    from symkin.sim import study

    model = derivation.derive(study.model_robot(robot, options.model, options.ik))
    module = numpy_target(model, None)
    return Setup(model, module, parse_assignments(model.robot, options.assignments, "--set"))


@dataclass(frozen=True)
class Simulation:
    r"""A finished run: ``run`` (times (K,) s, poses (K, 3), reference (K, 3) or None), the
    figure's ``title`` and ``curves``, how it was integrated (``how``: "mujoco" or the
    integrator), and for a trajectory its name and ``crab_angle``: None, or the angle
    :math:`\beta` (rad) at :math:`t = 0` by which the commanded heading is offset from the
    path's tangent (``symkin.sim.study.commanded_trajectory``), and under the contact inverse
    ``twist_residual``: the largest relative miss of the reference twist by the commands'
    FK (``symkin.sim.study.twist_residual``; None under the rolling IK)."""

    setup: Setup
    run: Run
    title: str
    curves: list[Curve]
    how: str
    trajectory: str | None = None
    crab_angle: float | None = None
    twist_residual: float | None = None

    def csv_text(self) -> str:
        """t, x, y, theta (and x_ref, y_ref, theta_ref) as CSV."""
        from symkin.sim import study

        header, columns = ["t", "x", "y", "theta"], [self.run.times, *self.run.poses.T]
        if self.run.reference is not None:
            header += ["x_ref", "y_ref", "theta_ref"]
            columns += [*self.run.reference.T]
        return study.csv_text(header, columns)

    def figure(self, fmt: str) -> bytes:
        """The path figure in ``fmt`` ("png", "pdf" or "svg")."""
        from symkin.sim import plots

        return plots.plot_paths(self.title, self.curves,
                                plots.footprint(self.setup.model, self.setup.params), fmt=fmt)


def _quiet(message: str) -> AbstractContextManager[object]:
    return contextlib.nullcontext()


def simulate(setup: Setup, options: SimulateOptions, step: Step = _quiet) -> Simulation:
    """Run the primitive or the trajectory (validated options, not a Monte Carlo run);
    ``step(message)`` wraps the integration of long kinematic runs and every physics run.
    Refuses non-finite poses and, before any integration, steering beyond its limits."""
    import numpy as np

    from symkin.sim import plots, study
    from symkin.sim.trajectories import TRAJECTORIES

    model, module, params = setup.model, setup.module, setup.params
    mujoco = options.mujoco
    integrator = options.integrator or "euler"
    # a long kinematic run (counted as if of a primitive's 10 s unless --T) and every
    # physics run show progress
    if (options.duration or DEFAULT_DURATION) / options.dt < PROGRESS_STEPS and not mujoco:
        step = _quiet
    if mujoco:
        from symkin.physics import engine

        simulator = functools.partial(engine.Simulator, swedish_contact=options.swedish_contact)
        start = options.start or "rest"
    verb = "simulating" if mujoco else "integrating"
    label = "physics (MuJoCo)" if mujoco else f"kinematic ({integrator})"
    how = "mujoco" if mujoco else integrator
    if options.primitive is not None:
        duration = options.duration or DEFAULT_DURATION
        prim = study.primitive(model, module, options.primitive)
        with step(f"  {verb} {prim.name}"):
            if mujoco:
                run = study.run_primitive_in(simulator, model, module, prim, options.dt,
                                             duration, params, start=start)
            else:
                run = study.run_primitive(module, prim, options.dt, duration, integrator,
                                          params)
        title = f"{model.robot.name}: primitive ({prim.label}) {prim.description}"
        u = study.primitive_inputs(module, prim, params)
        n = len(model.speeds)
        steer = np.broadcast_to(u[n:], (len(run.times), len(u) - n)) if len(u) > n else None
        curves = [plots.Curve(label, run.poses, None, steer)]
        _require_finite(run, "the simulation produced non-finite poses (singular parameters?)")
        return Simulation(setup, run, title, curves, how)
    kwargs: dict[str, object] = {"tangent_heading": not options.hold_heading}
    if options.duration:
        kwargs["duration"] = options.duration
    trajectory = TRAJECTORIES[options.trajectory](**kwargs)
    if options.hold_heading and not model.structure.holonomic:
        raise SymkinError(f"--hold-heading needs a holonomic robot; {model.robot.name} is "
                          f"type {model.structure.campion_type}")
    command_params = {} if options.neglect_misalignment else params
    tangent = trajectory
    trajectory = study.commanded_trajectory(model, module, trajectory, command_params)
    study.check_steering(model, module, trajectory, command_params)  # before any output
    with step(f"  {verb} the {trajectory.name}"):
        if mujoco:
            run = study.run_trajectory_in(simulator, model, module, trajectory,
                                          options.dt, params, command_params, start=start)
        else:
            run = study.run_trajectory(model, module, trajectory, options.dt, integrator,
                                       params, command_params)
    _require_finite(run, "the simulation produced non-finite poses (singular parameters or "
                    "commands?)")
    steer = None
    if model.steers:  # the commanded steering inputs, for the robot drawn on the path
        with warnings.catch_warnings():  # within the limits: checked above
            warnings.simplefilter("ignore")
            u = np.asarray(study.open_loop_commands(module, trajectory, command_params)(
                run.times), dtype=float)
        steer = u[:, len(model.speeds):]
    curves = [plots.Curve("ideal", run.reference), plots.Curve(label, run.poses, None, steer)]
    crab = None if trajectory.crab is None else float(
        tangent.state(0.0)[0][2] - trajectory.state(0.0)[0][2])
    residual = (study.twist_residual(module, trajectory, command_params)
                if model.inverse.kind == "contact" else None)
    return Simulation(setup, run, f"{model.robot.name}: {trajectory.name}, open loop", curves,
                      how, trajectory.name, crab, residual)


def _require_finite(run: Run, message: str) -> None:
    import numpy as np

    if not np.all(np.isfinite(run.poses)):
        raise SymkinError(message)


@dataclass(frozen=True)
class MonteCarloSummary:
    r"""The final position errors' statistics (m, by name: mean, p95, ...) of ``samples``
    robots whose wheels are misaligned by :math:`\mathcal{N}(0, \text{spread}^2)` (rad) each,
    unknown to the commands. A physics run also gives ``more``: the statistics of the
    position RMSE and the cross-track RMS (m) by metric, and ``failures``: (sample, its
    misalignments {name: rad}, the message) of the samples that failed (their metrics are left
    out)."""

    samples: int
    spread: float
    statistics: dict[str, float] = field(default_factory=dict)
    more: dict[str, dict[str, float]] = field(default_factory=dict)
    failures: list[tuple[int, dict[str, float], str]] = field(default_factory=list)


def monte_carlo_chunk(options: SimulateOptions) -> int:
    """How many rollouts are computed at a time."""
    from symkin.sim.study import CHUNK

    return min(options.samples, CHUNK)


def monte_carlo(setup: Setup, options: SimulateOptions,
                progress: Callable[[int, int], None] | None = None) -> MonteCarloSummary:
    """The tolerance analysis of validated options with ``misalign_spread``;
    ``progress(done, total)`` after every chunk of rollouts."""
    from symkin.sim import study
    from symkin.sim.trajectories import TRAJECTORIES

    model, module = setup.model, setup.module
    spread = misalignment_spread(options)
    if options.mujoco:
        return _physics_monte_carlo(setup, options, spread, progress)
    integrator = options.integrator or "euler"
    if options.trajectory is not None:
        kwargs = {"duration": options.duration} if options.duration else {}
        final = study.monte_carlo(model, module, spread, options.samples, options.seed,
                                  trajectory=TRAJECTORIES[options.trajectory](**kwargs),
                                  dt=options.dt, integrator=integrator, progress=progress)
    else:
        final = study.monte_carlo(model, module, spread, options.samples, options.seed,
                                  prim=study.primitive(model, module, options.primitive),
                                  dt=options.dt, duration=options.duration or DEFAULT_DURATION,
                                  integrator=integrator, progress=progress)
    return MonteCarloSummary(options.samples, spread, study.error_statistics(final))


def check_nominal_commands(setup: Setup, options: SimulateOptions) -> None:
    """Refuse a trajectory whose nominal commands steer beyond the limits (a Monte Carlo
    run's robots are commanded with them), before any run."""
    from symkin.sim import study
    from symkin.sim.trajectories import TRAJECTORIES

    if options.trajectory is None:
        return
    kwargs = {"duration": options.duration} if options.duration else {}
    trajectory = study.commanded_trajectory(setup.model, setup.module,
                                            TRAJECTORIES[options.trajectory](**kwargs), {})
    study.check_steering(setup.model, setup.module, trajectory, {})


def _physics_monte_carlo(setup: Setup, options: SimulateOptions, spread: float,
                         progress: Callable[[int, int], None] | None) -> MonteCarloSummary:
    """The samples as MuJoCo runs on a dask cluster (``symkin.sweep.tolerance``)."""
    from symkin.sim.trajectories import TRAJECTORIES
    from symkin.sweep import cluster, tolerance

    trajectory = None
    if options.trajectory is not None:
        kwargs = {"duration": options.duration} if options.duration else {}
        trajectory = TRAJECTORIES[options.trajectory](**kwargs)
    check_nominal_commands(setup, options)  # before any cluster
    with cluster.open_cluster(options.workers, options.scheduler) as client:
        result = tolerance.physics_monte_carlo(
            client, setup.model, spread, options.samples, options.seed, trajectory,
            options.primitive, options.dt, options.duration or DEFAULT_DURATION,
            options.start or "rest", options.swedish_contact, progress)
    more = {"position RMSE": result.statistics("rmse")}
    if trajectory is not None:  # a primitive's reference path may be a point
        more["cross-track RMS"] = result.statistics("cross_track")
    return MonteCarloSummary(options.samples, spread, result.statistics("final"), more,
                             result.failures)
