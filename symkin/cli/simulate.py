"""``symkin simulate ROBOT``: a motion primitive or an open-loop trajectory, integrated or run
in MuJoCo, or a Monte Carlo tolerance analysis (the work is ``symkin.simulate``'s)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from symkin.cli.common import Parents, Progress, load_robot_argument
from symkin.errors import SymkinError
from symkin.files import check_destinations
from symkin.simulate import (
    ENGINES,
    IK_RULES,
    INTEGRATORS,
    TRAJECTORY_NAMES,
    Setup,
    SimulateOptions,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("simulate", parents=[parents.robot, parents.model, parents.physics,
                                            parents.cluster, parents.quiet],
                       help="integrate q_dot = f(q, u) for a motion primitive or an open-loop "
                       "reference trajectory",
                       epilog="--model applies to the kinematic engine. With --engine "
                       "mujoco, --misalign-spread runs every sample in MuJoCo, as tasks on a "
                       "dask cluster (--workers, --scheduler).")
    p.add_argument("--primitive", metavar="NAME", help="a motion primitive (name or letter): "
                   "the paper's Tables 1-4 for its four presets, derived from the model for any "
                   "other robot (an unknown name lists them)")
    p.add_argument("--trajectory", choices=TRAJECTORY_NAMES,
                   help="open-loop execution of a reference trajectory (commands from the IK)")
    p.add_argument("--dt", type=float, default=0.01, help="integration step, s (default 0.01)")
    p.add_argument("--T", type=float, default=None,
                   help="duration, s (default: 10 for primitives, the trajectory's own)")
    p.add_argument("--integrator", choices=INTEGRATORS, default=None,
                   help="explicit Euler (the paper's ode1, default), RK4, or the exact arc "
                   "(kinematic engine only)")
    p.add_argument("--engine", choices=ENGINES, default="kinematic",
                   help="integrate the kinematic model (default) or run the robot's MJCF "
                   "model in MuJoCo with the same commands (needs symkin[physics])")
    p.add_argument("--ik", choices=IK_RULES, default=None,
                   help="the inverse that computes the commands: 'contact' (u = K^+ xi, the "
                   "default whenever the simulated model is the contact model and no wheel is "
                   "steered; a trajectory's heading is then offset by the crab angle) or "
                   "'rolling' (u = J xi, no wheel slips)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the simulated robot, e.g. delta_left=2deg (repeatable)")
    p.add_argument("--neglect-misalignment", action="store_true",
                   help="compute the commands with the nominal model (the --set values act on "
                   "the robot only)")
    p.add_argument("--hold-heading", action="store_true",
                   help="hold theta = 0 along the trajectory (holonomic robots)")
    p.add_argument("--misalign-spread", metavar="ANGLE",
                   help="Monte Carlo tolerance analysis: every wheel's mounting error drawn "
                   "from N(0, ANGLE^2) (e.g. 1deg), unknown to the commands")
    p.add_argument("--samples", type=int, default=1000,
                   help="Monte Carlo rollouts (default 1000): kinematic ones in batches of "
                   "10,000 with a progress line per batch, physics ones as one task each "
                   "with a progress bar")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument("--csv", metavar="FILE", help="write t, pose (and reference) as CSV")
    p.add_argument("--plot", metavar="FILE", help="write a figure of the path, PNG, PDF or "
                   "SVG as the suffix says (with --csv: both or neither are written)")
    p.set_defaults(func=run)


def _options(args: argparse.Namespace) -> SimulateOptions:
    return SimulateOptions(
        primitive=args.primitive, trajectory=args.trajectory, dt=args.dt, duration=args.T,
        integrator=args.integrator, engine=args.engine, assignments=tuple(args.set),
        neglect_misalignment=args.neglect_misalignment, hold_heading=args.hold_heading,
        misalign_spread=args.misalign_spread, samples=args.samples, seed=args.seed,
        model=args.model, ik=args.ik, start=args.start,
        swedish_contact=args.swedish_contact, workers=args.workers, scheduler=args.scheduler)


def run(args: argparse.Namespace) -> int:
    try:
        return _run(args)
    except ValueError as exc:  # e.g. a duration that is not a whole number of steps
        raise SymkinError(str(exc)) from None


def _run(args: argparse.Namespace) -> int:
    from symkin import simulate

    check_destinations(files={"--csv": args.csv, "--plot": args.plot})
    options = _options(args)
    plot_format = None
    if args.plot:
        from symkin.sim.plots import figure_format

        plot_format = figure_format(args.plot)
    simulate.validate(options, outputs=[o for o, v in (("--csv", args.csv),
                                                       ("--plot", args.plot)) if v])
    setup = simulate.prepare(load_robot_argument(args), options)
    model = setup.model
    if options.monte_carlo:
        return _monte_carlo(args, options, setup)
    result = simulate.simulate(setup, options, Progress(args.quiet).step)
    if result.trajectory is not None:
        m, path = result.run.metrics(), result.run.path_metrics()
        print(f"{model.robot.name}, {result.trajectory}, {result.how}, dt = {options.dt} s: "
              f"position RMSE {float(m['rmse']):.3e} m, final {float(m['final']):.3e} m, "
              f"max {float(m['max']):.3e} m; cross-track RMS {float(path['cross_track']):.3e} "
              f"m, heading RMS {float(path['heading']):.3e} rad")
        if model.inverse.kind == "contact":
            print(_contact_commands(result.crab_angle, result.twist_residual))
    if options.mujoco:
        print(_physics_line(model, options))
    x, y, theta = (round(float(v), 6) + 0.0 for v in result.run.poses[-1])  # no "-0.000000"
    print(f"final pose: x = {x:.6f} m, y = {y:.6f} m, theta = {theta:.6f} rad")
    if options.model is not None:
        from symkin.sim.study import model_label

        print(f"simulated with the {model_label(model)}")
    outputs: list[tuple[Path, str | bytes]] = []  # rendered first, then written as one set
    if args.csv:
        outputs.append((Path(args.csv), result.csv_text()))
    if plot_format:
        outputs.append((Path(args.plot), result.figure(plot_format)))
    if outputs:
        from symkin.files import write_set

        write_set(outputs)
        for name in (args.csv, args.plot):
            if name:
                print(name)
    return 0


def _physics_line(model, options: SimulateOptions) -> str:
    """How the physics run started, and (for a robot with Swedish wheels) their contact."""
    from symkin.wheels import WheelBody

    line = ("physics run started moving at the reference's initial twist"
            if options.start == "moving" else "physics run started at rest")
    if any(w.kind.body is WheelBody.ROLLERS for w in model.robot.wheels):
        contact = options.swedish_contact or model.robot.swedish_contact.value
        line += f"; Swedish wheels modelled with {contact} contact"
    return line


def _contact_commands(crab_angle: float | None, residual: float | None) -> str:
    """The line that says the commands invert the contact model, the crab heading and how
    closely the commands' FK gives the reference twist."""
    import math

    line = "commands from the contact inverse (u = K^+ xi), heading " + (
        "along the tangent" if crab_angle is None else
        f"offset from the tangent by the crab angle ({math.degrees(crab_angle):.3f} deg at "
        "t = 0; started at it)")
    return line + f"; FK of the commands misses the reference twist by at most {residual:.1e} " \
        "(relative)"


def _monte_carlo(args: argparse.Namespace, options: SimulateOptions, setup: Setup) -> int:
    import numpy as np

    from symkin import simulate
    from symkin.sim.study import model_label

    spread = simulate.misalignment_spread(options)
    if options.mujoco:
        return _physics_monte_carlo(args, options, setup, spread)
    start = time.perf_counter()

    def progress(done: int, total: int) -> None:  # one line per chunk of rollouts
        if not args.quiet:
            elapsed = time.perf_counter() - start
            print(f"  rollouts {done:,}/{total:,}: {elapsed:.1f} s, about "
                  f"{elapsed * (total - done) / done:.0f} s left", file=sys.stderr, flush=True)

    if not args.quiet:
        print(f"  {options.samples:,} rollouts with delta ~ N(0, ({np.degrees(spread):g} "
              f"deg)^2), {simulate.monte_carlo_chunk(options):,} at a time", file=sys.stderr,
              flush=True)
    summary = simulate.monte_carlo(setup, options, progress)
    print(f"{setup.model.robot.name}: final position error of {summary.samples} robots with "
          f"random mounting errors (sigma {np.degrees(spread):g} deg per wheel, not "
          "modelled):")
    print("  " + ", ".join(f"{key} {value:.4e} m" for key, value in summary.statistics.items()))
    print(f"  simulated with the {model_label(setup.model)}")
    return 0


def _physics_monte_carlo(args: argparse.Namespace, options: SimulateOptions, setup: Setup,
                         spread: float) -> int:
    """The physics Monte Carlo run on dask: a progress bar, then the statistics of the final
    error, the RMSE and the cross-track error, and every failed sample."""
    import math

    from symkin import simulate
    from symkin.sweep.cluster import ProgressBar, where

    simulate.check_nominal_commands(setup, options)  # before the first progress line
    if not args.quiet:
        cluster = where(options.workers, options.scheduler)
        print(f"  {options.samples:,} physics runs with delta ~ N(0, "
              f"({math.degrees(spread):g} deg)^2) on {cluster}", file=sys.stderr, flush=True)
    summary = simulate.monte_carlo(setup, options, ProgressBar("physics runs", args.quiet))
    name = setup.model.robot.name
    ran = options.samples - len(summary.failures)
    print(f"{name}: final position error of {ran} robots in MuJoCo with random mounting "
          f"errors (sigma {math.degrees(spread):g} deg per wheel, not modelled), started "
          f"{'moving' if options.start == 'moving' else 'at rest'}:")
    print("  " + ", ".join(f"{k} {v:.4e} m" for k, v in summary.statistics.items()))
    for what, stats in summary.more.items():
        print(f"  {what}: " + ", ".join(f"{k} {v:.4e} m" for k, v in stats.items()))
    if summary.failures:
        print(f"  {len(summary.failures)} of {options.samples} samples failed (left out of "
              "the statistics):")
        for i, draws, message in summary.failures:
            deltas = ", ".join(f"{k} = {math.degrees(v):.3f} deg" for k, v in draws.items())
            print(f"    sample {i} ({deltas}): {message}")
    return 0
