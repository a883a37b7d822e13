"""``symkin list``: the built-in robots with their structural class and wheels."""

from __future__ import annotations

import argparse

from symkin.cli.common import Parents

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("list", help="list the built-in robots")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import symkin.derivation as derivation
    from symkin.description import list_presets, load_robot

    rows = []
    for name in list_presets():
        robot = load_robot(name)
        s = derivation.derive(robot).structure
        rows.append((name, f"({s.mobility},{s.steerability})",
                     "holonomic" if s.holonomic else "non-holonomic",
                     str(len(robot.wheels)), str(len(robot.driven)), robot.title))
    header = ("robot", "type", "mobility", "wheels", "driven", "description")
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
    for row in [header] + rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    return 0
