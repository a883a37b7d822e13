"""``symkin verify-doc FILE...``: the marked equations of documents against the derived model."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from symkin.cli.common import ROBOT_HELP, Parents, Progress, load_robot_argument
from symkin.derivation.model import KinematicModel
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("verify-doc", parents=[parents.urdf, parents.quiet],
                       help="check the equations of Markdown or LaTeX documents, where "
                       "marked, against the derived model",
                       description="Check the marked equations of Markdown (.md) or LaTeX "
                       "(.tex) documents against the derived model (one report per document, "
                       "each robot derived once). Mark an equation with a "
                       "comment on the line before it: '<!-- symkin: ROBOT KIND [OPTIONS] -->' "
                       "in Markdown, '%% symkin: ROBOT KIND [OPTIONS]' (one or more %) in "
                       "LaTeX; aligned, split and gathered blocks, rows and equations joined "
                       "by \\quad are read one equation each. KIND: J, "
                       "jsharp, Sigma, C1, B, ik, fk, fk_global, ik_global, dfdq, dfdu, "
                       "coupling, effective_track, or define (a symbol for the equations "
                       "after it). OPTIONS: delta=0 (every misalignment), NAME=EXPR (a "
                       "parameter or input by name, or a symbol of the document by its LaTeX "
                       "spelling, e.g. k=L+W), SPELLING=NAME (the document's name of a "
                       "symbol or quantity, e.g. \\ell=L, \\dot\\varphi=u), and the "
                       "document's conventions: speeds=rad/s, order=WHEEL,..., "
                       "twist=omega,vx,vy, rotation=world_to_body. Exit 0 when every marked "
                       "equation of every document holds, 1 on a mismatch, an unreadable "
                       "equation or a document with none marked.")
    p.add_argument("files", metavar="FILE", nargs="+", help="a document (.md or .tex)")
    p.add_argument("--robot", help="the robot the markers name: " + ROBOT_HELP +
                   " (default: the preset, or ROBOT.toml beside the document)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import symkin.derivation as derivation
    from symkin.verify.doc_check import format_report, verify_document
    from symkin.verify.doc_scan import document_format

    paths = [Path(f) for f in args.files]
    formats = {}
    for path in paths:  # every document refused before any work
        formats[path] = document_format(path)
        if not path.is_file():
            raise SymkinError(f"{path}: no such document")
    given = load_robot_argument(args) if args.robot else None
    models: dict[str, KinematicModel] = {}

    def derive_once(robot: Robot) -> KinematicModel:
        if robot.name not in models:
            with Progress(args.quiet).step(f"deriving {robot.name}"):
                models[robot.name] = derivation.derive(robot)
        return models[robot.name]

    passed = True
    for path in paths:
        results, unmarked = verify_document(path, _loader(path, given), derive_once)
        report, ok = format_report(path, results, unmarked, formats[path] == "markdown",
                                   given.name if given else None)
        print(report)
        passed = passed and ok
    return 0 if passed else 1


def _loader(path: Path, given: Robot | None) -> Callable[[str], Robot]:
    """The robot a marker of document ``path`` names: ``--robot``'s (``given``), else a
    preset, else ``<name>.toml`` beside the document."""
    from symkin.description import list_presets, load_robot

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

    return load
