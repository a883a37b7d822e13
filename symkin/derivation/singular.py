"""Steering angles at which the forward kinematics has a pole, refused at derivation.

An Ackermann bicycle's yaw rate is ``v tan(steer) / W``: at 90 deg it has no finite value,
yet ``tan(pi/2)`` in double is 1.6e16, a finite number that no ``isfinite()`` test catches,
so a generated function would return it as a result. The description must therefore keep
every steering input away from such an angle: a limit that reaches one is refused, and so is
an input without a limit whose model has one anywhere in [-180, 180] deg.

Found from the derived ``J#`` (``fk = J# u``; ``dfdu`` and ``jacobian_fk`` are its
derivatives, singular at the same angles, the IK has no division by a steering term) at the
parameter defaults, one steering input at a time with the others at 0: the candidates are the
zeros of every divisor of a steering term (the argument's cosine of a ``tan``, the base of a
negative power) in the input's range, the end points tested exactly; a candidate is a pole
where ``J#`` grows as the angle approaches it (``cos(s) tan(s)``, a removable one, does not).
The search is bounded: a fixed grid, then a refinement of each sign change or minimum.
"""

from __future__ import annotations

import math

import mpmath
import sympy as sp

from symkin.derivation.evaluate import evaluate_exprs
from symkin.derivation.staged import Staged
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["require_regular_steering", "steering_poles"]

_STEP = math.radians(0.5)  # of the sweep over the input's range
_DIGITS = 30
_GROWTH = 100.0  # |J#| at 1e-12 from a pole over |J#| at 1e-6: 1e6 for a simple pole


def _divisors(expr: sp.Expr, s: sp.Symbol) -> list[sp.Expr]:
    """The expressions in ``s`` whose zeros may make ``expr`` unbounded (one walk of the
    tree: whether a node has ``s`` is known from its arguments)."""
    out: list[sp.Expr] = []
    has: dict[sp.Basic, bool] = {}

    def visit(node: sp.Basic) -> bool:
        if node in has:
            return has[node]
        found = node == s if node.is_Atom else any([visit(a) for a in node.args])
        has[node] = found
        if found:
            if isinstance(node, (sp.tan, sp.sec)):
                out.append(sp.cos(node.args[0]))
            elif isinstance(node, (sp.cot, sp.csc)):
                out.append(sp.sin(node.args[0]))
            elif node.is_Pow and node.exp.is_negative:
                out.append(node.base)
        return found

    visit(expr)
    return list(dict.fromkeys(out))


def _values(exprs: list[sp.Expr], s: sp.Symbol, x: object) -> list[float]:
    """The real value of each of ``exprs`` at ``s = x`` (NaN where it is not real)."""
    out = []
    for v in evaluate_exprs([(None, e) for e in exprs], {s: x}, _DIGITS):
        v = v if isinstance(v, mpmath.mpf) else v.real if v.imag == 0 else mpmath.nan
        out.append(float(v))
    return out


def _floats(exprs: list[sp.Expr], s: sp.Symbol, x: float, fast) -> list[float]:
    """``exprs`` at ``s = x`` in double (``fast``: their lambdified "math" form, the grid's
    thousands of points), in mpmath where double fails (a square root of a negative, 1/0)."""
    try:
        return [float(v) for v in fast(x)]
    except (ValueError, ZeroDivisionError, OverflowError, TypeError):
        return _values(exprs, s, x)


def _bisect(f, a: float, b: float) -> mpmath.mpf | None:
    """A point of a sign change of ``f`` in [a, b], to 1e-27 of its width (None: no sign
    change at the working precision)."""
    lo, hi = mpmath.mpf(a), mpmath.mpf(b)
    fa, fb = f(lo), f(hi)
    if fa == 0 or fb == 0:
        return lo if fa == 0 else hi
    if (fa > 0) == (fb > 0):
        return None
    # a bracketing secant (Illinois) takes a few steps where g is smooth; its point is kept
    # if g changes sign within 1e-27 of the width around it, else (a sign change through a
    # pole of g, no convergence) bisection decides
    width = (hi - lo) * mpmath.mpf(10) ** -27
    try:
        x = mpmath.findroot(f, (lo, hi), solver="illinois", tol=width, maxsteps=60,
                            verify=False)
        if lo <= x <= hi and (f(x) == 0 or (f(x - width) > 0) != (f(x + width) > 0)):
            return x
    except (ValueError, ZeroDivisionError):
        pass
    sign = fa > 0
    for _ in range(90):
        mid = (lo + hi) / 2
        value = f(mid)
        if value == 0:
            return mid
        if (value > 0) == sign:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def _zeros(divisors: list[sp.Expr], s: sp.Symbol, exact: sp.Expr) -> list[float]:
    """Zeros of the ``divisors`` in [-exact, exact]: the end points tested exactly (at 30
    digits an exact zero such as cos(pi/2) is 0), then the sign changes and the minima near 0
    of a grid (every divisor evaluated at once per point), refined by mpmath."""
    limit = float(exact)
    found = [sign * limit for g in divisors for sign in (-1, 1)
             if abs(_values([g.subs(s, sign * exact)], s, 0)[0]) < 1e-25]
    n = max(2, math.ceil(2 * limit / _STEP)) + 1
    grid = [-limit + 2 * limit * k / (n - 1) for k in range(n)]
    # docstring_limit=0: lambdify would otherwise print every divisor into a docstring
    fast = sp.lambdify(s, divisors, "math", docstring_limit=0)
    table = [_floats(divisors, s, x, fast) for x in grid]
    for j, g in enumerate(divisors):
        values = [row[j] for row in table]
        scale = max((abs(v) for v in values if math.isfinite(v)), default=1.0)
        found += _refined(g, s, grid, values, scale, limit)
    return found


def _refined(g: sp.Expr, s: sp.Symbol, grid: list[float], values: list[float], scale: float,
             limit: float) -> list[float]:
    """The zeros of ``g`` its ``values`` on ``grid`` show: exact zeros, sign changes
    (bisected; a sign change through a pole of ``g`` is none) and minima of |g| near 0 (a
    zero whose sign does not change, a square as in a determinant: the root of g')."""
    found = []
    with mpmath.workdps(_DIGITS):
        def at(x: mpmath.mpf) -> mpmath.mpf:
            return mpmath.mpf(_values([g], s, x)[0])

        for k in range(len(grid) - 1):
            a, b = values[k], values[k + 1]
            if not math.isfinite(a) or a == 0:
                found.append(grid[k])
            elif math.isfinite(b) and a * b < 0:
                # the grid's neighbours too: the double sign may be wrong next to the zero
                x = _bisect(at, grid[max(k - 1, 0)], grid[min(k + 2, len(grid) - 1)])
                if x is not None and abs(at(x)) < 1e-20 * scale:
                    found.append(float(x))
        slope = None  # g', differentiated only for a minimum to refine (most g have none)
        for k in range(1, len(grid) - 1):
            here = abs(values[k])
            if not (here <= abs(values[k - 1]) and here <= abs(values[k + 1])
                    and here < 1e-3 * scale):
                continue
            if values[k - 1] * values[k] < 0 or values[k] * values[k + 1] < 0:
                continue  # a sign change beside it: the loop above bisected that zero
            slope = g.diff(s) if slope is None else slope
            try:
                x = float(mpmath.findroot(lambda x, d=slope: mpmath.mpf(_values([d], s, x)[0]),
                                          (grid[k - 1], grid[k + 1]), solver="anderson"))
            except (ValueError, ZeroDivisionError):
                continue
            if -limit <= x <= limit and abs(at(x)) < 1e-20 * scale:
                found.append(x)
    return found


def _grows(jsharp: Staged, s: sp.Symbol, at: float, limit: float) -> bool:
    """Whether ``J#`` (over ``s`` alone) grows without bound as ``s`` approaches ``at`` from
    inside [-limit, limit]."""
    def size(offset: float) -> float:
        worst = 0.0
        for side in (-1, 1):
            x = at + side * offset
            if abs(x) <= limit:
                entries = jsharp.evaluate({s: sp.Float(x, _DIGITS)}, _DIGITS)
                worst = max([worst] + [abs(float(e)) if e.is_finite else math.inf
                                       for e in entries])
        return worst

    near, nearer = size(1e-6), size(1e-12)
    return not math.isfinite(nearer) or nearer > _GROWTH * max(near, 1e-9)


def steering_poles(robot: Robot, jsharp: Staged) -> dict[sp.Symbol, list[float]]:
    """Steering input -> the angles (rad) within its limit (within +-180 deg if it has none)
    at which ``J#`` has a pole, the smallest in magnitude first; inputs without one are left
    out. At the parameter defaults, the other steering inputs at 0."""
    defaults = robot.defaults()
    poles: dict[sp.Symbol, list[float]] = {}
    for s, limit in robot.steer_limits.items():
        exact = sp.pi if limit is None else limit
        bound = float(exact)
        values = {**defaults, **{o: sp.Integer(0) for o in robot.steer_inputs if o != s}}
        swept = jsharp.subs(values)
        entries = [e for e in swept.expanded() if e.has(s)]
        divisors = list(dict.fromkeys(g for e in entries for g in _divisors(e, s)))
        candidates = sorted({round(x, 12) for x in _zeros(divisors, s, exact)},
                            key=lambda x: (abs(x), -x)) if divisors else []
        found = [x for x in candidates if _grows(swept, s, x, bound)]
        if found:
            poles[s] = found
    return poles


def _field(robot: Robot, s: sp.Symbol) -> str:
    for index, w in enumerate(robot.wheels):
        if w.steer == s:
            return f"wheels[{index}] ({w.name}).steer_limit"
    return f"steering.{s.name}.limit"


def require_regular_steering(robot: Robot, jsharp: Staged) -> None:
    """Refuse (SymkinError naming the field) a steering limit that reaches a pole of the
    forward kinematics, or an input without a limit whose model has one."""
    poles = steering_poles(robot, jsharp)
    if not poles:
        return
    s, found = next(iter(poles.items()))
    at = found[0]
    degrees = format(abs(math.degrees(at)), ".6g")
    both = any(math.isclose(x, -at, abs_tol=1e-9) for x in found)
    shown = f"+-{degrees}" if both else format(math.degrees(at), ".6g")
    why = (f"the forward kinematics is singular at {shown} deg (the body twist the wheel "
           "speeds give grows without bound as the angle nears it: in floating point a huge "
           "finite number there, which no check in the generated code can tell from a "
           "result)")
    limit = robot.steer_limits[s]
    if limit is None:
        raise SymkinError(f"{robot.source}: {_field(robot, s)}: missing: {why}; declare a "
                          f"limit below {degrees} deg")
    raise SymkinError(f"{robot.source}: {_field(robot, s)}: "
                      f"{format(math.degrees(float(limit)), '.6g')} deg: {why}; the limit "
                      f"must be below {degrees} deg")
