"""``symkin check ROBOT``: every generated function against the 30-digit SymPy model."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from symkin.cli.common import LazyHelp, Parents, Progress, derive_model
from symkin.errors import SymkinError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    from symkin.targets import check_help

    p = sub.add_parser("check", parents=[parents.robot, parents.wheel_speed, parents.quiet],
                       help="compare every generated function with the SymPy model "
                       "in 30-digit precision, and check the model's identities")
    p.add_argument("--samples", type=int, default=20, help="random samples (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--targets", default=None, metavar="TARGETS", help=LazyHelp(check_help))
    p.add_argument("--generated", metavar="DIR",
                   help="check the files in DIR/<robot>/ instead of freshly rendered ones")
    p.set_defaults(func=run)


def _present(robot: str, generated: Path, available: list[str]) -> list[str]:
    """The checkable targets whose files ``generated/<robot>/`` holds (a notice names the
    others); refused when it holds none."""
    from symkin.targets import get

    present = [t for t in available if (generated / robot / get(t).check_file(robot)).is_file()]
    if not present:
        raise SymkinError(f"{generated / robot}: no file of a target check compares ("
                          f"{', '.join(get(t).check_file(robot) for t in available)})")
    missing = [t for t in available if t not in present]
    if missing:
        print(f"symkin: notice: checking {', '.join(present)} (the targets in "
              f"{generated / robot}; not generated there: {', '.join(missing)})",
              file=sys.stderr)
    return present


def run(args: argparse.Namespace) -> int:
    from symkin.targets import check_default, parse_targets
    from symkin.verify.check import format_table, run_check

    if args.samples < 1 or args.seed < 0:
        raise SymkinError(f"--samples must be at least 1 and --seed >= 0, got {args.samples}, "
                          f"{args.seed}")
    model = derive_model(args)
    generated = Path(args.generated) if args.generated else None
    if generated is not None and not (generated / model.robot.name).is_dir():
        raise SymkinError(f"{generated / model.robot.name}: no generated files for "
                          f"{model.robot.name} (run 'symkin derive' first)")
    available = check_default().split(",")
    if generated is not None and args.targets is None:
        available = _present(model.robot.name, generated, available)
    targets = parse_targets(args.targets if args.targets is not None else ",".join(available))
    unknown = [t for t in targets if t not in available]
    if unknown:
        raise SymkinError(f"check has no target {unknown[0]!r} (available: "
                          f"{', '.join(available)})")
    notices: list[str] = []
    with Progress(args.quiet).step(f"  checking {args.samples} samples"):
        rows = run_check(model, samples=args.samples, seed=args.seed, generated=generated,
                         targets=targets, notices=notices)
    for notice in notices:
        print(f"symkin: notice: {notice}", file=sys.stderr)
    print(format_table(model, rows))
    return 0 if all(r.passed for r in rows) else 1
