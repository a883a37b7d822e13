"""NumPy with per-sample parameters (issue 28): every misalignment a length-N array.

For each preset, symkin's generated ``fk_local``, ``ik_local`` and ``fk_global`` are timed
beside ``sympy.lambdify(..., modules="numpy", cse=True)`` of the model's own expressions (the
same ones the module was generated from), and, for the robots whose every wheel is a Swedish
wheel (mecanum, omni3, omni4), beside ``HandFkLocal``: an in-place NumPy ``fk_local`` written
here from the wheel formulas alone (docs/guide/conventions.md):

    J_i(delta) = [sin(psi_i), -cos(psi_i), -l_i cos(beta_i + delta_i + gamma_i)] / cos(gamma_i),
    psi_i = alpha_i + beta_i + delta_i + gamma_i  (wheel speeds tangential, m/s),
    xi = J# u = (J^T J)^-1 J^T u, solved as adj(J^T J) (J^T u) / det(J^T J).

Before anything is timed every variant is checked, on a few samples, against J#(delta) built
independently (``numpy.linalg.pinv`` of ``jacobian`` per sample, Swedish robots) and against
the model evaluated with 30 digits (every robot), to 1e-12 relative (norm-wise).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np
import sympy as sp

from benchmarks.timing import best_times
from symkin import derive, list_presets, load_robot
from symkin.derivation.model import POSE, TWIST, KinematicModel
from symkin.derivation.staged import Staged
from symkin.printing.functions import function_specs
from symkin.runtime import numpy_module
from symkin.verify.reference import Sample, reference_output, relative_error

SIZES = (1_000, 100_000, 1_000_000)  # N, samples per call
OTHER_SIZES = (100_000,)  # the presets other than the mecanum (cheap: one size)
SPREAD = 0.03  # rad: misalignments uniform in +-SPREAD
CHECKED = 6  # samples checked against the independent J# and the 30-digit model
TOLERANCE = 1e-12  # norm-wise relative
GOAL = 0.7  # issue 28: per-sample fk_local / lambdify(cse=True), at most
FUNCTIONS = ("fk_local", "ik_local", "fk_global")

__all__ = ["SwedishWheels", "swedish_wheels", "jacobian", "jsharp_pinv", "HandFkLocal",
           "lambdified", "Batch", "batch", "check", "rows", "persample_table"]


# ---------------------------------------------------------------------------------------
# the hand-written peer, from the wheel formulas


@dataclass(frozen=True)
class SwedishWheels:
    """A robot's Swedish wheels at their nominal geometry, each array (n,) in wheel order:
    polar position alpha (rad) and l (m), mounting angle beta (rad), roller angle gamma (rad);
    ``deltas``: the names of their misalignment parameters (rad)."""

    alpha: np.ndarray
    l: np.ndarray  # noqa: E741 - the literature's name
    beta: np.ndarray
    gamma: np.ndarray
    deltas: tuple[str, ...]


def swedish_wheels(model: KinematicModel) -> SwedishWheels | None:
    """The wheels of ``model`` if every one is a driven, unsteered Swedish wheel (the paper's
    row applies as it stands), else None."""
    robot = model.robot
    if not all(str(w.type).endswith("swedish") and w.driven and w.steering is None
               for w in robot.wheels):
        return None
    values = robot.defaults()

    def number(expr: sp.Expr) -> np.ndarray:
        return np.array([float(sp.sympify(getattr(w, expr)).xreplace(values))
                         for w in robot.wheels])

    names = {p.symbol: p.name for p in robot.parameters}
    return SwedishWheels(number("alpha"), number("l"), number("beta"), number("gamma"),
                         tuple(names[w.delta] for w in robot.wheels))


def jacobian(wheels: SwedishWheels, deltas: np.ndarray) -> np.ndarray:
    """J(delta) (N, n, 3) of the misalignments ``deltas`` (n, N) rad, straight from the row
    formula (no identity used)."""
    a, b, g = (v[:, None] for v in (wheels.alpha, wheels.beta, wheels.gamma))
    psi = a + b + deltas + g
    rows = np.stack([np.sin(psi), -np.cos(psi), -wheels.l[:, None] * np.cos(b + deltas + g)],
                    axis=-1) / np.cos(g)[..., None]
    return rows.transpose(1, 0, 2)


def jsharp_pinv(wheels: SwedishWheels, deltas: np.ndarray) -> np.ndarray:
    """J#(delta) (N, 3, n): the Moore-Penrose pseudo-inverse of each sample's J (LAPACK's SVD),
    independent of symkin."""
    return np.linalg.pinv(jacobian(wheels, deltas))


class HandFkLocal:
    """``fk_local`` with per-sample misalignments as a user writes it in NumPy, in place: every
    intermediate preallocated for ``n_samples`` and written with ``out=``.

    ``self(u, deltas)``: u (N, n) m/s, deltas (n, N) rad -> the body twists (N, 3)
    [vx m/s, vy m/s, omega rad/s] (one array, overwritten by the next call). Two
    trigonometric calls per wheel and sample (cos(beta + delta + gamma) = cos(psi - alpha)
    expanded), J^T J and J^T u summed over the wheels, and the 3 x 3 system solved by its
    adjugate: J# is never formed.
    """

    def __init__(self, wheels: SwedishWheels, n_samples: int):
        n = wheels.alpha.size
        self._offset = (wheels.alpha + wheels.beta + wheels.gamma)[:, None]
        inv_cos = 1.0 / np.cos(wheels.gamma)
        self._k_sin = inv_cos[:, None]  # column 0: sin(psi) / cos(gamma)
        self._k_cos = -inv_cos[:, None]  # column 1: -cos(psi) / cos(gamma)
        # column 2: -l (cos(psi) cos(alpha) + sin(psi) sin(alpha)) / cos(gamma)
        self._k2c = (-wheels.l * np.cos(wheels.alpha) * inv_cos)[:, None]
        self._k2s = (-wheels.l * np.sin(wheels.alpha) * inv_cos)[:, None]
        wide = lambda: np.empty((n, n_samples))  # noqa: E731
        self._psi, self._s, self._c, self._w = wide(), wide(), wide(), wide()
        self._j = [wide(), wide(), wide()]
        self._g = np.empty((6, n_samples))  # J^T J: 00 01 02 11 12 22
        self._b = np.empty((3, n_samples))  # J^T u
        self._adj = np.empty((6, n_samples))  # its adjugate, the same order
        self._t = np.empty((3, n_samples))
        self._det = np.empty(n_samples)
        self._out = np.empty((n_samples, 3))

    def __call__(self, u: np.ndarray, deltas: np.ndarray) -> np.ndarray:
        psi, s, c, w, (j0, j1, j2) = self._psi, self._s, self._c, self._w, self._j
        g, b, adj, t, det, out = self._g, self._b, self._adj, self._t, self._det, self._out
        np.add(deltas, self._offset, out=psi)
        np.sin(psi, out=s)
        np.cos(psi, out=c)
        np.multiply(s, self._k_sin, out=j0)
        np.multiply(c, self._k_cos, out=j1)
        np.multiply(c, self._k2c, out=j2)
        np.multiply(s, self._k2s, out=w)
        np.add(j2, w, out=j2)
        for k, (p, q) in enumerate(((j0, j0), (j0, j1), (j0, j2), (j1, j1), (j1, j2),
                                    (j2, j2))):
            np.multiply(p, q, out=w)
            np.sum(w, axis=0, out=g[k])
        ut = u.T
        for k, p in enumerate((j0, j1, j2)):
            np.multiply(p, ut, out=w)
            np.sum(w, axis=0, out=b[k])
        g00, g01, g02, g11, g12, g22 = g
        x, y = t[0], t[1]
        # adj(G) of the symmetric G: (a*b - c*d) for each cofactor, in place
        for k, (p, q, r, v) in enumerate(((g11, g22, g12, g12), (g02, g12, g01, g22),
                                          (g01, g12, g02, g11), (g00, g22, g02, g02),
                                          (g01, g02, g00, g12), (g00, g11, g01, g01))):
            np.multiply(p, q, out=x)
            np.multiply(r, v, out=y)
            np.subtract(x, y, out=adj[k])
        a00, a01, a02, a11, a12, a22 = adj
        np.multiply(g00, a00, out=det)
        np.multiply(g01, a01, out=x)
        np.add(det, x, out=det)
        np.multiply(g02, a02, out=x)
        np.add(det, x, out=det)
        b0, b1, b2 = b
        z = t[2]
        for k, (p, q, r) in enumerate(((a00, a01, a02), (a01, a11, a12), (a02, a12, a22))):
            np.multiply(p, b0, out=x)
            np.multiply(q, b1, out=y)
            np.add(x, y, out=x)
            np.multiply(r, b2, out=z)
            np.add(x, z, out=x)
            np.divide(x, det, out=out[:, k])
        return out


# ---------------------------------------------------------------------------------------
# the implementations, their inputs, their checks


def lambdified(staged: Staged, symbols: list[sp.Symbol]):
    """``sympy.lambdify(symbols, entries, modules="numpy", cse=True)`` of the model quantity
    ``staged`` (every term substituted, as SymPy's users write it), wrapped to return the
    entries stacked on a last axis (..., entries)."""
    fn = sp.lambdify(symbols, list(staged.expanded()), modules="numpy", cse=True)

    def call(*arguments):
        return np.stack(np.broadcast_arrays(*fn(*arguments)), axis=-1)

    return call


@dataclass
class Batch:
    """One robot's inputs for N samples: ``arrays`` argument name -> (N, size) (twist m/s,
    m/s, rad/s: each sample's own robot's fk_local of other inputs; pose m, m, rad; u m/s and
    rad, its steering angles within 90 % of their limits), ``deltas`` misalignment name ->
    (N,) rad, ``params`` the parameter values (the defaults, the misalignments per
    sample)."""

    model: KinematicModel
    module: ModuleType
    arrays: dict[str, np.ndarray]
    deltas: dict[str, np.ndarray]
    params: dict[str, float | np.ndarray]


def batch(model: KinematicModel, module: ModuleType, n: int, seed: int = 0) -> Batch:
    """Seeded inputs for ``n`` samples (see Batch)."""
    rng = np.random.default_rng(seed)
    robot = model.robot
    limits = [0.6 if v is None else min(0.6, 0.9 * float(v))
              for v in robot.steer_limits.values()]
    u = np.concatenate([rng.uniform(-1, 1, (n, len(model.speeds))),
                        rng.uniform(-1, 1, (n, len(limits))) * np.array(limits)], axis=1)
    pose = np.column_stack([rng.uniform(-2, 2, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    deltas = {p.name: rng.uniform(-SPREAD, SPREAD, n) for p in robot.parameters
              if p.misalignment_of is not None}
    nominal = robot.defaults()
    defaults = {p.name: float(nominal[p.symbol]) for p in robot.parameters}
    # the twists: each sample's robot's own motion under other inputs (achievable by it, so
    # the IK is exact and within the steering limits where the inputs are)
    other = np.concatenate([rng.uniform(-1, 1, (n, len(model.speeds))),
                            rng.uniform(-1, 1, (n, len(limits))) * np.array(limits)], axis=1)
    arrays = {"twist": np.asarray(module.fk_local(other, deltas)), "pose": pose, "u": u}
    return Batch(model, module, arrays, deltas, {**defaults, **deltas})


def _spec(model: KinematicModel, name: str):
    return next(s for s in function_specs(model) if s.name == name)


def _arguments(model: KinematicModel, name: str) -> tuple[str, ...]:
    """The names of the function's arguments, in order (u, twist, pose)."""
    return tuple(a.name for a in _spec(model, name).arguments)


def implementations(b: Batch, name: str, hand: HandFkLocal | None) -> dict:
    """{label: callable()} of ``name`` on the batch: symkin's module, lambdify(cse=True) of
    the model's expression and, for fk_local of a Swedish robot, the hand-written form."""
    model, arrays = b.model, b.arrays
    args = [arrays[a] for a in _arguments(model, name)]
    fn = getattr(b.module, name)
    staged, symbols = {"fk_local": (model.fk, list(model.inputs)),
                       "ik_local": (model.ik, list(TWIST)),
                       "fk_global": (model.fk_global, [*POSE, *model.inputs])}[name]
    lam = lambdified(staged, [*symbols, *model.parameters])
    columns = [c for a in args for c in a.T]
    values = [b.params[p.name] for p in model.robot.parameters]
    cases = {"symkin": lambda: fn(*args, b.deltas),
             "lambdify": lambda: lam(*columns, *values)}
    if hand is not None and name == "fk_local":
        wheels = swedish_wheels(model)
        stacked = np.stack([b.deltas[d] for d in wheels.deltas])  # (n, N), once: an input
        cases["hand-written"] = lambda: hand(arrays["u"], stacked)
    return cases


def _independent(b: Batch, name: str, wheels: SwedishWheels, index: np.ndarray) -> np.ndarray:
    """The function's value at the samples ``index`` from J(delta) and pinv alone."""
    deltas = np.stack([b.deltas[d][index] for d in wheels.deltas])
    if name == "ik_local":
        return np.einsum("sij,sj->si", jacobian(wheels, deltas), b.arrays["twist"][index])
    xi = np.einsum("sij,sj->si", jsharp_pinv(wheels, deltas), b.arrays["u"][index])
    if name == "fk_local":
        return xi
    theta = b.arrays["pose"][index, 2]
    c, s = np.cos(theta), np.sin(theta)
    return np.column_stack([c * xi[:, 0] - s * xi[:, 1], s * xi[:, 0] + c * xi[:, 1],
                            xi[:, 2]])


def check(b: Batch, name: str, cases: dict) -> float:
    """The worst norm-wise relative error of every implementation on CHECKED samples against
    the 30-digit model and (Swedish robots) the independent J#(delta); AssertionError beyond
    TOLERANCE."""
    n = len(next(iter(b.deltas.values())))
    index = np.unique(np.linspace(0, n - 1, CHECKED).astype(int))
    spec = _spec(b.model, name)
    wheels = swedish_wheels(b.model)
    independent = _independent(b, name, wheels, index) if wheels is not None else None
    worst = 0.0
    results = {label: np.asarray(fn()) for label, fn in cases.items()}
    for row, k in enumerate(index):
        sample = Sample({p: float(np.broadcast_to(v, (n,))[k]) for p, v in b.params.items()},
                        {a: b.arrays[a][k] for a in _arguments(b.model, name)})
        references = [reference_output(b.model, spec, sample)]
        if independent is not None:
            references.append(independent[row])
        for label, out in results.items():
            for ref in references:
                error = relative_error(out[k], ref)
                assert error <= TOLERANCE, (f"{b.model.robot.name} {name} {label}: sample {k} "
                                            f"off by {error:.1e}")
                worst = max(worst, error)
    return worst


def rows(presets: tuple[str, ...] | None = None) -> list[dict]:
    """Per (robot, function, N): ns/sample of each implementation and the worst checked
    error. The mecanum at every N of SIZES, the other presets at OTHER_SIZES."""
    out = []
    for robot in presets or list_presets():
        model = derive(load_robot(robot))
        module = numpy_module(model)
        wheels = swedish_wheels(model)
        for n in SIZES if robot == "mecanum" else OTHER_SIZES:
            b = batch(model, module, n)
            hand = HandFkLocal(wheels, n) if wheels is not None else None
            for name in FUNCTIONS:
                cases = implementations(b, name, hand)
                error = check(b, name, cases)
                seconds = best_times(cases, rounds=5 if n < 10**6 else 3)
                out.append({"robot": robot, "function": name, "n": n, "error": error,
                            "ns": {k: t / n * 1e9 for k, t in seconds.items()}})
    return out


def persample_table(table, targets: list, presets: tuple[str, ...] | None = None) -> None:
    """The table of ``rows`` (recorded with ``table``) and issue 28's goal for the misaligned
    mecanum (in ``targets``, its worst N): symkin's per-sample fk_local / lambdify(cse=True)
    <= GOAL."""
    measured = rows(presets)
    cells, worst = [], {}
    for r in measured:
        ns = r["ns"]
        ratio = ns["symkin"] / ns["lambdify"]
        hand = ns.get("hand-written")
        goal = r["function"] == "fk_local" and r["robot"] == "mecanum"  # the issue's
        met = ("met" if ratio <= GOAL else "missed") if goal else ""
        if goal:
            worst[r["n"]] = ratio
        cells.append([r["robot"], r["function"], f"{r['n']:,}", f"{ns['symkin']:.1f}",
                      f"{ns['lambdify']:.1f}", "-" if hand is None else f"{hand:.1f}",
                      f"{ratio:.2f}", "-" if hand is None else f"{ns['symkin'] / hand:.2f}",
                      f"<= {GOAL}" if goal else "", met, f"{r['error']:.1e}"])
    table("NumPy, per-sample parameters (every misalignment a length-N array, the other "
          "parameters their defaults): ns/sample, best of rounds alternating between the "
          "implementations; lambdify(cse=True) of the model's own expression; hand-written: "
          "an in-place fk_local from the Swedish wheel rows (adj(J^T J) J^T u / det); max "
          f"rel. error of every implementation on {CHECKED} samples against the 30-digit "
          "model and an independent pinv(J(delta)) (Swedish robots)",
          ["robot", "function", "N", "symkin", "lambdify", "hand-written",
           "symkin / lambdify", "symkin / hand-written", "goal", "met", "max error"], cells)
    if worst:
        n, ratio = max(worst.items(), key=lambda item: item[1])
        hand = {r["n"]: r["ns"]["symkin"] / r["ns"]["hand-written"] for r in measured
                if r["robot"] == "mecanum" and r["function"] == "fk_local"}
        targets.append((f"NumPy per-sample fk_local / lambdify(cse=True), misaligned mecanum, "
                        f"worst N ({n:,})", f"<= {GOAL}", ratio,
                        "symkin / lambdify at N = " + ", ".join(
                            f"{k:,}: {v:.2f}" for k, v in sorted(worst.items()))
                        + "; symkin / the hand-written in-place form: " + ", ".join(
                            f"{k:,}: {v:.2f}" for k, v in sorted(hand.items()))))
