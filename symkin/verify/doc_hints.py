"""Why a document's equation differs from the model: hints on a mismatch, and a definition
found wrong at the definition.

Hints, the first that applies:

* a convention under which the equation holds, found by checking it again: the wheel speeds'
  unit (``speeds=rad/s``), the twist's order (``twist=omega,vx,vy``), the rotation's direction
  (``rotation=world_to_body``), the wheel order (``order=...``, from rows or columns of the
  sides that are the same wheels in another order), with ``delta=0`` where the equation has no
  misalignment, and combinations of these;
* a row (or column) that is another wheel's;
* a constant factor between the sides (-1, 2, 1/2, ..., a parameter or its inverse);
* no misalignment in the equation: ``delta=0``.

A definition (``define``) is found wrong when two or more equations use it, every one of
them mismatches, and one value of the defined symbol at each sample point (solved from the
first, by the secant method) makes all of them hold.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import mpmath
import sympy as sp

from symkin.verify.doc_model import RobotState
from symkin.verify.doc_options import Conventions, conventions_of, speed_symbols
from symkin.verify.latex_math import Item

__all__ = ["Mismatch", "hints", "solve_definition"]

# holds(conventions, nominal): whether the equation holds with these conventions (and every
# misalignment 0 when nominal)
Holds = Callable[[Conventions, bool], bool]
_TWIST = ("vx", "vy", "omega")
_NICE = [(-1, "-1"), (2, "2"), (mpmath.mpf(1) / 2, "1/2"), (-2, "-2"),
         (-mpmath.mpf(1) / 2, "-1/2"), (4, "4"), (mpmath.mpf(1) / 4, "1/4")]
_RELATIVE = mpmath.mpf("1e-12")


@dataclass
class Mismatch:
    """Where the sides first differ: sample ``sample``, side ``side`` against the first, entry
    (i, j); the sides' values there and the evaluation context."""

    sample: int
    side: int
    i: int
    j: int
    values: list[mpmath.matrix]
    context: object
    line: int = 0  # the differing entry's line, from the equation's first


def _close(a: mpmath.mpf, b: mpmath.mpf) -> bool:
    return abs(a - b) <= _RELATIVE * max(1, abs(a), abs(b))


def _names(items: list[Item]) -> set[str]:
    out: set[str] = set()
    for item in items:
        if item.kind == "named":
            out.add(item.value)
        elif item.kind == "group":
            out |= _names(item.value)
    return out


def hints(state: RobotState, sides: list, used: set[sp.Symbol], conventions: Conventions,
          set_symbols: set[sp.Symbol], found: Mismatch, holds: Holds) -> list[str]:
    """The hints for a mismatch (see the module): a convention under which it holds (the
    fewest changes first), else what the values show."""
    model = state.model
    given = dict(w.split("=", 1) for w in conventions.words)
    nominal = not any(d in used or d in set_symbols for d in model.robot.misalignments)
    a, b = found.values[0], found.values[found.side]
    for change in _variants(state, given, sides, used, a, b):
        for nominal_too in ([False, True] if nominal else [False]):
            if not change and not nominal_too:
                continue
            if holds(conventions_of(model, {**given, **change}), nominal_too):
                if list(change) == ["order"] and a.rows * a.cols == 1:
                    return [_wheel_swap(state, change["order"], nominal_too)]
                words = (["delta=0"] if nominal_too else []) + \
                    [f"{k}={v}" for k, v in change.items()]
                meanings = [_MEANING[k](v) for k, v in change.items()]
                if nominal_too:
                    meanings.append("the equation has no misalignment: the nominal form")
                return [f"add {' '.join(words)} to the marker and it holds: "
                        + "; ".join(meanings)]
    out = []
    other = _other_wheel(state, a, b, found)
    if other:
        out.append(other)
    factor = _factor(state, a, b, found)
    if factor:
        out.append(factor)
    if nominal:
        out.append("the equation has no misalignment: add delta=0 to the marker to check "
                   "the nominal form")
    return out


MAX_VARIANTS = 400  # conventions tried on one mismatch


def _variants(state: RobotState, given: dict[str, str], sides: list, used: set[sp.Symbol],
              a: mpmath.matrix, b: mpmath.matrix) -> list[dict[str, str]]:
    """The conventions the marker does not state, combined, the fewest changes first
    (the empty change first: the marker's own with delta=0)."""
    model = state.model
    names = set().union(*(_names(items) for _, items in sides))
    wheels = _wheels(state)
    choices: dict[str, list[str | None]] = {}
    speeds_used = bool(names & {"inputs", "J", "jsharp", "dfdu"}) or \
        any(s in used for s in (*model.speeds, *speed_symbols(model)))
    if "speeds" not in given and model.speeds and speeds_used:
        choices["speeds"] = [None, "rad/s" if model.speed_unit == "m/s" else "m/s"]
    if "twist" not in given and names & {"twist", "J", "jsharp", "Sigma", "C1"}:
        choices["twist"] = [None] + [",".join(p) for p in itertools.permutations(_TWIST)
                                     if p != _TWIST]
    if "rotation" not in given and names & {"R", "R_T"}:
        choices["rotation"] = [None, "world_to_body"]
    if "order" not in given and len(wheels) >= 2 and speeds_used:
        identity = tuple(range(len(wheels)))
        if a.rows * a.cols == 1:  # one wheel's equation: another wheel's?
            orders = [tuple(j if k == i else i if k == j else k for k in identity)
                      for i, j in itertools.combinations(identity, 2)]
        elif len(wheels) <= 4:
            orders = [p for p in itertools.permutations(identity) if p != identity]
        else:
            orders = _orders(state, a, b)
        choices["order"] = [None] + [",".join(wheels[k].name for k in p) for p in orders]
    keys = list(choices)
    combos = [{k: v for k, v in zip(keys, picked) if v is not None}
              for picked in itertools.product(*(choices[k] for k in keys))]
    combos.sort(key=len)
    return combos[:MAX_VARIANTS]


def _wheel_swap(state: RobotState, order: str, nominal: bool) -> str:
    """One wheel's equation that holds with two wheels exchanged: it is the other's."""
    names = order.split(",")
    wheels = _wheels(state)
    a, b = [w.name for k, w in enumerate(wheels) if names[k] != w.name]
    return (f"it is wheel {b}'s equation, written for wheel {a} (or the document numbers "
            f"the wheels otherwise: add order={order}{' delta=0' if nominal else ''} to the "
            "marker)")


_MEANING = {
    "speeds": lambda v: f"the document's wheel speeds are in {v}"
    + (" (angular: the rim speed over the radius)" if v == "rad/s" else " (rim speeds)"),
    "twist": lambda v: f"its twist is ordered ({v.replace(',', ', ')})",
    "rotation": lambda v: "its R(theta) maps world to body (the transpose of symkin's)",
    "order": lambda v: f"its wheels are in the order {v.replace(',', ', ')}",
}


def _wheels(state: RobotState) -> list:
    return [w for w in state.model.robot.wheels if w.driven]


def _lines(m: mpmath.matrix, columns: bool) -> list[list[mpmath.mpf]]:
    if columns:
        return [[m[i, j] for i in range(m.rows)] for j in range(m.cols)]
    return [[m[i, j] for j in range(m.cols)] for i in range(m.rows)]


def _same(x: list, y: list) -> bool:
    return all(_close(p, q) for p, q in zip(x, y))


_ZERO = object()  # _ratio of two lines that are zero together


def _ratio(x: list, y: list):
    """The c with x = c y entry by entry (entries zero together), ``_ZERO`` if both are
    zero, None if there is none."""
    ratio = None
    for p, q in zip(x, y):
        if _close(q, 0) or _close(p, 0):
            if not (_close(q, 0) and _close(p, 0)):
                return None
            continue
        if ratio is None:
            ratio = p / q
        elif not _close(p / q, ratio):
            return None
    return _ZERO if ratio is None else ratio


def _proportional(x: list, y: list) -> bool:
    """x = c y for one c (entries zero together)."""
    return _ratio(x, y) is not None


def _axis(state: RobotState, a: mpmath.matrix) -> bool | None:
    """Whether the wheels are the columns (J^#) or the rows (u, J) of ``a``; None if
    neither."""
    n = len(_wheels(state))
    if n < 2:
        return None
    if a.rows == n and a.cols != n:
        return False
    if a.cols == n and a.rows != n:
        return True
    return False if a.rows == n else None


def _orders(state: RobotState, a: mpmath.matrix, b: mpmath.matrix) -> list[tuple[int, ...]]:
    """Wheel orders that pair the rows (or columns) of ``b`` with those of ``a``, each up to a
    factor (a wheel speed's unit): the permutation and its inverse."""
    columns = _axis(state, a)
    if columns is None:
        return []
    x, y = _lines(a, columns), _lines(b, columns)
    pairing = []
    for line in y:
        match = [k for k, other in enumerate(x) if _proportional(line, other)
                 and any(not _close(v, 0) for v in line)]
        if len(match) != 1:
            return []
        pairing.append(match[0])
    if sorted(pairing) != list(range(len(x))) or pairing == sorted(pairing):
        return []
    inverse = [pairing.index(k) for k in range(len(pairing))]
    return list(dict.fromkeys((tuple(pairing), tuple(inverse))))


def _other_wheel(state: RobotState, a: mpmath.matrix, b: mpmath.matrix,
                 found: Mismatch) -> str | None:
    columns = _axis(state, a)
    if columns is None:
        return None
    index = found.j if columns else found.i
    x, y = _lines(a, columns), _lines(b, columns)
    wheels = _wheels(state)
    word = "column" if columns else "row"
    for k, line in enumerate(x):
        if k != index and _same(y[index], line):
            return (f"{word} {index + 1} of the right side is {word} {k + 1} of the left, "
                    f"wheel {wheels[k].name}'s: another wheel order, or that wheel's "
                    f"{word} written twice")
    return None


def _factor(state: RobotState, a: mpmath.matrix, b: mpmath.matrix, found: Mismatch
            ) -> str | None:
    """A constant factor between the sides at the sample, named if it is a simple number or
    a parameter (or its inverse)."""
    ratio = _ratio([v for line in _lines(a, False) for v in line],
                   [v for line in _lines(b, False) for v in line])
    if ratio is None or ratio is _ZERO or _close(ratio, 1):
        return None
    for value, text in _NICE:
        if _close(ratio, value):
            return ("the sides differ in sign" if text == "-1" else
                    f"the left side is {text} times the right")
    env = found.context.env
    for p in state.model.robot.parameters:
        v = env.get(p.symbol)
        if v is None or _close(v, 0):
            continue
        for factor, text in ((v, p.name), (1 / v, f"1/{p.name}"), (2 * v, f"2 {p.name}"),
                             (v / 2, f"{p.name}/2"), (-v, f"-{p.name}"),
                             (-1 / v, f"-1/{p.name}")):
            if _close(ratio, factor):
                return f"the left side is {text} times the right"
    if a.rows * a.cols > 1:
        return f"the left side is {mpmath.nstr(ratio, 8)} times the right at this point"
    return None


def solve_definition(evaluate_entry: Callable[[mpmath.mpf], mpmath.mpf],
                     start: mpmath.mpf) -> mpmath.mpf | None:
    """The value x near ``start`` at which ``evaluate_entry(x)`` (left minus right of one
    entry) is 0, by the secant method (20 steps at most); None if it does not converge."""
    x0 = mpmath.mpf(start)
    x1 = x0 * (1 + mpmath.mpf("1e-3")) + mpmath.mpf("1e-3")
    try:
        f0, f1 = evaluate_entry(x0), evaluate_entry(x1)
        for _ in range(20):
            if f1 == f0:
                return None
            x0, x1 = x1, x1 - f1 * (x1 - x0) / (f1 - f0)
            f0, f1 = f1, evaluate_entry(x1)
            if abs(f1) <= _RELATIVE * max(1, abs(x1)):
                return x1
    except (ValueError, ZeroDivisionError):
        return None
    return None
