"""``symkin paper --out DIR``: the kinematic part of the paper's Section 5 (the work is
``symkin.paper``'s)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from symkin.cli.common import Parents
from symkin.files import check_destinations

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("paper", parents=[parents.model, parents.physics, parents.cluster,
                                         parents.quiet],
                       help="reproduce the kinematic part of the paper's Section 5: "
                       "report.md with Tables 1-6, figures and their CSV data",
                       epilog="--model: the forward kinematics of the Monte Carlo tolerance "
                       "analysis (default: each preset's own rule, the paper model); Table 6 "
                       "is computed under both. --start: the physics runs of Table 5b, "
                       "Figures 13-15 and Table 6's other columns (Tables 5 and 6 give both "
                       "starts); --swedish-contact: the physics runs' Swedish wheels (the "
                       "Swedish wheel table gives both). --workers, --scheduler: where the "
                       "sensitivity sweep's MuJoCo runs go (dask.distributed).")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from symkin.paper import PaperSettings, write_paper

    check_destinations(folders={"--out": args.out})
    from symkin.physics.engine import mujoco_module
    from symkin.sweep.cluster import check_options, distributed_module

    check_options(args.workers, args.scheduler)

    mujoco_module()  # the physics columns: say how to install what is missing, before work
    distributed_module()

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  {message} ...", file=sys.stderr, flush=True)

    start = time.perf_counter()
    settings = PaperSettings(model=args.model, start=args.start or "rest",
                             swedish_contact=args.swedish_contact, workers=args.workers,
                             scheduler=args.scheduler)
    report = write_paper(Path(args.out), settings, progress=progress)
    if not args.quiet:
        print(f"  done in {time.perf_counter() - start:.1f} s: Table 6 under the paper and "
              f"the contact model, the Monte Carlo analysis under the "
              f"{settings.monte_carlo_model()}", file=sys.stderr)
    print(report)
    return 0
