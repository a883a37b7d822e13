"""``NAME=VALUE`` assignments of a robot's parameters (``symkin simulate --set``), read in the
description's value grammar and validated as the description's own values are."""

from __future__ import annotations

from collections.abc import Sequence

from symkin.description.domain import domain_problems, parameter_problem
from symkin.description.expressions import ExpressionError, parse_expression
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["parse_assignments"]


def parse_assignments(robot: Robot, items: Sequence[str], option: str) -> dict[str, float]:
    """``NAME=VALUE`` pairs (VALUE in the description grammar, e.g. ``2deg``: radians, SI
    units) -> {parameter name: value}, validated like the description's own values (a length
    stays positive, every wheel keeps a valid geometry with the others at their defaults).

    A mistake is a SymkinError of one line that starts with ``option`` (the flag the pairs
    came from, e.g. ``--set``) and the item.
    """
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
