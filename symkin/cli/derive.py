"""``symkin derive ROBOT``: code for the chosen targets in ``DIR/<robot>/``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from symkin.cli.common import Parents, Progress, derive_model, load_robot_argument
from symkin.errors import SymkinError
from symkin.files import check_destinations, write_files

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    from symkin.targets import emit_help

    p = sub.add_parser("derive", parents=[parents.robot, parents.wheel_speed, parents.quiet],
                       help="derive a robot and write code for the chosen targets")
    p.add_argument("--emit", default="all", metavar="TARGETS",
                   help=emit_help())
    p.add_argument("--out", default="generated", metavar="DIR",
                   help="output folder; files go to DIR/<robot>/ (default: generated)")
    p.add_argument("--precision", choices=("double", "float"), default="double",
                   help="default real type of the C header (<ROBOT>_REAL; default double)")
    p.add_argument("--ros-distro", choices=("jazzy", "humble"), default="jazzy",
                   help="parameter names of this ROS 2 distribution in the ros2 target "
                   "(default jazzy)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from symkin.targets import EmitOptions, inapplicable, means_all, parse_targets, render_targets

    check_destinations(folders={"--out": args.out})
    targets = parse_targets(args.emit)
    # a target that cannot describe this robot (ros2: no controller drives it) is an error when
    # named (before any work), and skipped with a notice under --emit all
    robot = load_robot_argument(args)
    folder = Path(args.out) / robot.name
    check_destinations(folders={"--out": str(folder)})
    skipped = {t: inapplicable(robot, t) for t in targets}
    for reason in skipped.values():
        if reason is not None and not means_all(args.emit):
            raise SymkinError(reason)
    model = derive_model(args, report=True, robot=robot)
    progress = Progress(args.quiet)
    options = EmitOptions(precision=args.precision, ros_distro=args.ros_distro)
    files: list[tuple[str, str]] = []
    for target in targets:
        if skipped[target] is not None:
            print(f"symkin: notice: {target} skipped: {skipped[target]}", file=sys.stderr)
            continue
        with progress.step(f"  rendering {target}"):
            files += render_targets(model, [target], options)
    written = write_files(folder, files)
    if not args.quiet:
        print(f"  {len(written)} file{'s' * (len(written) != 1)} in {folder.resolve()}{os.sep}",
              file=sys.stderr)
    for path in written:
        print(path)
    return 0
