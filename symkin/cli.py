"""Command line: ``symkin list | import FILE | show ROBOT | derive ROBOT [--emit ...] ...``.

User mistakes (unknown robot or target, invalid description) print one line on stderr and exit
with code 2; no traceback.
"""

from __future__ import annotations

import argparse
import gc
import os
import re
import signal
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import sympy as sp

from symkin import __version__
from symkin.derivation import derive
from symkin.derivation.contact import effective_track
from symkin.derivation.model import WHEEL_SPEEDS, KinematicModel
from symkin.description import WheelType, list_presets, load_robot
from symkin.description.schema import Robot
from symkin.errors import SymkinError
from symkin.files import Terminated, raise_terminated, redeliver_swallowed_signals, write_files

if TYPE_CHECKING:
    from symkin.urdf import ImportOptions

__all__ = ["main"]


class _Progress:
    """Timed progress lines on stderr (quiet with --quiet)."""

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def step(self, message: str) -> _Step:
        return _Step(message, self.quiet)


class _Step:
    def __init__(self, message: str, quiet: bool):
        self.message, self.quiet = message, quiet

    def __enter__(self) -> None:
        self.start = time.perf_counter()
        if not self.quiet:
            print(f"{self.message} ...", end="", file=sys.stderr, flush=True)

    def __exit__(self, *exc: object) -> None:
        if not self.quiet:
            status = "failed" if exc[0] else f"{time.perf_counter() - self.start:.2f} s"
            print(f" {status}", file=sys.stderr, flush=True)


def _cmd_list(args: argparse.Namespace) -> int:
    rows = []
    for name in list_presets():
        robot = load_robot(name)
        model = derive(robot)
        s = model.structure
        rows.append((name, f"({s.mobility},{s.steerability})",
                     "holonomic" if s.holonomic else "non-holonomic",
                     str(len(robot.wheels)), str(len(robot.driven)), robot.title))
    header = ("robot", "type", "mobility", "wheels", "driven", "description")
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
    for row in [header] + rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    return 0


def _short(expr: sp.Expr) -> sp.Expr:
    """Folded constants (30-digit floats) with 6 digits, for reading."""
    return expr.xreplace({f: sp.Float(f, 6) for f in expr.atoms(sp.Float)})


def _pretty(label: str, matrix: sp.MatrixBase) -> str:
    short = sp.Matrix(matrix).applyfunc(_short)
    return f"{label} =\n{sp.pretty(short, use_unicode=True, wrap_line=False)}\n"


def _cmd_show(args: argparse.Namespace) -> int:
    from symkin.printing.spec import default_values

    model = _derive(args)
    robot = model.robot
    print(f"{robot.title} ({robot.source})")
    print(f"structural class: {model.structure.describe()}")
    print("wheels: " + ", ".join(f"{w.name} ({w.type.value}{', driven' if w.driven else ''})"
                                 for w in robot.wheels))
    print("inputs u: " + ", ".join(f"{s.name} [{u}]"
                                   for s, u in zip(model.inputs, model.input_units)))
    print(f"forward kinematics: {model.forward.rule}")
    for d in default_values(robot):
        if d.source is not None:
            print(f"{d.parameter.name} = {d.shown} {d.parameter.unit} (calibrated from "
                  f"{d.source}; nominal {d.nominal})")
    for s in robot.steering:
        followers = ", ".join(f"{w.name} = {sp.sstr(w.coupling)}" for w in robot.steered
                              if w.coupling is not None and w.coupling.has(s.symbol))
        print(f"steering input {s.name}: the angle of a virtual wheel at ({sp.sstr(s.x)}, "
              f"{sp.sstr(s.y)}); coupled wheels: {followers}")
    track = effective_track(robot)
    if track is not None:
        nominal = {k: float(v) for k, v in robot.nominal().items()}
        print(f"effective track (skid-steer): omega = (v_right - v_left) / (chi T), "
              f"T = {sp.sstr(track[0])}, chi = {sp.sstr(track[1])} = "
              f"{float(track[1].xreplace(nominal)):.4g} at the nominal values "
              "(ROS 2: wheel_separation_multiplier)")
    print()
    which = "misaligned" if args.misaligned else "nominal (delta = 0)"
    print(f"-- {which} --")
    if args.misaligned:
        print(_pretty("J", model.J))
        print("J# through named terms:")
        for term in model.jsharp.terms:
            print(f"  {term.symbol} = {sp.sstr(_short(term.expr))}")
        print(_pretty("J#", model.jsharp.value))
    else:
        print(_pretty("J", model.nominal("J")))
        if model.sigma is not None:
            print(_pretty("Sigma", model.nominal("sigma")))
        print(_nominal(model, "J#", "jsharp"))
        print(_nominal(model, "q_dot = f(q, u)", "fk_global"))
    return 0


PRETTY_NODES = 200  # a matrix with larger entries is shown through its named terms


def _nominal(model: KinematicModel, label: str, name: str) -> str:
    """A nominal quantity drawn as a matrix, or through its named terms when its entries are
    too large to read (or to draw in reasonable time) expanded."""
    from symkin.derivation.simplify import node_count, tidy_staged

    matrix = model.nominal(name)
    if all(node_count(e, PRETTY_NODES) <= PRETTY_NODES for e in matrix):
        return _pretty(label, matrix)
    zero = {d: sp.Integer(0) for d in model.robot.misalignments}
    staged = tidy_staged(getattr(model, name), zero)
    lines = [f"{label} through named terms:"]
    lines += [f"  {t.symbol} = {sp.sstr(_short(t.expr))}" for t in staged.terms]
    return "\n".join(lines) + "\n" + _pretty(label, staged.value)


def _import_options(args: argparse.Namespace) -> ImportOptions:
    """The URDF importer's options from the command line (one line per bad option)."""
    from symkin.description.expressions import ExpressionError, parse_expression
    from symkin.urdf import ImportOptions

    xacro_args: dict[str, str] = {}
    for item in args.xacro_arg:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise SymkinError(f"--xacro-arg {item!r}: expected NAME:=VALUE (as xacro takes it)")
        xacro_args[name] = value
    packages: dict[str, Path] = {}
    for item in args.package_dir:
        name, sep, folder = item.partition("=")
        if not sep or not name or not folder:
            raise SymkinError(f"--package-dir {item!r}: expected PACKAGE=DIR")
        packages[name] = Path(folder)
    swedish: dict[str, str] = {}
    for item in args.swedish:
        joint, sep, angle = item.rpartition("=")
        joint = joint if sep else "*"
        try:
            parse_expression(angle, {})
        except ExpressionError as exc:
            raise SymkinError(f"--swedish {item!r}: {exc} (an angle such as -45deg or "
                              "pi/4)") from None
        if joint in swedish:
            raise SymkinError(f"--swedish {item!r}: {joint} is given twice")
        swedish[joint] = angle

    def names(text: str | None, option: str) -> tuple[str, ...] | None:
        if text is None:
            return None
        out = tuple(n.strip() for n in text.split(","))
        if not all(out):
            raise SymkinError(f"{option} {text!r}: expected NAME,NAME,... (no empty names)")
        return out

    steered = names(args.steered, "--steered") or ()
    castors = names(args.castor, "--castor") or ()
    both = set(steered) & set(castors)
    if both:
        raise SymkinError(f"--steered and --castor both name {sorted(both)[0]}")
    return ImportOptions(xacro_args=xacro_args, package_dirs=packages, swedish=swedish,
                         driven=names(args.driven, "--driven"),
                         order=names(args.wheel_order, "--wheel-order"), base=args.base,
                         name=args.name, steered=steered, castors=castors)


# the options of the parser's URDF group (a command given one for a non-URDF robot is refused)
_URDF_OPTIONS = ("--xacro-arg", "--package-dir", "--swedish", "--driven", "--steered",
                 "--castor", "--wheel-order", "--base", "--name")


def _load_robot(args: argparse.Namespace) -> Robot:
    """``args.robot``: a preset, a description, or a URDF/xacro file imported with the
    command's import options (whose warnings go to stderr)."""
    from symkin.urdf import is_urdf

    given = [o for o in _URDF_OPTIONS if getattr(args, o[2:].replace("-", "_"))]
    if not is_urdf(args.robot):
        if given:
            raise SymkinError(f"{given[0]} applies to a URDF or xacro robot, not "
                              f"{args.robot!r}")
        return load_robot(args.robot)
    from symkin.urdf import load_urdf

    robot, imported = load_urdf(Path(args.robot), _import_options(args))
    for warning in imported.warnings:
        print(f"symkin: warning: {args.robot}: {warning}", file=sys.stderr)
    return robot


def _cmd_import(args: argparse.Namespace) -> int:
    from symkin.urdf import load_urdf

    if args.out is not None and Path(args.out).suffix != ".toml":
        raise SymkinError(f"--out {args.out}: a description is a .toml file")
    # the description it writes loads and derives (or the error is the model's, now)
    robot, imported = load_urdf(Path(args.robot), _import_options(args))
    model = derive(robot)
    for warning in imported.warnings:
        print(f"symkin: warning: {args.robot}: {warning}", file=sys.stderr)
    for warning in model.warnings():
        print(f"symkin: warning: {robot.name}: {warning}", file=sys.stderr)
    if not args.quiet:
        castors = sum(w.type is WheelType.CASTOR for w in robot.wheels)
        print(f"  {robot.name}: {len(robot.wheels) - castors} wheels ({len(robot.driven)} "
              f"driven) and {castors} castor{'s' * (castors != 1)}, structural class "
              f"{model.structure.describe()}", file=sys.stderr)
    if args.out is None:
        sys.stdout.write(imported.text)
        return 0
    from symkin.files import write_set

    out = Path(args.out)
    write_set([(out, imported.text)])
    print(out)
    return 0


def _derive(args: argparse.Namespace, report: bool = False, robot: Robot | None = None
            ) -> KinematicModel:
    """Load (unless given) and derive ``args.robot``; ``report``: print the structural class
    and the model's warnings on stderr (unless quiet)."""
    quiet = getattr(args, "quiet", True)
    robot = _load_robot(args) if robot is None else robot
    with _Progress(quiet).step(f"deriving {robot.name}"):
        model = derive(robot, wheel_speed=getattr(args, "wheel_speed", "tangential"))
    if report and not quiet:
        print(f"  structural class: {model.structure.describe()}", file=sys.stderr)
    for warning in model.warnings():
        print(f"symkin: warning: {robot.name}: {warning}", file=sys.stderr)
    return model


def _cmd_derive(args: argparse.Namespace) -> int:
    from symkin.targets import EmitOptions, inapplicable, means_all, parse_targets, render_targets

    targets = parse_targets(args.emit)
    # a target that cannot describe this robot (ros2: no controller drives it) is an error when
    # named (before any work), and skipped with a notice under --emit all
    robot = _load_robot(args)
    skipped = {t: inapplicable(robot, t) for t in targets}
    for reason in skipped.values():
        if reason is not None and not means_all(args.emit):
            raise SymkinError(reason)
    model = _derive(args, report=True, robot=robot)
    progress = _Progress(args.quiet)
    options = EmitOptions(precision=args.precision)
    files: list[tuple[str, str]] = []
    for target in targets:
        if skipped[target] is not None:
            print(f"symkin: notice: {target} skipped: {skipped[target]}", file=sys.stderr)
            continue
        with progress.step(f"  rendering {target}"):
            files += render_targets(model, [target], options)
    folder = Path(args.out) / model.robot.name
    written = write_files(folder, files)
    if not args.quiet:
        print(f"  {len(written)} file{'s' * (len(written) != 1)} in {folder.resolve()}{os.sep}",
              file=sys.stderr)
    for path in written:
        print(path)
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from symkin.verify.check import CHECK_TARGETS, format_table, run_check

    if args.samples < 1 or args.seed < 0:
        raise SymkinError(f"--samples must be at least 1 and --seed >= 0, got {args.samples}, "
                          f"{args.seed}")
    model = _derive(args)
    generated = Path(args.generated) if args.generated else None
    if generated is not None and not (generated / model.robot.name).is_dir():
        raise SymkinError(f"{generated / model.robot.name}: no generated files for "
                          f"{model.robot.name} (run 'symkin derive' first)")
    from symkin.targets import parse_targets

    targets = [t for t in parse_targets(args.targets)]
    unknown = [t for t in targets if t not in CHECK_TARGETS]
    if unknown:
        raise SymkinError(f"check has no target {unknown[0]!r} (available: "
                          f"{', '.join(CHECK_TARGETS)})")
    notices: list[str] = []
    with _Progress(args.quiet).step(f"  checking {args.samples} samples"):
        rows = run_check(model, samples=args.samples, seed=args.seed, generated=generated,
                         targets=targets, notices=notices)
    for notice in notices:
        print(f"symkin: notice: {notice}", file=sys.stderr)
    print(format_table(model, rows))
    return 0 if all(r.passed for r in rows) else 1


def _assignments(model: KinematicModel, items: list[str], option: str) -> dict[str, float]:
    """``NAME=VALUE`` pairs (VALUE in the description grammar, e.g. 2deg) -> parameters,
    validated like the description's own values (a length stays positive, every wheel keeps a
    valid geometry)."""
    from symkin.description.domain import domain_problems, parameter_problem
    from symkin.description.expressions import ExpressionError, parse_expression

    robot = model.robot
    known = {p.name: p for p in robot.parameters}
    values = robot.defaults()  # what the generated code takes for a parameter not given
    out: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise SymkinError(f"{option} {item!r}: expected NAME=VALUE")
        if name not in known:
            raise SymkinError(f"{option} {item!r}: {robot.name} has no parameter "
                              f"{name!r} (parameters: {', '.join(known)})")
        try:
            value = parse_expression(text, {})
        except ExpressionError as exc:
            raise SymkinError(f"{option} {item!r}: {exc}") from None
        problem = parameter_problem(known[name], float(value))
        if problem:
            raise SymkinError(f"{option} {item!r}: {name} {problem}")
        out[name] = float(value)
        values[known[name].symbol] = value
    problems = domain_problems(robot, values)
    if problems:
        where, message = problems[0]
        raise SymkinError(f"{option} {' '.join(items)}: with these values, {where}: {message}")
    return out


def _check_times(args: argparse.Namespace) -> None:
    import math

    from symkin.sim.integrators import MAX_STEPS
    from symkin.sim.trajectories import TRAJECTORIES

    if not (math.isfinite(args.dt) and args.dt > 0):
        raise SymkinError(f"--dt must be a positive number of seconds, got {args.dt}")
    if args.T is not None and not (math.isfinite(args.T) and args.T > 0):
        raise SymkinError(f"--T must be a positive number of seconds, got {args.T}")
    duration = args.T or (10.0 if args.trajectory is None
                          else TRAJECTORIES[args.trajectory]().duration)
    steps = duration / args.dt
    if steps > MAX_STEPS:
        raise SymkinError(f"a duration of {duration} s with --dt {args.dt} is {steps:.3g} "
                          f"steps (at most {MAX_STEPS:,})")
    if steps < 1 or abs(round(steps) - steps) > 1e-9 * steps:
        raise SymkinError(f"the duration {duration} s (--T) is not a whole number of "
                          f"--dt {args.dt} steps")
    if args.seed < 0 or args.samples < 1:
        raise SymkinError(f"--seed must be >= 0 and --samples at least 1, got {args.seed}, "
                          f"{args.samples}")


def _monte_carlo(args: argparse.Namespace, model: KinematicModel, module) -> int:
    import numpy as np

    from symkin.description.expressions import ExpressionError, parse_expression
    from symkin.sim import study
    from symkin.sim.trajectories import TRAJECTORIES

    try:
        spread = float(parse_expression(args.misalign_spread, {}))
    except ExpressionError as exc:
        raise SymkinError(f"--misalign-spread {args.misalign_spread!r}: {exc}") from None
    if not spread > 0:
        raise SymkinError("--misalign-spread must be a positive angle, e.g. 1deg")
    start = time.perf_counter()

    def progress(done: int, total: int) -> None:  # one line per chunk of rollouts
        if not args.quiet:
            elapsed = time.perf_counter() - start
            print(f"  rollouts {done:,}/{total:,}: {elapsed:.1f} s, about "
                  f"{elapsed * (total - done) / done:.0f} s left", file=sys.stderr, flush=True)

    if not args.quiet:
        print(f"  {args.samples:,} rollouts with delta ~ N(0, ({np.degrees(spread):g} deg)^2), "
              f"{min(args.samples, study.CHUNK):,} at a time", file=sys.stderr, flush=True)
    if args.trajectory is not None:
        kwargs = {"duration": args.T} if args.T else {}
        final = study.monte_carlo(model, module, spread, args.samples, args.seed,
                                  trajectory=TRAJECTORIES[args.trajectory](**kwargs),
                                  dt=args.dt, integrator=args.integrator, progress=progress)
    else:
        final = study.monte_carlo(model, module, spread, args.samples, args.seed,
                                  prim=study.primitive(model, module, args.primitive),
                                  dt=args.dt, duration=args.T or 10.0,
                                  integrator=args.integrator, progress=progress)
    stats = study.error_statistics(final)
    print(f"{model.robot.name}: final position error of {args.samples} robots with random "
          f"mounting errors (sigma {np.degrees(spread):g} deg per wheel, not modelled):")
    print("  " + ", ".join(f"{key} {value:.4e} m" for key, value in stats.items()))
    print(f"  simulated with the {study.model_label(model)}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    try:
        return _simulate(args)
    except ValueError as exc:  # e.g. a duration that is not a whole number of steps
        raise SymkinError(str(exc)) from None


def _simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from symkin.sim import plots, study
    from symkin.sim.trajectories import TRAJECTORIES
    from symkin.verify.check import numpy_target

    if (args.primitive is None) == (args.trajectory is None):
        raise SymkinError("give exactly one of --primitive NAME and --trajectory NAME")
    plot_format = plots.figure_format(args.plot) if args.plot else None  # before any work
    if args.csv and args.plot and Path(args.csv).resolve() == Path(args.plot).resolve():
        raise SymkinError(f"--csv and --plot name the same file {args.plot!r}")
    _check_times(args)
    if args.misalign_spread is not None:
        given = [o for o, v in (("--csv", args.csv), ("--plot", args.plot), ("--set", args.set),
                                ("--hold-heading", args.hold_heading),
                                ("--neglect-misalignment", args.neglect_misalignment)) if v]
        if given:
            raise SymkinError(f"{given[0]} is not available with --misalign-spread (the "
                              "Monte Carlo run reports the distribution of the final error)")
    mujoco = args.engine == "mujoco"
    if mujoco and args.integrator is not None:
        raise SymkinError("--integrator applies to the kinematic engine; MuJoCo integrates "
                          "with its own (implicitfast, physics.timestep)")
    args.integrator = args.integrator or "euler"
    if mujoco and args.misalign_spread is not None:
        raise SymkinError("--misalign-spread runs the kinematic model only (--engine kinematic)")
    if mujoco and args.model is not None:
        raise SymkinError("--model chooses the kinematic model's forward kinematics; MuJoCo "
                          "simulates the robot's wheel contacts (--engine kinematic)")
    if mujoco:
        from symkin.physics import engine

        engine.mujoco_module()  # before any work: says how to install it
    model = derive(study.model_robot(_load_robot(args), args.model))
    module = numpy_target(model, None)
    params = _assignments(model, args.set, "--set")
    if args.misalign_spread is not None:
        return _monte_carlo(args, model, module)
    steps = (args.T or 10.0) / args.dt
    # long kinematic runs and every physics run show progress
    progress = _Progress(args.quiet or (steps < 100_000 and not mujoco))
    how = "mujoco" if mujoco else args.integrator
    label = "physics (MuJoCo)" if mujoco else f"kinematic ({args.integrator})"
    if args.primitive is not None:
        prim = study.primitive(model, module, args.primitive)
        with progress.step(f"  {'simulating' if mujoco else 'integrating'} {prim.name}"):
            if mujoco:
                run = engine.run_primitive(model, module, prim, args.dt, args.T or 10.0,
                                           params)
            else:
                run = study.run_primitive(module, prim, args.dt, args.T or 10.0,
                                          args.integrator, params)
        title = f"{model.robot.name}: primitive ({prim.label}) {prim.description}"
        u = study.primitive_inputs(module, prim, params)
        n = len(model.speeds)
        steer = np.broadcast_to(u[n:], (len(run.times), len(u) - n)) if len(u) > n else None
        curves = [plots.Curve(label, run.poses, None, steer)]
    else:
        kwargs = {"tangent_heading": not args.hold_heading}
        if args.T:
            kwargs["duration"] = args.T
        trajectory = TRAJECTORIES[args.trajectory](**kwargs)
        if args.hold_heading and not model.structure.holonomic:
            raise SymkinError(f"--hold-heading needs a holonomic robot; {model.robot.name} is "
                              f"type {model.structure.campion_type}")
        command_params = {} if args.neglect_misalignment else params
        study.check_steering(model, module, trajectory, command_params)  # before any output
        with progress.step(f"  {'simulating' if mujoco else 'integrating'} the "
                           f"{trajectory.name}"):
            if mujoco:
                run = engine.run_trajectory(model, module, trajectory, args.dt, params,
                                            command_params)
            else:
                run = study.run_trajectory(model, module, trajectory, args.dt,
                                           args.integrator, params, command_params)
        if not np.all(np.isfinite(run.poses)):
            raise SymkinError("the simulation produced non-finite poses (singular parameters "
                              "or commands?)")
        m = run.metrics()
        print(f"{model.robot.name}, {trajectory.name}, {how}, dt = {args.dt} s: "
              f"position RMSE {float(m['rmse']):.3e} m, final {float(m['final']):.3e} m, "
              f"max {float(m['max']):.3e} m")
        title = f"{model.robot.name}: {trajectory.name}, open loop"
        steer = None
        if model.steers:  # the commanded steering inputs, for the robot drawn on the path
            with warnings.catch_warnings():  # within the limits: checked above
                warnings.simplefilter("ignore")
                u = np.asarray(study.open_loop_commands(module, trajectory, command_params)(
                    run.times), dtype=float)
            steer = u[:, len(model.speeds):]
        curves = [plots.Curve("ideal", run.reference), plots.Curve(label, run.poses, None, steer)]
    if not np.all(np.isfinite(run.poses)):
        raise SymkinError("the simulation produced non-finite poses (singular parameters?)")
    end = run.poses[-1]
    x, y, theta = (round(float(v), 6) + 0.0 for v in end)  # no "-0.000000" for a rounding error
    print(f"final pose: x = {x:.6f} m, y = {y:.6f} m, theta = {theta:.6f} rad")
    if args.model is not None:
        print(f"simulated with the {study.model_label(model)}")
    outputs: list[tuple[Path, str | bytes]] = []  # rendered first, then written as one set
    if args.csv:
        header, columns = ["t", "x", "y", "theta"], [run.times, *run.poses.T]
        if run.reference is not None:
            header += ["x_ref", "y_ref", "theta_ref"]
            columns += [*run.reference.T]
        outputs.append((Path(args.csv), study.csv_text(header, columns)))
    if args.plot:
        outputs.append((Path(args.plot), plots.plot_paths(
            title, curves, plots.footprint(model, params), fmt=plot_format)))
    if outputs:
        from symkin.files import write_set

        write_set(outputs)
        for name in (args.csv, args.plot):
            if name:
                print(name)
    return 0


def _positive(value: float | None, option: str, unit: str = "seconds",
              allow_zero: bool = False) -> None:
    """A finite positive (or, with ``allow_zero``, non-negative) option value, or the error."""
    import math

    if value is not None and not (math.isfinite(value) and (value > 0 or (
            allow_zero and value == 0))):
        kind = "non-negative" if allow_zero else "positive"
        raise SymkinError(f"{option} must be a {kind} number{' of ' + unit if unit else ''}, "
                          f"got {value:g}")


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from symkin.calibration import Options, calibrate, read_log
    from symkin.calibration.report import calibrated_description, format_report, residual_figure
    from symkin.files import write_set
    from symkin.sim.plots import figure_format

    if args.plan:
        return _calibration_plan(args)
    if args.log is None:
        raise SymkinError("calibrate: give a LOG (a .csv file or a ROS 2 bag) after the "
                          "robot, or --plan for the run to record")
    if args.csv is not None or args.side is not None:
        raise SymkinError(f"{'--csv' if args.csv is not None else '--side'} applies to "
                          "--plan only")
    if args.out is not None and Path(args.out).suffix != ".toml":
        raise SymkinError(f"--out {args.out}: a description is a .toml file")
    fmt = figure_format(args.plot) if args.plot else None
    _positive(args.window, "--window")
    _positive(args.max_offset, "--max-offset", allow_zero=True)
    _positive(args.counts_per_rev, "--counts-per-rev", unit="")
    if args.time_offset == "auto":
        offset = None if args.max_offset else 0.0  # no range to search: no offset
    else:
        try:
            offset = float(args.time_offset)
        except ValueError:
            raise SymkinError(f"--time-offset {args.time_offset!r}: expected 'auto' or a "
                              "number of seconds") from None
        if offset != offset or abs(offset) == float("inf"):
            raise SymkinError(f"--time-offset {args.time_offset!r}: not a finite number")
    params = None
    if args.params is not None:
        params = [p.strip() for p in args.params.split(",") if p.strip()]
        if not params:
            raise SymkinError("--params: name at least one parameter")
    from symkin.sim.study import model_robot

    robot = model_robot(_load_robot(args), args.model)
    model = _derive(args, robot=robot)
    log = read_log(args.log, model, args.counts_per_rev, args.joint_topic, args.pose_topic)
    with _Progress(args.quiet).step(f"calibrating {robot.name} from {args.log}"):
        cal = calibrate(model, log, Options(params=params, time_offset=offset,
                                            max_offset=args.max_offset, window=args.window))
    files: list[tuple[Path, str | bytes]] = []
    if args.out:
        files.append((Path(args.out), calibrated_description(robot, cal, args.log)))
    if fmt:
        files.append((Path(args.plot), residual_figure(cal, fmt)))
    sys.stdout.write(format_report(cal))
    for path in write_set(files):
        print(path)
    return 0


def _calibration_plan(args: argparse.Namespace) -> int:
    from symkin.calibration.plan import excitation_plan
    from symkin.files import write_set

    if args.log is not None:
        raise SymkinError("--plan takes the robot only: it prints the run to record (give "
                          "--csv FILE for its trajectory)")
    for option in ("out", "plot"):
        if getattr(args, option) is not None:
            raise SymkinError(f"--{option} applies to a calibration, not to --plan (--csv "
                              "writes the plan's trajectory)")
    from symkin.calibration.identify import identifiable
    from symkin.calibration.odometry import casadi_module
    from symkin.calibration.unknowns import default_unknowns, resolve_unknowns
    from symkin.sim.study import model_robot

    _positive(args.side, "--side", unit="metres")
    robot = model_robot(_load_robot(args), args.model)
    model = _derive(args, robot=robot)
    params = [p.strip() for p in args.params.split(",") if p.strip()] if args.params else None
    # what no run can identify is said first, and the plan excites the rest
    module = casadi_module(model)
    wanted = (default_unknowns(model, offset=False) if params is None
              else resolve_unknowns(model, params, offset=False))
    kept, held = identifiable(model, module, wanted)
    for h in held:
        print(f"no run identifies {h.name}: {h.reason}")
    if not kept:
        names = ", ".join(u.name for u in wanted)
        raise SymkinError(f"{robot.name}: no run identifies any of {names}")
    plan = excitation_plan(model, [u.name for u in kept],
                           **({"side": args.side} if args.side else {}))
    sys.stdout.write(plan.describe())
    if args.csv:
        for path in write_set([(Path(args.csv), plan.csv_text())]):
            print(path)
    return 0


def _cmd_verify_doc(args: argparse.Namespace) -> int:
    from symkin.verify.doc_check import format_report, verify_document
    from symkin.verify.doc_scan import document_format

    path = Path(args.file)
    markdown = document_format(path) == "markdown"  # refuses other files before any work
    if not path.is_file():
        raise SymkinError(f"{path}: no such document")
    given = _load_robot(args) if args.robot else None
    models: dict[str, KinematicModel] = {}

    def load(name: str) -> Robot:
        if given is not None:
            if name != given.name:
                raise SymkinError(f"{path}: a marker names the robot {name!r} but --robot "
                                  f"is {given.name!r}")
            return given
        if name in list_presets():
            return load_robot(name)
        beside = path.parent / f"{name}.toml"
        if beside.is_file():
            return load_robot(str(beside))
        raise SymkinError(f"{path}: a marker names the robot {name!r}, which is no preset and "
                          f"has no {beside}: give --robot DESCRIPTION")

    def derive_once(robot: Robot) -> KinematicModel:
        if robot.name not in models:
            with _Progress(args.quiet).step(f"deriving {robot.name}"):
                models[robot.name] = derive(robot)
        return models[robot.name]

    results, unmarked = verify_document(path, load, derive_once)
    report, passed = format_report(path, results, unmarked, markdown,
                                   given.name if given else None)
    print(report)
    return 0 if passed else 1


def _cmd_paper(args: argparse.Namespace) -> int:
    from symkin.sim.paper import write_paper

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  {message} ...", file=sys.stderr, flush=True)

    from symkin.sim.paper import PaperSettings

    start = time.perf_counter()
    settings = PaperSettings(model=args.model)
    report = write_paper(Path(args.out), settings, progress=progress)
    if not args.quiet:
        print(f"  done in {time.perf_counter() - start:.1f} s: Table 6 under the paper and "
              f"the contact model, the Monte Carlo analysis under the "
              f"{settings.monte_carlo_model()}", file=sys.stderr)
    print(report)
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="symkin",
        description="Symbolic kinematics of wheeled mobile robots: derive once, export "
        "NumPy, C, CasADi and LaTeX from a wheel-by-wheel description.",
    )
    parser.add_argument("--version", action="version", version=f"symkin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robot_help = ("a preset name (see 'symkin list'), a .toml description, or a URDF/xacro "
                  "file (.urdf, .xacro) imported with the URDF options")
    urdf = argparse.ArgumentParser(add_help=False)
    group = urdf.add_argument_group("URDF/xacro input (see 'symkin import')")
    group.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                       help="a xacro argument (repeatable; the file's <xacro:arg> defaults "
                       "hold for the others)")
    group.add_argument("--package-dir", action="append", default=[], metavar="PACKAGE=DIR",
                       help="where $(find PACKAGE) points (repeatable; there is no ROS "
                       "installation to ask)")
    group.add_argument("--swedish", action="append", default=[], metavar="[JOINT=]ANGLE",
                       help="the wheel on JOINT is a Swedish (mecanum/omni) wheel with roller "
                       "angle gamma, e.g. front_left_wheel_joint=-45deg; ANGLE alone: every "
                       "wheel, in the mecanum X pattern (front-left and rear-right -ANGLE, the "
                       "others +ANGLE; 0 for omniwheels) (repeatable)")
    group.add_argument("--driven", metavar="JOINT,...",
                       help="the driven wheel joints (default: those the file's ros2_control "
                       "or transmissions actuate, or every wheel if it says nothing)")
    group.add_argument("--steered", metavar="JOINT,...",
                       help="vertical-axis joints that steer the wheel below them (a swerve "
                       "module the file does not say is actuated)")
    group.add_argument("--castor", metavar="JOINT,...",
                       help="vertical-axis joints that swivel a castor (not actuated)")
    group.add_argument("--wheel-order", metavar="JOINT,...",
                       help="the wheels by their joints (a ball castor: its fixed joint) in the "
                       "order of u (default: the URDF's joint order)")
    group.add_argument("--base", metavar="LINK", help="the body frame's link (default: the "
                       "root link, or the link a floating/planar root joint holds)")
    group.add_argument("--name", metavar="NAME", help="the robot's name (default: the URDF's "
                       "<robot name>, made an identifier)")

    p = sub.add_parser("list", help="list the built-in robots")
    p.set_defaults(func=_cmd_list)

    p = sub.add_parser("import", parents=[urdf], help="write a symkin description of a "
                       "URDF or xacro robot (wheels, steering, castors; every decision as a "
                       "comment)")
    p.add_argument("robot", metavar="FILE", help="a .urdf or .xacro file")
    p.add_argument("--out", metavar="ROBOT.toml", help="write the description here (default: "
                   "print it)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")
    p.set_defaults(func=_cmd_import)

    p = sub.add_parser("show", parents=[urdf], help="print the derived model in the terminal")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--misaligned", action="store_true",
                   help="show the forms with mounting misalignments instead of the nominal ones")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="inputs as tangential wheel speeds r*phidot in m/s (default) or "
                   "angular speeds phidot in rad/s")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("derive", parents=[urdf],
                       help="derive a robot and write code for the chosen targets")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--emit", default="all", metavar="TARGETS",
                   help="comma-separated targets (numpy,c,casadi,latex,markdown,mjcf,ros2) or "
                   "'all' (default: every target that applies to the robot)")
    p.add_argument("--out", default="generated", metavar="DIR",
                   help="output folder; files go to DIR/<robot>/ (default: generated)")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="inputs as tangential wheel speeds r*phidot in m/s (default) or "
                   "angular speeds phidot in rad/s")
    p.add_argument("--precision", choices=("double", "float"), default="double",
                   help="default real type of the C header (<ROBOT>_REAL; default double)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_derive)
    p = sub.add_parser("simulate", parents=[urdf], help="integrate q_dot = f(q, u) for a "
                       "motion primitive or an open-loop reference trajectory")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--primitive", metavar="NAME", help="a motion primitive (name or letter): "
                   "the paper's Tables 1-4 for its four presets, derived from the model for any "
                   "other robot (an unknown name lists them)")
    p.add_argument("--trajectory", choices=("circle", "lemniscate"),
                   help="open-loop execution of a reference trajectory (commands from the IK)")
    p.add_argument("--dt", type=float, default=0.01, help="integration step, s (default 0.01)")
    p.add_argument("--T", type=float, default=None,
                   help="duration, s (default: 10 for primitives, the trajectory's own)")
    p.add_argument("--integrator", choices=("euler", "rk4", "exact"), default=None,
                   help="explicit Euler (the paper's ode1, default), RK4, or the exact arc "
                   "(kinematic engine only)")
    p.add_argument("--engine", choices=("kinematic", "mujoco"), default="kinematic",
                   help="integrate the kinematic model (default) or run the robot's MJCF "
                   "model in MuJoCo with the same commands (needs symkin[physics])")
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
                   help="Monte Carlo rollouts (default 1000), computed in batches of 10,000 "
                   "with a progress line per batch")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument("--model", choices=("paper", "contact"), default=None,
                   help="the forward kinematics the robot is simulated with (kinematic "
                   "engine; default: the description's own robot.forward): 'paper', the ideal "
                   "model (the description's rule, least squares if it is 'contact'), or "
                   "'contact', the contact model (a misaligned or over-constrained robot "
                   "slips, e.g. drifts sideways)")
    p.add_argument("--csv", metavar="FILE", help="write t, pose (and reference) as CSV")
    p.add_argument("--plot", metavar="FILE", help="write a figure of the path, PNG, PDF or "
                   "SVG as the suffix says (with --csv: both or neither are written)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("calibrate", parents=[urdf],
                       help="estimate misalignments, wheel radii and track from a logged run "
                       "(or --plan: the run to record)")
    p.add_argument("robot", help=robot_help)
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
                   help="odometry window length, s (default 2)")
    p.add_argument("--counts-per-rev", type=float, metavar="N", help="encoder counts per "
                   "wheel revolution: the log's ticks_<wheel> columns (bags: joint positions) "
                   "are counts")
    p.add_argument("--joint-topic", metavar="TOPIC", help="bags: the sensor_msgs/JointState "
                   "topic (default /joint_states)")
    p.add_argument("--pose-topic", metavar="TOPIC", help="bags: the reference pose topic, "
                   "nav_msgs/Odometry or geometry_msgs/PoseStamped (default /ground_truth)")
    p.add_argument("--model", choices=("paper", "contact"), default=None,
                   help="the forward kinematics fitted (default: the description's own "
                   "rule): 'paper', the ideal model, or 'contact', the contact model, in "
                   "which a misaligned wheel makes the robot drift sideways (a differential "
                   "drive's misalignments are identifiable only there); the calibrated "
                   "description then says forward = \"contact\"")
    p.add_argument("--plan", action="store_true", help="print an excitation run that makes the "
                   "parameters identifiable (UMBmark squares for a differential drive)")
    p.add_argument("--side", type=float, metavar="METRES", help="--plan: the square's side "
                   "(default 4 m)")
    p.add_argument("--csv", metavar="FILE", help="--plan: write the run's trajectory and "
                   "inputs as CSV")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_calibrate)

    p = sub.add_parser("paper", help="reproduce the kinematic part of the paper's Section 5: "
                       "report.md with Tables 1-6, figures and their CSV data")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--model", choices=("paper", "contact"), default=None,
                   help="the forward kinematics of the Monte Carlo tolerance analysis "
                   "(default: each preset's own rule, the paper model); Table 6 is computed "
                   "under both")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_paper)

    p = sub.add_parser("verify-doc", parents=[urdf],
                       help="check the equations of a Markdown or LaTeX document, where "
                       "marked, against the derived model",
                       description="Check the marked equations of a Markdown (.md) or LaTeX "
                       "(.tex) document against the derived model. Mark an equation with a "
                       "comment on the line before it: '<!-- symkin: ROBOT KIND [OPTIONS] -->' "
                       "in Markdown, '%% symkin: ROBOT KIND [OPTIONS]' in LaTeX. KIND: J, "
                       "jsharp, Sigma, C1, B, ik, fk, fk_global, ik_global, dfdq, dfdu, "
                       "coupling, effective_track, or define (a symbol for the equations "
                       "after it). OPTIONS: delta=0 (every misalignment), NAME=EXPR (a "
                       "parameter or input by name, or a symbol of the document by its LaTeX "
                       "spelling, e.g. k=L+W). Exit 0 when every marked equation holds, 1 on "
                       "a mismatch, an unreadable equation or none marked.")
    p.add_argument("file", metavar="FILE", help="the document (.md or .tex)")
    p.add_argument("--robot", help="the robot the markers name: " + robot_help +
                   " (default: the preset, or ROBOT.toml beside the document)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_verify_doc)

    p = sub.add_parser("check", parents=[urdf],
                       help="compare every generated function with the SymPy model "
                       "in 30-digit precision, and check the model's identities")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--samples", type=int, default=20, help="random samples (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--targets", default="numpy,casadi,c,mjcf", metavar="TARGETS",
                   help="comma-separated targets to check (default numpy,casadi,c,mjcf; C is "
                   "compiled with the system compiler, skipped with a notice if there is none; "
                   "MJCF needs MuJoCo)")
    p.add_argument("--generated", metavar="DIR",
                   help="check the files in DIR/<robot>/ instead of freshly rendered ones")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="the wheel-speed convention the files were generated with")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_check)
    return parser


# options whose value may start with '-' ("-1deg", "-0.5"): argparse would take it for an option
_SIGNED_OPTIONS = ("--misalign-spread", "--dt", "--T", "--samples", "--seed", "--swedish",
                   "--time-offset")


def _join_signed_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _SIGNED_OPTIONS and i + 1 < len(argv) and \
                re.match(r"-[0-9.]", argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """The ``symkin`` command; ``argv`` None: this process is the command (its arguments
    are ``sys.argv``), and it ends when ``main`` returns."""
    program = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    if program:
        # what is alive now (modules, SymPy's tables) lives until the process ends: the
        # collector need not traverse it again and again while a model is derived
        gc.freeze()
    try:
        return _main(argv)
    finally:
        if program:
            # nor once more at exit (a tenth of a second for a derived model): the process
            # ends now and the system frees its memory
            gc.freeze()


def _main(argv: list[str]) -> int:
    args = _parser().parse_args(_join_signed_values(argv))
    # SIGTERM unwinds like SIGINT does, so temporary files and folders are removed
    signal.signal(signal.SIGTERM, raise_terminated)
    redeliver_swallowed_signals()
    try:
        return int(args.func(args))
    except SymkinError as exc:
        print(f"symkin: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as exc:  # an output folder that is a file, read-only, full disk, ...
        where = exc.filename or ""
        print(f"symkin: error: {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("symkin: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("symkin: terminated", file=sys.stderr)
        return 143
