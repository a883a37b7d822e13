"""``symkin calibrate ROBOT LOG``: misalignments, wheel radii and track from a logged run, or
``--plan``: the run to record (the work is ``symkin.calibration``'s)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from symkin.cli.common import Parents, Progress, derive_model, load_robot_argument, warn
from symkin.errors import SymkinError
from symkin.files import check_destinations

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("calibrate", parents=[parents.robot, parents.model, parents.quiet],
                       help="estimate misalignments, wheel radii and track from a logged run "
                       "(or --plan: the run to record)",
                       epilog="--model: the forward kinematics fitted. A differential drive's "
                       "misalignments are identifiable only in the contact model; the "
                       "calibrated description then says forward = \"contact\".")
    p.add_argument("log", nargs="?", metavar="LOG", help="a CSV log (t, v_<wheel> or "
                   "phi_<wheel> or ticks_<wheel>, steering inputs, x, y, theta) or a ROS 2 bag "
                   "(.db3, .mcap or its folder)")
    p.add_argument("--params", metavar="NAME,...", help="what to estimate (default: every "
                   "misalignment and length the forward kinematics depends on and each driven "
                   "wheel's radius, radius_<wheel>)")
    p.add_argument("--out", metavar="CALIBRATED.toml", help="write the description with the "
                   "estimates as its [calibration] table")
    p.add_argument("--plot", metavar="FILE", help="write the residual figure (PNG, PDF or SVG)")
    p.add_argument("--time-offset", default="auto", metavar="auto|SECONDS",
                   help="the pose stream's delay behind the wheel stream: auto (default) "
                   "estimates it, a number fixes it")
    p.add_argument("--max-offset", type=float, default=0.5, metavar="SECONDS",
                   help="search range of the estimated time offset, +- s (default 0.5)")
    p.add_argument("--window", type=float, default=2.0, metavar="SECONDS",
                   help="odometry window length of the windowed fit, s (default 2)")
    p.add_argument("--fit", choices=("run", "windows"), default="run",
                   help="run (default): the windowed fit, then a factor graph over the whole "
                   "run (every pose sample, the path estimated with the unknowns; needs "
                   "GTSAM); windows: the windowed fit alone")
    p.add_argument("--counts-per-rev", type=float, metavar="N", help="encoder counts per "
                   "wheel revolution: the log's ticks_<wheel> columns (bags: joint positions) "
                   "are counts")
    p.add_argument("--counter-bits", type=int, metavar="N", help="the encoder counter's "
                   "width in bits: counts that wrap at 2^N are unwrapped (with "
                   "--counts-per-rev)")
    p.add_argument("--joint-topic", metavar="TOPIC", help="bags: the sensor_msgs/JointState "
                   "topic (default /joint_states)")
    p.add_argument("--pose-topic", metavar="TOPIC", help="bags: the reference pose topic, "
                   "nav_msgs/Odometry or geometry_msgs/PoseStamped (default /ground_truth)")
    p.add_argument("--plan", action="store_true", help="print an excitation run that makes the "
                   "parameters identifiable (UMBmark squares for a differential drive)")
    p.add_argument("--speed", type=float, metavar="M/S", help="--plan: the robot's top speed "
                   "(default 0.5 m/s; a TurtleBot3 Burger's is 0.22): the plan's peak speed, "
                   "its turns slowed so that no wheel rolls faster")
    p.add_argument("--side", type=float, metavar="METRES", help="--plan: the square's side "
                   "(default 4 m)")
    p.add_argument("--csv", metavar="FILE", help="--plan: write the run's trajectory and "
                   "inputs as CSV")
    p.set_defaults(func=run)


def _positive(value: float | None, option: str, unit: str = "seconds",
              allow_zero: bool = False) -> None:
    """A finite positive (or, with ``allow_zero``, non-negative) option value, or the error."""
    if value is not None and not (math.isfinite(value) and (value > 0 or (
            allow_zero and value == 0))):
        kind = "non-negative" if allow_zero else "positive"
        raise SymkinError(f"{option} must be a {kind} number{' of ' + unit if unit else ''}, "
                          f"got {value:g}")


def _params(args: argparse.Namespace) -> list[str] | None:
    """``--params`` as names (None: not given)."""
    if args.params is None:
        return None
    params = [p.strip() for p in args.params.split(",") if p.strip()]
    if not params:
        raise SymkinError("--params: name at least one parameter")
    return params


def _time_offset(args: argparse.Namespace) -> float | None:
    """``--time-offset``: None to estimate it, else the offset in s."""
    if args.time_offset == "auto":
        return None if args.max_offset else 0.0  # no range to search: no offset
    try:
        offset = float(args.time_offset)
    except ValueError:
        raise SymkinError(f"--time-offset {args.time_offset!r}: expected 'auto' or a "
                          "number of seconds") from None
    if not math.isfinite(offset):
        raise SymkinError(f"--time-offset {args.time_offset!r}: not a finite number")
    return offset


def run(args: argparse.Namespace) -> int:
    check_destinations(files={"--out": args.out, "--plot": args.plot, "--csv": args.csv})
    if args.plan:
        return _plan(args)
    from symkin.calibration import Options, calibrate, read_log
    from symkin.calibration.report import calibrated_description, format_report, residual_figure
    from symkin.files import write_set
    from symkin.sim.plots import figure_format
    from symkin.sim.study import model_robot

    if args.log is None:
        raise SymkinError("calibrate: give a LOG (a .csv file or a ROS 2 bag) after the "
                          "robot, or --plan for the run to record")
    plan_only = [o for o, v in (("--csv", args.csv), ("--side", args.side),
                                ("--speed", args.speed)) if v is not None]
    if plan_only:
        raise SymkinError(f"{plan_only[0]} applies to "
                          "--plan only")
    if args.out is not None and Path(args.out).suffix != ".toml":
        raise SymkinError(f"--out {args.out}: a description is a .toml file")
    fmt = figure_format(args.plot) if args.plot else None
    _positive(args.window, "--window")
    _positive(args.max_offset, "--max-offset", allow_zero=True)
    _positive(args.counts_per_rev, "--counts-per-rev", unit="")
    from symkin.calibration.encoders import MAX_BITS

    if args.counter_bits is not None and not 2 <= args.counter_bits <= MAX_BITS:
        raise SymkinError(f"--counter-bits {args.counter_bits}: expected a width of 2 to "
                          f"{MAX_BITS} bits")
    offset = _time_offset(args)
    params = _params(args)
    if args.fit == "run":  # before any work: the whole-run fit needs GTSAM
        from symkin.calibration.smoother import require_gtsam

        require_gtsam()
    robot = model_robot(load_robot_argument(args), args.model)
    model = derive_model(args, robot=robot)
    log = read_log(args.log, model, args.counts_per_rev, args.joint_topic, args.pose_topic,
                   args.counter_bits)
    with Progress(args.quiet).step(f"calibrating {robot.name} from {args.log}"):
        cal = calibrate(model, log, Options(params=params, time_offset=offset,
                                            max_offset=args.max_offset, window=args.window,
                                            fit=args.fit))
    files: list[tuple[Path, str | bytes]] = []
    if args.out:
        files.append((Path(args.out), calibrated_description(robot, cal, args.log)))
    if fmt:
        files.append((Path(args.plot), residual_figure(cal, fmt)))
    sys.stdout.write(format_report(cal))
    from symkin.calibration.plausible import implausible

    for finding in implausible(cal, args.counts_per_rev, log):
        warn(f"{args.log}: {finding}")
    for path in write_set(files):
        print(path)
    return 0


def _plan(args: argparse.Namespace) -> int:
    from symkin.calibration.planning import PlanOptions, plan_run
    from symkin.files import write_set
    from symkin.sim.study import model_robot

    if args.log is not None:
        raise SymkinError("--plan takes the robot only: it prints the run to record (give "
                          "--csv FILE for its trajectory)")
    for option in ("out", "plot"):
        if getattr(args, option) is not None:
            raise SymkinError(f"--{option} applies to a calibration, not to --plan (--csv "
                              "writes the plan's trajectory)")
    _positive(args.side, "--side", unit="metres")
    _positive(args.speed, "--speed", unit="m/s")
    robot = model_robot(load_robot_argument(args), args.model)
    model = derive_model(args, robot=robot)
    planned = plan_run(model, PlanOptions(params=_params(args) if args.params else None,
                                          side=args.side, speed=args.speed))
    for held in planned.held:
        print(f"no run identifies {held.name}: {held.reason}")
    plan = planned.require()
    sys.stdout.write(plan.describe())
    if args.csv:
        for path in write_set([(Path(args.csv), plan.csv_text())]):
            print(path)
    return 0
