"""The inverse of the contact model for robots with steering inputs (issue 23, point 5).

The contact FK xi = K(sigma) u (``derivation.contact``) depends on the m steering inputs
sigma. The IK returns the steering sigma* within the limits that minimises the residual

    r(sigma; xi) = min_u || K(sigma) u - xi ||^2 = || (I - K K^+) xi ||^2

(Euclidean over [vx, vy, omega] in SI units) and the least-norm wheel speeds for it,
u = K(sigma*)^+ xi (``derivation.contact_inverse``), so FK(IK(xi)) = xi wherever xi is
achievable and the nearest achievable twist elsewhere (which the targets report).

For rank K = 2 the residual has a closed form without any inverse. K = M^-1 A^T D with
M = A^T A + w B^T B symmetric, so v is in the range of K iff M v is in the range of A^T, i.e.
iff (M n_A) . v = 0 with n_A = a_i x a_j (two independent rolling rows): the range's normal is
n = M n_A, a trigonometric polynomial in sigma, and

    r = p^2 / q,   p = n . xi,   q = n . n.

Its stationarity condition is solved by a fixed number of safeguarded Newton steps on
dr/dsigma (``STEPS``; gradient and m x m Hessian symbolic, unrolled into named terms so that
every target runs them as straight-line code), started at the least-residual one of the
rolling IK's steering (the virtual wheel's angle, clipped to the limits), a grid across the
limits and, where n is harmonic in 2 sigma (m = 1, parallel steering), the two roots of
n . xi in closed form (which make every achievable twist exact before any step):

    H_s  = H + mu I,  mu = max(0, c |xi|^2 - min_i (H_ii - sum_{j != i} |H_ij|))  (Gershgorin:
           H_s is positive definite, so the step descends)
    step = -H_s^-1 g, each component within +-STEP_CAP rad, sigma within its limit (an
           unlimited input within +-pi/2).

Only rank K = 2 is derived (``NotDerived`` otherwise): with a single driven wheel K has rank
1; with rank 3, K(sigma) is singular where the driven wheels' rolling rows line up (driving
straight, for a steered driven wheel beside a fixed axle), where K^-1 xi has no value. For
m > 1 the zero set of the residual is a curve, along which the Hessian of r is singular: each
step also tries the least-norm step onto the zero set of p (-p grad p / |grad p|^2,
Gauss-Newton on p) and keeps the one of the two of least residual (also for m = 1 without
the closed-form roots). Residuals within ``TIE`` |xi|^2 are a tie, which the earlier candidate
wins (the closed-form root nearer the rolling IK's steering first): two exact steerings are
not told apart by rounding. The targets print the steps as a loop (``Iterated``). The
steps are written for any m; the loader allows m <= 2 (tested on the kart with independently
steered front wheels: tests/derivation/test_steered_inverse.py).
"""

from __future__ import annotations

import itertools

import sympy as sp

from symkin.derivation import numeric
from symkin.derivation.contact import ContactRows
from symkin.derivation.contact_inverse import InverseSolution, contact_inverse, structural_rank
from symkin.derivation.inverse import inverse
from symkin.derivation.staged import Iterated, Staged, Term, TermNamer
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["STEPS", "NotDerived", "steered_contact_inverse"]

GRID = {1: 8, 2: 4}  # grid points per steering input of the start, by m (else none)
STEPS = 6  # Newton steps (measured on the kart: see tests/derivation/test_steered_inverse.py)
STEP_CAP = sp.Rational(3, 10)  # rad: the largest change of a steering input in one step
_FLOOR = 1e-6  # c: the Hessian's smallest eigenvalue kept, per |xi|^2
TIE = 1e-20  # residuals within TIE |xi|^2 are equal (relative residual 1e-10: exact)
_TINY = 1e-30  # keeps the floor positive at xi = 0 (representable in float)


class NotDerived(SymkinError):
    """The steered contact inverse does not apply to this robot (why, in the message): an
    error where the description asks for it, the rolling IK where it is only the default."""


def _max(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    """max(a, b) through the Heaviside step every target prints (H(0) = 1)."""
    return b + sp.Heaviside(a - b, 1) * (a - b)


def _min(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    return a - sp.Heaviside(a - b, 1) * (a - b)


def _clip(x: sp.Expr, bound: sp.Expr, namer: TermNamer, stem: str, latex: str
          ) -> list[Term]:
    """Terms for x, max(x, -bound) and min(that, bound) (the last one is x within +-bound;
    named apart so that no printed expression repeats x)."""
    raw = namer(f"{stem}raw", latex + r"^{\prime}", x)
    low = namer(f"{stem}low", latex + r"^{\prime\prime}", _max(raw.symbol, -bound))
    return [raw, low, namer(stem, latex, _min(low.symbol, bound))]


def _normal(rows: ContactRows, generic: dict, source: str) -> sp.Matrix:
    """n = M n_A (3 x 1): the normal of K's range (rank 2), over the steering symbols."""
    a = rows.A
    values = {**generic, rows.weight: generic.get(rows.weight, 1.0)}
    numeric_rows = [[float(sp.N(e.xreplace(values), 20)) for e in a.row(i)]
                    for i in range(a.rows)]
    chosen: list[int] = []
    for i in range(a.rows):
        if numeric.rank([numeric_rows[j] for j in chosen + [i]], tol=1e-9) > len(chosen):
            chosen.append(i)
    if len(chosen) != 2:
        raise NotDerived(f"{source}: robot.inverse: the driven wheels' rolling rows have rank "
                          f"{len(chosen)}, the contact FK rank 2: not a steered contact robot "
                          "this inverse is derived for (set inverse = 'rolling')")
    n_a = sp.Matrix(a.row(chosen[0])).T.cross(sp.Matrix(a.row(chosen[1])).T)
    m = a.T * a + rows.weight * rows.B.T * rows.B
    return sp.Matrix(m * n_a)  # unexpanded: expanding misaligned rows multiplies the terms


def _bounds(robot: Robot) -> list[sp.Expr]:
    limits = robot.steer_limits
    return [limits[s] if limits.get(s) is not None else sp.pi / 2 for s in robot.steer_inputs]


def _newton_step(sigma: tuple[sp.Symbol, ...], steers: tuple[sp.Symbol, ...],
                 n: sp.Matrix, twist: sp.Matrix, bounds: list[sp.Expr], namer: TermNamer,
                 root_step: bool) -> tuple[list[Term], list[sp.Symbol]]:
    """The terms of one step from the steering ``sigma`` (the loop's state) and the next
    steering: the Newton step, or with ``root_step`` the one of it and the root step on p of
    least residual (LaTeX names carry the step's index k)."""
    m = len(steers)
    at = dict(zip(steers, sigma))
    terms: list[Term] = []

    def name(stem: str, latex: str, expr: sp.Expr) -> sp.Symbol:
        term = namer(stem, latex, expr)
        terms.append(term)
        return term.symbol

    nk = [name(f"n{i}", r"n_{%d,k}" % i, n[i].xreplace(at)) for i in range(3)]
    dn = [[name(f"dn{i}{c}", r"\partial_{%d} n_{%d,k}" % (i, c), n[c].diff(s).xreplace(at))
           for c in range(3)] for i, s in enumerate(steers)]
    d2n = {}
    for i in range(m):
        for j in range(i, m):
            d2n[i, j] = d2n[j, i] = [
                name(f"ddn{i}{j}{c}", r"\partial_{%d%d} n_{%d,k}" % (i, j, c),
                     n[c].diff(steers[i], steers[j]).xreplace(at)) for c in range(3)]

    def dot(x: list, y: list) -> sp.Expr:
        return sum((a * b for a, b in zip(x, y)), sp.Integer(0))

    xi = list(twist)
    p = name("p", r"p_{k}", dot(nk, xi))
    q = name("q", r"q_{k}", dot(nk, nk))
    r = name("r", r"r_{k}", p**2 / q)
    pi_ = [name(f"p{i}", r"p_{%d,k}" % i, dot(dn[i], xi)) for i in range(m)]
    qi = [name(f"q{i}", r"q_{%d,k}" % i, 2 * dot(nk, dn[i])) for i in range(m)]
    g = [name(f"g{i}", r"g_{%d,k}" % i, (2 * p * pi_[i] - r * qi[i]) / q) for i in range(m)]
    hess = sp.zeros(m, m)
    for i in range(m):
        for j in range(i, m):
            pij = dot(d2n[i, j], xi)
            qij = 2 * (dot(dn[i], dn[j]) + dot(nk, d2n[i, j]))
            hess[i, j] = hess[j, i] = name(
                f"h{i}{j}", r"H_{%d%d,k}" % (i, j),
                (2 * (pi_[i] * pi_[j] + p * pij) - g[i] * qi[j] - g[j] * qi[i] - r * qij) / q)
    grad = sp.Matrix(g)
    if m > 1:  # projected Newton: an input held at its bound by the gradient stays out of
        # the system (else the free inputs' steps assume it moves, and stall off the minimum)
        free = [name(f"free{i}", r"f_{%d,k}" % i,
                     1 - sp.Heaviside(sigma[i] - bounds[i], 1) * sp.Heaviside(-g[i], 1)
                     - sp.Heaviside(-bounds[i] - sigma[i], 1) * sp.Heaviside(g[i], 1))
                for i in range(m)]
        mask = sp.diag(*free)
        hess = mask * hess * mask + sp.eye(m) - mask
        grad = mask * grad
    floor = _FLOOR * (dot(xi, xi) + _TINY)
    lowest = None
    for i in range(m):
        bound = hess[i, i] - sum((sp.Abs(hess[i, j]) for j in range(m) if j != i),
                                 sp.Integer(0))
        lowest = bound if lowest is None else _min(lowest, bound)
    mu = name("mu", r"\mu_{k}", _max(floor - lowest, sp.Integer(0)))
    safe = Staged.of(hess + mu * sp.eye(m))
    inv = inverse(safe, namer, "hi")
    terms += inv.terms
    newton = _moved(sigma, -inv.value * grad, bounds, namer, "n", terms)
    # the least-norm step onto the zero set of p (Gauss-Newton on p): quadratic where the
    # zero set is a curve (m > 1), where the Hessian of r is singular along it
    if not root_step:
        return terms, newton
    residual = _residual(n, twist)
    gradient = sp.Matrix(pi_)
    norm = name("pn", r"|\nabla p|_{k}^2", (gradient.T * gradient)[0] + _TINY)
    root = _moved(sigma, -p * gradient / norm, bounds, namer, "p", terms)
    r_newton = name("rn", r"r_{k,n}", residual.xreplace(dict(zip(steers, newton))))
    chosen, best, _ = _better(newton, r_newton, root, residual.xreplace(dict(zip(steers, root))),
                              namer, "p", _tie(twist))
    return terms + chosen, best


def _moved(sigma: list[sp.Symbol], step: sp.Matrix, bounds: list[sp.Expr], namer: TermNamer,
           tag: str, terms: list[Term]) -> list[sp.Symbol]:
    """sigma + step, each component of the step within +-STEP_CAP and of the result within
    its bound (the terms appended to ``terms``)."""
    out = []
    for i in range(len(sigma)):
        capped = _clip(step[i], STEP_CAP, namer, f"step{i}_{tag}", r"\Delta_{%d,%s}" % (i, tag))
        moved = _clip(sigma[i] + capped[-1].symbol, bounds[i], namer, f"sigma{i}_{tag}",
                      r"\sigma_{%d,%s}" % (i, tag))
        terms += capped + moved
        out.append(moved[-1].symbol)
    return out


def _residual(n: sp.Matrix, twist: sp.Matrix) -> sp.Expr:
    """r = (n . xi)^2 / |n|^2 (n over the steering symbols)."""
    p = (n.T * twist)[0]
    return p**2 / (n.T * n)[0]


def harmonic(n: sp.Matrix, steer: sp.Symbol, generic: dict) -> list[sp.Matrix] | None:
    """[N0, N1, N2] with n(sigma) = N0 + N1 cos 2 sigma + N2 sin 2 sigma where that holds
    (checked at generic values; parallel steering: every wheel at sigma + const), else None."""
    at = [n.xreplace({steer: a}) for a in (0, sp.pi / 4, sp.pi / 2)]
    parts = [(at[0] + at[2]) / 2, (at[0] - at[2]) / 2, at[1] - (at[0] + at[2]) / 2]
    values = {k: v for k, v in generic.items() if k != steer}
    for angle in (0.37, -1.21):
        model = parts[0] + parts[1] * sp.cos(2 * angle) + parts[2] * sp.sin(2 * angle)
        gap = (n.xreplace({steer: angle}) - model).xreplace(values)
        scale = 1 + max(abs(float(sp.N(e, 20))) for e in n.xreplace({steer: angle, **values}))
        if max(abs(float(sp.N(e, 20))) for e in gap) > 1e-12 * scale:
            return None
    return [sp.Matrix(part) for part in parts]


def _roots(parts: list[sp.Matrix], twist: sp.Matrix, bound: sp.Expr, namer: TermNamer
           ) -> tuple[list[Term], list[sp.Symbol]]:
    """The two roots of p = P0 + P1 cos 2s + P2 sin 2s (where |P0| > R = |(P1, P2)|: where p
    is nearest 0), each in [-pi/2, pi/2) and then within the limit: 2 s = phi +- acos(-P0/R),
    phi = atan2(P2, P1), acos(c) written atan2(sqrt(1 - c^2), c)."""
    p0, p1, p2 = (namer(f"ph{k}", r"P_{%d}" % k, (part.T * twist)[0])
                  for k, part in enumerate(parts))
    radius = namer("phr", "R", sp.sqrt(p1.symbol**2 + p2.symbol**2))
    clipped = _clip(-p0.symbol / (radius.symbol + _TINY), sp.Integer(1), namer, "phc", "c")
    c = clipped[-1]
    phi = namer("phphi", r"\varphi", sp.atan2(p2.symbol, p1.symbol))
    half = namer("phacos", r"\alpha", sp.atan2(sp.sqrt(1 - c.symbol**2), c.symbol))
    terms = [p0, p1, p2, radius, *clipped, phi, half]
    out = []
    for k, sign in enumerate((1, -1)):
        x = (phi.symbol + sign * half.symbol) / 2  # in [-pi, pi]
        wrapped = x + sp.pi * sp.Heaviside(-sp.pi / 2 - x, 1) \
            - sp.pi * (1 - sp.Heaviside(sp.pi / 2 - x, 1))
        root = _clip(wrapped, bound, namer, f"sroot{k}", r"\sigma_{p%d}" % k)
        terms += root
        out.append(root[-1].symbol)
    return terms, out


def _grid_start(sigma: list[sp.Symbol], steers: tuple[sp.Symbol, ...], n: sp.Matrix,
                twist: sp.Matrix, bounds: list[sp.Expr], namer: TermNamer, generic: dict
                ) -> tuple[list[Term], list[sp.Symbol], bool]:
    """The start of the Newton steps: of the rolling IK's steering ``sigma``, the roots of
    the residual in closed form where n is harmonic in 2 sigma (m = 1) and a grid of
    ``GRID[m]`` points per input across the limits, the one of least residual (the earlier
    on a tie). The rolling IK's angle can be far off where the wheels slip much (the kart
    spinning on opposite rear wheel speeds: 0.5 rad and more)."""
    m = len(steers)
    count = GRID[m] if m in GRID else 1
    terms: list[Term] = []
    residual = _residual(n, twist)
    best_r = namer("rgrid0", r"r_{g,0}", residual.xreplace(dict(zip(steers, sigma))))
    terms.append(best_r)
    best = list(sigma)
    candidates = list(itertools.product(
        *[[b * (2 * sp.Integer(j) + 1 - count) / count for j in range(count)] for b in bounds]))
    parts = harmonic(n, steers[0], generic) if m == 1 else None
    if parts is not None:
        root_terms, roots = _roots(parts, twist, bounds[0], namer)
        terms += root_terms
        # the root nearer the rolling IK's steering first: of two exact steerings (a tie),
        # the one nearer the kinematic angle
        far = namer("rootfar", r"h_{p}", sp.Heaviside(
            sp.Abs(roots[0] - sigma[0]) - sp.Abs(roots[1] - sigma[0]) - _TINY, 1))
        near = namer("snear", r"\sigma_{p}", roots[0] + far.symbol * (roots[1] - roots[0]))
        other = namer("sfar", r"\sigma_{p}'", roots[1] - far.symbol * (roots[1] - roots[0]))
        terms += [far, near, other]
        candidates = [(near.symbol,), (other.symbol,)] + candidates
    best_r_symbol = best_r.symbol
    tie = _tie(twist)
    for index, point in enumerate(candidates, start=1):
        r = residual.xreplace(dict(zip(steers, point)))
        chosen, best, best_r_symbol = _better(best, best_r_symbol, list(point), r, namer,
                                              f"g{index}", tie)
        terms += chosen
    return terms, best, parts is not None


def _tie(twist: sp.Matrix) -> sp.Expr:
    """Residuals closer than this are a tie: ``TIE`` |xi|^2 + ``_TINY`` (rounding makes the
    residual of an exact steering ~1e-32 |xi|^2 in double; two exact steerings must not be
    told apart by it, or the targets and the 30-digit reference choose different ones)."""
    return TIE * (twist.T * twist)[0] + _TINY


def _better(best: list, best_r: sp.Expr, point: list, r: sp.Expr, namer: TermNamer, tag: str,
            tie: sp.Expr) -> tuple[list[Term], list[sp.Symbol], sp.Symbol]:
    """Terms for the better of (``best``, its residual ``best_r``) and (``point``, ``r``):
    ``point`` where r < best_r - tie, else ``best`` (the earlier on a tie)."""
    r_term = namer(f"r{tag}", r"r_{%s}" % tag, r)
    # 1 where r < best - tie, 0 on a tie or above (H(0) = 1)
    better = namer(f"better{tag}", r"b_{%s}" % tag,
                   1 - sp.Heaviside(r_term.symbol - best_r + tie, 1))
    chosen = [namer(f"s{i}{tag}", r"\sigma_{%d,%s}" % (i, tag),
                    best[i] + better.symbol * (point[i] - best[i])) for i in range(len(best))]
    kept = namer(f"rbest{tag}", r"r^*_{%s}" % tag,
                 best_r + better.symbol * (r_term.symbol - best_r))
    return [r_term, better, *chosen, kept], [t.symbol for t in chosen], kept.symbol


def _depends(terms: tuple[Term, ...], symbols: set[sp.Symbol]) -> set[sp.Symbol]:
    """The terms of ``terms`` that read ``symbols``, directly or through earlier terms."""
    out: set[sp.Symbol] = set()
    for t in terms:
        if t.expr.free_symbols & (symbols | out):
            out.add(t.symbol)
    return out


def steered_contact_inverse(robot: Robot, rows: ContactRows, jsharp: Staged, rolling: Staged,
                            namer: TermNamer, generic: dict, twist: sp.Matrix
                            ) -> tuple[Staged, InverseSolution, Iterated]:
    """[u; sigma*] ((n_driven + m) x 1): sigma* minimising the residual by ``STEPS`` Newton
    steps from ``rolling``'s steering (its last m rows), u = K(sigma*)^+ xi; ``jsharp`` K over
    the steering symbols, ``generic`` nominal parameters and generic steering. Returned as
    one Staged with the steps unrolled (the reference ``check`` evaluates), the solution, and
    the same as an ``Iterated`` (the start, one step, the wheel speeds: what the targets
    print, the steps as a loop). ``NotDerived`` where K has not rank 2."""
    steers = robot.steer_inputs
    m = len(steers)
    rank, _ = structural_rank(jsharp, generic)
    if rank != 2:
        raise NotDerived(
            f"{robot.source}: robot.inverse: the contact FK has rank {rank}: the steered "
            "contact inverse is derived for rank 2 " + (
                "(one driven wheel)" if rank < 2 else
                "(with rank 3, K(sigma) is singular where the driven wheels' rolling rows "
                "line up, e.g. driving straight, and K^-1 xi has no value there)")
            + ": set inverse = 'rolling'")
    bounds = _bounds(robot)
    n_u = len(rolling.value) - m
    terms: list[Term] = list(rolling.terms)
    sigma: list[sp.Expr] = []
    for i in range(m):
        start = _clip(rolling.value[n_u + i], bounds[i], namer, f"sigma{i}_0",
                      r"\sigma_{%d,0}" % i)
        terms += start
        sigma.append(start[-1].symbol)
    state = tuple(namer.symbol(f"sigma{i}") for i in range(m))  # the loop's steering
    n = _normal(rows, generic, robot.source)
    grid, sigma, closed = _grid_start(sigma, steers, n, twist, bounds, namer, generic)
    terms += grid
    step_terms, following = _newton_step(state, steers, n, twist, bounds, namer, not closed)
    body = Staged.of(sp.Matrix(following), step_terms)
    before = Staged.of(sp.Matrix(sigma), terms)
    u, solution = contact_inverse(jsharp, namer, generic, twist)
    # K's terms at sigma*: those that read the steering get their own symbols in the IK (the
    # FK's terms of the same name read the steering input)
    shared = {t.symbol for t in jsharp.terms}
    moved = _depends(u.terms, set(steers))
    mapping: dict[sp.Basic, sp.Basic] = dict(zip(steers, state))
    after_terms = []
    for t in u.terms:
        expr = t.expr.xreplace(mapping)
        if t.symbol in moved and t.symbol in shared:
            renamed = namer(t.symbol.name[1:], t.latex, expr)
            mapping[t.symbol] = renamed.symbol
            after_terms.append(renamed)
        else:
            after_terms.append(Term(t.symbol, expr, t.latex))
    after = Staged.of(sp.Matrix.vstack(u.value.xreplace(mapping), sp.Matrix(state)), after_terms)
    iterated = Iterated(before, state, body, STEPS, after,
                        f"{STEPS} safeguarded Newton steps on the residual")
    rule = (f"sigma* = argmin_sigma ||(I - K K^+) xi||^2 = (n . xi)^2 / |n|^2, n = M n_A "
            f"(M = A^T A + w B^T B, n_A the normal of the driven wheels' rolling rows), by "
            f"{STEPS} safeguarded Newton steps from the rolling IK's steering within the "
            f"limits; u = K(sigma*)^+ xi: " + solution.rule)
    latex = (r"\sigma^* = \arg\min_{|\sigma| \le \sigma_{\max}} \frac{(n^\top \xi)^2}"
             r"{n^\top n},\ n = M n_A,\ u = K(\sigma^*)^{+} \xi")
    return iterated.unrolled(namer), InverseSolution("contact", 2, rule, latex, STEPS), iterated
