"""``symkin show ROBOT``: the derived model drawn in the terminal."""

from __future__ import annotations

import argparse

import sympy as sp

from symkin.cli.common import Parents, derive_model
from symkin.derivation.model import KinematicModel

__all__ = ["add_parser", "run", "PRETTY_NODES"]

PRETTY_NODES = 200  # a matrix with larger entries is shown through its named terms


def add_parser(sub: argparse._SubParsersAction, parents: Parents) -> None:
    p = sub.add_parser("show", parents=[parents.robot, parents.wheel_speed],
                       help="print the derived model in the terminal")
    p.add_argument("--misaligned", action="store_true",
                   help="show the forms with mounting misalignments instead of the nominal ones")
    p.set_defaults(func=run)


def _short(expr: sp.Expr) -> sp.Expr:
    """Folded constants (30-digit floats) with 6 digits, for reading."""
    return expr.xreplace({f: sp.Float(f, 6) for f in expr.atoms(sp.Float)})


def _pretty(label: str, matrix: sp.MatrixBase) -> str:
    short = sp.Matrix(matrix).applyfunc(_short)
    return f"{label} =\n{sp.pretty(short, use_unicode=True, wrap_line=False)}\n"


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


def run(args: argparse.Namespace) -> int:
    from symkin.derivation.contact import effective_track
    from symkin.printing.spec import default_values

    model = derive_model(args)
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
