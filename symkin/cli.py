"""Command line: ``symkin list | show ROBOT | derive ROBOT [--emit ...] [--out DIR]``.

User mistakes (unknown robot or target, invalid description) print one line on stderr and exit
with code 2; no traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import sympy as sp

from symkin.derivation import derive
from symkin.derivation.model import WHEEL_SPEEDS, KinematicModel
from symkin.description import list_presets, load_robot
from symkin.errors import SymkinError
from symkin.files import write_files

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


def _pretty(label: str, matrix: sp.MatrixBase) -> str:
    return f"{label} =\n{sp.pretty(matrix, use_unicode=True, wrap_line=False)}\n"


def _cmd_show(args: argparse.Namespace) -> int:
    model = _derive(args)
    robot = model.robot
    print(f"{robot.title} ({robot.source})")
    print(f"structural class: {model.structure.describe()}")
    print("wheels: " + ", ".join(f"{w.name} ({w.type.value}{', driven' if w.driven else ''})"
                                 for w in robot.wheels))
    print("inputs u: " + ", ".join(f"{s.name} [{u}]"
                                   for s, u in zip(model.inputs, model.input_units)))
    print(f"forward kinematics: {model.forward.rule}\n")
    which = "misaligned" if args.misaligned else "nominal (delta = 0)"
    print(f"-- {which} --")
    if args.misaligned:
        print(_pretty("J", model.J))
        print("J# through named terms:")
        for term in model.jsharp.terms:
            print(f"  {term.symbol} = {sp.sstr(term.expr)}")
        print(_pretty("J#", model.jsharp.value))
    else:
        print(_pretty("J", model.nominal("J")))
        if model.sigma is not None:
            print(_pretty("Sigma", model.nominal("sigma")))
        print(_pretty("J#", model.nominal("jsharp")))
        print(_pretty("q_dot = f(q, u)", model.nominal("fk_global")))
    return 0


def _derive(args: argparse.Namespace) -> KinematicModel:
    progress = _Progress(getattr(args, "quiet", True))
    robot = load_robot(args.robot)
    with progress.step(f"deriving {robot.name}"):
        return derive(robot, wheel_speed=getattr(args, "wheel_speed", "tangential"))


def _cmd_derive(args: argparse.Namespace) -> int:
    from symkin.targets import EmitOptions, parse_targets, render_targets

    targets = parse_targets(args.emit)
    model = _derive(args)
    progress = _Progress(args.quiet)
    options = EmitOptions(precision=args.precision)
    files: list[tuple[str, str]] = []
    for target in targets:
        with progress.step(f"  rendering {target}"):
            files += render_targets(model, [target], options)
    folder = Path(args.out) / model.robot.name
    for path in write_files(folder, files):
        print(path)
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from symkin.verify.check import CHECK_TARGETS, format_table, run_check

    if args.samples < 1:
        raise SymkinError(f"--samples must be at least 1, got {args.samples}")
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


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="symkin",
        description="Symbolic kinematics of wheeled mobile robots: derive once, export "
        "NumPy, LaTeX (and more) from a wheel-by-wheel description.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robot_help = "a preset name (see 'symkin list') or a path to a .toml description"

    p = sub.add_parser("list", help="list the built-in robots")
    p.set_defaults(func=_cmd_list)

    p = sub.add_parser("show", help="print the derived model in the terminal")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--misaligned", action="store_true",
                   help="show the forms with mounting misalignments instead of the nominal ones")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="inputs as tangential wheel speeds r*phidot in m/s (default) or "
                   "angular speeds phidot in rad/s")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("derive", help="derive a robot and write code for the chosen targets")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--emit", default="all", metavar="TARGETS",
                   help="comma-separated targets (numpy,c,casadi,latex) or 'all' (default)")
    p.add_argument("--out", default="generated", metavar="DIR",
                   help="output folder; files go to DIR/<robot>/ (default: generated)")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="inputs as tangential wheel speeds r*phidot in m/s (default) or "
                   "angular speeds phidot in rad/s")
    p.add_argument("--precision", choices=("double", "float"), default="double",
                   help="default real type of the C header (<ROBOT>_REAL; default double)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_derive)
    p = sub.add_parser("check", help="compare every generated function with the SymPy model "
                       "in 30-digit precision, and check the model's identities")
    p.add_argument("robot", help=robot_help)
    p.add_argument("--samples", type=int, default=20, help="random samples (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--targets", default="numpy,casadi,c", metavar="TARGETS",
                   help="comma-separated targets to check (default numpy,casadi,c; C is "
                   "compiled with the system compiler, skipped with a notice if there is none)")
    p.add_argument("--generated", metavar="DIR",
                   help="check the files in DIR/<robot>/ instead of freshly rendered ones")
    p.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                   help="the wheel-speed convention the files were generated with")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_check)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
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
