"""``symkin import FILE``: a symkin description of a URDF or xacro robot."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from symkin.cli.common import Parents, import_options, warn
from symkin.errors import SymkinError
from symkin.files import check_destinations

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("import", parents=[parents.urdf, parents.quiet],
                       help="write a symkin description of a URDF or xacro robot (wheels, "
                       "steering, castors; every decision as a comment)")
    p.add_argument("robot", metavar="FILE", help="a .urdf or .xacro file")
    p.add_argument("--out", metavar="ROBOT.toml", help="write the description here (default: "
                   "print it)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import symkin.derivation as derivation
    from symkin.files import write_set
    from symkin.urdf import in_urdf_terms, load_urdf, wheel_joints

    check_destinations(files={"--out": args.out})
    if args.out is not None and Path(args.out).suffix != ".toml":
        raise SymkinError(f"--out {args.out}: a description is a .toml file")
    # the description it writes loads and derives (or the error is the model's, now)
    robot, imported = load_urdf(Path(args.robot), import_options(args))
    try:
        model = derivation.derive(robot)
    except SymkinError as exc:
        raise SymkinError(in_urdf_terms(str(exc), wheel_joints(robot))) from None
    for warning in imported.warnings:
        warn(f"{args.robot}: {warning}")
    for warning in model.warnings():
        warn(f"{robot.name}: {warning}")
    if not args.quiet:
        castors = sum(not w.kind.constrains for w in robot.wheels)
        print(f"  {robot.name}: {len(robot.wheels) - castors} wheels ({len(robot.driven)} "
              f"driven) and {castors} castor{'s' * (castors != 1)}, structural class "
              f"{model.structure.describe()}", file=sys.stderr)
    if args.out is None:
        sys.stdout.write(imported.text)
        return 0
    out = Path(args.out)
    write_set([(out, imported.text)])
    print(out)
    return 0
