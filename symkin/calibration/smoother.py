"""The whole-run fit: a factor graph over the log's poses, with the unknowns in it (GTSAM).

The windowed fit (``fit``) compares the odometry of each window with the motion-capture poses
at its two ends; every window starts again from a pose with the full sensor noise, so what
only long stretches show (the ratio of the wheel radii, which bends a straight run) is
measured no better than one window can. Here every pose sample counts and the robot's path
is estimated with the unknowns: a smoother, as in Censi, Franchi, Marchionni & Oriolo 2013
(odometry and sensor parameters estimated together over whole runs) in the factor-graph form
of Dellaert & Kaess 2017.

- Variables: keyframe poses X_k of the base (every ``KEYFRAME`` s of pose samples), the
  unknowns z (one vector), and the tracked body's pose B = (x, y, yaw) in the base frame
  when it is estimated (one vector).
- Measurement factors: each pose sample i from keyframe k on is predicted as
  X_k o P_ki(z) o B (P_ki: the odometry from the keyframe to the sample) and compared with
  the measured pose, over sigma_p (each axis) and sigma_theta, weighted per sample (Huber's
  weights, tapered to nothing for glitches far beyond the noise: ``_robust``).
- Odometry factors: consecutive keyframes are tied by the odometry between them, with
  process noise for slip growing with the distance the wheels rolled: variance q m_k
  (heading, rad^2) and q l^2 m_k (each position axis, m^2), m_k the mean wheel travel over
  the interval (m), l the driven wheels' RMS distance from the base origin, plus the
  encoders' resolution (a count's travel d: the difference of two rounded angles has
  variance d^2 / 6 per axis, over l for the heading); weighted alike.

Each Gauss-Newton step linearises every factor here at once (NumPy; the odometry and its
derivatives with respect to z from the generated CasADi ``fk_local_prepared`` through
``Odometry.increments``), hands GTSAM the linear factor graph (``JacobianFactor``) to
eliminate in the order poses, then unknowns (the sparse smoother), and retracts the poses
on SE(2); the robust weights are renewed after every step. The unknowns' covariance is
GTSAM's marginal (``Marginals``) of the last linearisation, scaled up by the cost per degree
of freedom where that exceeds one. GTSAM's nonlinear optimisers with a ``CustomFactor`` per
keyframe were tried first: their loop calls back into Python per factor, 25 times slower on
the 2,500 s log than these batched steps.

The noise: sigma_p and sigma_theta start from the windowed fit's residuals and are then
taken from the smoother's own residuals (robust, 1.4826 MAD); q comes from the heading
residuals of windows of 1, 2, 4, ... pose intervals (their variance grows as
2 sigma_theta^2 + q m with the wheel travel m), at the windowed estimate and again at the
smoother's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from symkin.calibration.odometry import Odometry
from symkin.calibration.unknowns import TIME_OFFSET
from symkin.errors import SymkinError, optional_module

__all__ = ["RunFit", "smooth", "require_gtsam", "KEYFRAME", "BODY"]

KEYFRAME = 0.5  # s between keyframes (the pose samples between them are all measurements)
BODY = ("body_x", "body_y", "body_yaw")  # the tracked body's pose in the base frame
_HUBER = 3.0  # on a factor's whitened residual norm (3 components)
_MAX_ITER = 12
_CONVERGED = 1e-5  # a step that lowers the cost by less than this fraction ends a stage
_FLOOR_TRAVEL = 1e-4  # m: the process noise of a keyframe interval where no wheel rolls
_Q_FLOOR = 1e-9  # rad^2 per m: far below any real wheel's slip
# m and rad: the least noise credited to a sample or an odometry factor (a computed log's
# rounding, far below any sensor), so that no factor outweighs the rest by orders
_NOISE_FLOOR = 1e-6
_OFFSET_STEP = 1e-3  # s: the forward difference of the odometry in the time offset
_MIN_WINDOWS = 50  # windows of one length that give its variance (within about 20 %)


@dataclass(frozen=True)
class RunFit:
    """The whole-run estimate: ``values`` of ``names`` (SI), their covariance (n, n), the
    noise (sigma_p m, sigma_theta rad per sample), the slip q (rad^2 per m of wheel
    travel), keyframes, pose samples, samples Huber-down-weighted, Gauss-Newton steps."""

    names: list[str]
    values: dict[str, float]
    covariance: np.ndarray
    sigma: tuple[float, float]
    process: float
    keyframes: int
    samples: int
    downweighted: int
    iterations: int
    # pose samples far off the smoothed path (beyond twice the Huber threshold: tracking
    # glitches), largest first: (time s, position m, heading rad) of each one's residual
    outliers: tuple[tuple[float, float, float], ...] = ()


def require_gtsam():
    """The gtsam module, or the one-line error saying how to install it."""
    return optional_module("gtsam", "the whole-run fit needs GTSAM: pip install "
                           "'symkin[calibration]' (or gtsam>=4.3), or give --fit windows")


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def _rot(t: np.ndarray) -> np.ndarray:
    """(..., 2, 2) rotations by the angles t (...)."""
    c, s = np.cos(t), np.sin(t)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


_J = np.array([[0.0, -1.0], [1.0, 0.0]])  # d R(t) / dt = R(t) J


def _retract(poses: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """(n, 3) poses X o Exp(delta) on SE(2) (delta: (n, 3) in each pose's own frame)."""
    w = delta[:, 2]
    small = np.abs(w) < 1e-9
    safe = np.where(small, 1.0, w)
    a = np.where(small, 1.0 - w**2 / 6, np.sin(safe) / safe)
    b = np.where(small, w / 2, (1 - np.cos(safe)) / safe)
    local = np.column_stack([a * delta[:, 0] - b * delta[:, 1], b * delta[:, 0] + a * delta[:, 1]])
    moved = np.einsum("nab,nb->na", _rot(poses[:, 2]), local)
    return np.column_stack([poses[:, :2] + moved, poses[:, 2] + w])


class _Chain:
    """The log cut at the keyframes: keyframe k at pose sample ``first + K k``, its samples
    ``first + K k ... first + K (k + 1) - 1``, the odometry P (n, K + 1, 3) from keyframe k
    to each of them and to the next keyframe, and dP/dz (n, K + 1, 3, n_z), at z."""

    def __init__(self, odo: Odometry, names: list[str], values: dict[str, float],
                 spacing: float, offset: bool) -> None:
        # z: the model's unknowns ``names``, then the time offset if ``offset``
        self.odo, self.names, self.fit_offset = odo, list(names), offset
        self.offset = float(values.get("time_offset", 0.0))
        pt = odo.log.pose.time
        step = float(np.median(np.diff(pt[odo.first:odo.last + 1])))
        self.K = max(1, int(round(spacing / step)))
        self.n = (odo.last - odo.first) // self.K
        if self.n < 2:
            raise SymkinError(f"{odo.log.source}: {odo.last - odo.first + 1} pose samples make "
                              "fewer than two keyframes: too short a log for the whole-run fit "
                              "(give --fit windows)")
        self.keyframes = odo.first + self.K * np.arange(self.n + 1)
        self.intervals = np.arange(odo.first, self.keyframes[-1])
        samples = self.keyframes[:-1, None] + np.arange(self.K)[None, :]
        self.measured = odo.log.pose.pose[samples]  # (n, K, 3)
        U, _ = odo.inputs(self.offset, self.intervals)
        rolled = np.mean(np.abs(U[:len(odo.model.speeds)]), axis=0) * np.diff(pt)[self.intervals]
        self.travel = rolled.reshape(self.n, self.K).sum(axis=1)  # m per keyframe interval
        self._key: tuple[bytes, bool] | None = None

    def odometry(self, z: np.ndarray, jacobians: bool = True
                 ) -> tuple[np.ndarray, np.ndarray | None]:
        """(P, dP/dz) at z (dP/dz None unless ``jacobians``; memoised for the last z)."""
        key = (z.tobytes(), jacobians)
        if self._key in (key, (key[0], True)):
            return self._P, self._D
        offset = float(z[-1]) if self.fit_offset else self.offset
        values = dict(zip(self.names, z), time_offset=offset)
        inc, jac = self.odo.increments(values, self.intervals, jacobians)
        n, K, p = self.n, self.K, z.size
        if jacobians and self.fit_offset:  # the data are piecewise linear in the offset
            h = _OFFSET_STEP
            up, _ = self.odo.increments(dict(values, time_offset=offset + h), self.intervals,
                                        False)
            jac = np.concatenate([jac, ((up - inc) / h)[..., None]], axis=2)
        inc = inc.reshape(3, n, K)
        heading = np.concatenate([np.zeros((n, 1)), np.cumsum(inc[2], axis=1)], axis=1)
        c, s = np.cos(heading[:, :-1]), np.sin(heading[:, :-1])
        ex, ey = c * inc[0] - s * inc[1], s * inc[0] + c * inc[1]
        P = np.zeros((n, K + 1, 3))
        P[:, 1:, 0], P[:, 1:, 1], P[:, :, 2] = np.cumsum(ex, 1), np.cumsum(ey, 1), heading
        if not jacobians:
            self._key, self._P, self._D = key, P, None
            return P, None
        jac = jac.reshape(3, n, K, p)
        dh = np.concatenate([np.zeros((n, 1, p)), np.cumsum(jac[2], axis=1)], axis=1)
        dex = c[..., None] * jac[0] - s[..., None] * jac[1] - ey[..., None] * dh[:, :-1]
        dey = s[..., None] * jac[0] + c[..., None] * jac[1] + ex[..., None] * dh[:, :-1]
        D = np.zeros((n, K + 1, 3, p))
        D[:, 1:, 0], D[:, 1:, 1], D[:, :, 2] = np.cumsum(dex, 1), np.cumsum(dey, 1), dh
        self._key, self._P, self._D = key, P, D
        return P, D


@dataclass
class _State:
    poses: np.ndarray  # (n + 1, 3) keyframe poses of the base
    z: np.ndarray  # (n_z,) the model's unknowns
    body: np.ndarray  # (3,) the tracked body in the base frame


class _Graph:
    """The factors' residuals and Jacobians, all at once."""

    def __init__(self, chain: _Chain, fitted_body: list[int], lever: float) -> None:
        self.chain, self.fitted_body, self.lever = chain, fitted_body, lever

    def measurements(self, s: _State, jacobians: bool = False):
        """Residuals (n, K, 3) (m, m, rad; not whitened) of every pose sample, and with
        ``jacobians`` their derivatives by the keyframe pose (n, K, 3, 3; right
        perturbation), z (n, K, 3, n_z) and the fitted body components (n, K, 3, n_b)."""
        c = self.chain
        P, D = c.odometry(s.z, jacobians)
        n, K = c.n, c.K
        co, si = np.cos(s.poses[:n, 2])[:, None], np.sin(s.poses[:n, 2])[:, None]
        cp, sp_ = np.cos(P[:, :K, 2]), np.sin(P[:, :K, 2])
        bx, by = s.body[0], s.body[1]
        # the body point in the keyframe's frame, and in the world
        ax, ay = P[:, :K, 0] + cp * bx - sp_ * by, P[:, :K, 1] + sp_ * bx + cp * by
        e = np.empty((n, K, 3))
        e[..., 0] = s.poses[:n, None, 0] + co * ax - si * ay - c.measured[..., 0]
        e[..., 1] = s.poses[:n, None, 1] + si * ax + co * ay - c.measured[..., 1]
        e[..., 2] = _wrap(s.poses[:n, None, 2] + P[:, :K, 2] + s.body[2] - c.measured[..., 2])
        if not jacobians:
            return e
        Hx = np.zeros((n, K, 3, 3))
        Hx[..., 0, 0], Hx[..., 0, 1] = co, -si
        Hx[..., 1, 0], Hx[..., 1, 1] = si, co
        Hx[..., 0, 2] = -co * ay - si * ax  # R J a
        Hx[..., 1, 2] = -si * ay + co * ax
        Hx[..., 2, 2] = 1.0
        # the body point turns with the odometry's heading: d a / dz adds J R_p b dtheta/dz
        dth = D[:, :K, 2]  # (n, K, p)
        dax = D[:, :K, 0] - (sp_ * bx + cp * by)[..., None] * dth
        day = D[:, :K, 1] + (cp * bx - sp_ * by)[..., None] * dth
        Hz = np.empty((n, K, 3, s.z.size))
        Hz[..., 0, :] = co[..., None] * dax - si[..., None] * day
        Hz[..., 1, :] = si[..., None] * dax + co[..., None] * day
        Hz[..., 2, :] = dth
        Hb = np.zeros((n, K, 3, 3))
        ct, st = co * cp - si * sp_, si * cp + co * sp_  # the rotation by X_theta + P_theta
        Hb[..., 0, 0], Hb[..., 0, 1], Hb[..., 1, 0], Hb[..., 1, 1] = ct, -st, st, ct
        Hb[..., 2, 2] = 1.0
        return e, Hx, Hz, Hb[..., self.fitted_body]

    def odometry(self, s: _State, jacobians: bool = False):
        """Residuals (n, 3) of the odometry between consecutive keyframes (the actual
        relative pose less the odometry's, in keyframe k's frame), and with ``jacobians``
        their derivatives by X_k, X_k+1 (n, 3, 3) and z (n, 3, n_z)."""
        c = self.chain
        P, D = c.odometry(s.z, jacobians)
        a, b = s.poses[:-1], s.poses[1:]
        Ra = _rot(a[:, 2])
        local = np.einsum("nba,nb->na", Ra, b[:, :2] - a[:, :2])  # R_a^T (p_b - p_a)
        turn = b[:, 2] - a[:, 2]
        e = np.column_stack([local - P[:, c.K, :2], _wrap(turn - P[:, c.K, 2])])
        if not jacobians:
            return e
        n = c.n
        Ha = np.zeros((n, 3, 3))
        Ha[:, :2, :2] = -np.eye(2)
        Ha[:, :2, 2] = -local @ _J.T
        Ha[:, 2, 2] = -1.0
        Hb = np.zeros((n, 3, 3))
        Hb[:, :2, :2] = _rot(turn)
        Hb[:, 2, 2] = 1.0
        return e, Ha, Hb, -D[:, c.K]  # type: ignore[index]


def _robust(norm: np.ndarray) -> np.ndarray:
    """IRLS weights of whitened residual norms: Huber's (1 within _HUBER, then _HUBER / norm)
    tapered to 0 from 2 _HUBER to 4 _HUBER (Tukey's biweight taper), so that a tracking
    glitch of many sigma counts for nothing rather than for _HUBER sigma (with a smoother's
    small standard errors, 10 % of glitches at Huber's weight would bias it)."""
    norm = np.maximum(norm, 1e-300)
    w = np.minimum(1.0, _HUBER / norm)
    u = np.clip((norm - 2 * _HUBER) / (2 * _HUBER), 0.0, 1.0)
    # never quite 0: a keyframe whose samples are all glitches stays tied to its neighbours
    return np.maximum(w * (1 - u**2) ** 2, 1e-6)


def _process_noise(odo: Odometry, values: dict[str, float]) -> float:
    """q (rad^2 per m of wheel travel): the slope of the heading residual's variance against
    the wheel travel over windows of 1, 2, 4, ... pose intervals (at least _MIN_WINDOWS each),
    each length's variance robust (1.4826 MAD, squared), by weighted least squares; the
    floor when the slope is within three standard errors of zero."""
    j = np.arange(odo.first, odo.last)
    _, twists, dt = odo.path_twists(values)
    heading = np.concatenate([[0.0], np.cumsum(twists[2] * dt)])
    reference = odo.log.pose.pose[odo.first:odo.last + 1, 2]
    U, _ = odo.inputs(float(values.get("time_offset", 0.0)), j)
    rolled = np.mean(np.abs(U[:len(odo.model.speeds)]), axis=0) * dt
    wheel = np.concatenate([[0.0], np.cumsum(rolled)])
    points = []
    span = 1
    while span <= max(1, j.size // _MIN_WINDOWS):
        starts = np.arange(0, j.size - span + 1, span)
        ends = starts + span
        m = wheel[ends] - wheel[starts]
        moving = m > 0
        if moving.sum() >= _MIN_WINDOWS:
            r = ((heading[ends] - heading[starts]) - (reference[ends] - reference[starts]))[moving]
            points.append((float(np.mean(m[moving])), _mad(r) ** 2, int(moving.sum())))
        span *= 2
    if len(points) < 2:
        return _Q_FLOOR
    m, v, count = (np.array(c, dtype=float) for c in zip(*points))
    # a robust variance of n residuals errs by about v sqrt(2.7 / n) (MAD's efficiency)
    w = np.sqrt(count / 2.7) / np.maximum(v, 1e-300)
    A = np.column_stack([np.ones_like(m), m]) * w[:, None]
    (_, q), *_ = np.linalg.lstsq(A, v * w, rcond=None)
    se = math.sqrt(max(float(np.linalg.pinv(A.T @ A)[1, 1]), 0.0))
    # a slope within three of its standard errors of zero is no evidence of slip (three:
    # the lengths' variances share data, so the standard error is somewhat optimistic)
    return max(float(q), _Q_FLOOR) if q > 3 * se else _Q_FLOOR


def _quantum(odo: Odometry) -> float:
    """The wheels' travel resolution, m: the smallest step of a logged wheel angle (an
    encoder's count, 2 pi / counts per revolution) times its radius, when the steps are
    whole numbers of it; 0 for continuous angles and for logged speeds."""
    wheels = odo.log.wheels
    if wheels.kind != "angle":
        return 0.0
    steps = np.abs(np.diff(wheels.values, axis=0))
    steps = steps[steps > 1e-12]
    if not steps.size:
        return 0.0
    count = np.min(steps)
    # quantised: (nearly) every step a whole number of the smallest (else continuous angles)
    multiple = steps / count
    if np.mean(np.abs(multiple - np.round(multiple)) < 0.01) < 0.99:
        return 0.0
    return float(count * np.max(odo.radii))


def _lever(odo: Odometry) -> float:
    """The driven wheels' RMS distance from the base origin, m (a wheel slipping by d m turns
    the base by about d / l and moves it by about d)."""
    values = odo.model.robot.defaults()
    squares = [float(sp.sympify(w.x * w.x + w.y * w.y).xreplace(values).evalf())
               for w in odo.model.robot.driven]
    return max(math.sqrt(float(np.mean(squares))), 1e-3)


def _solve(graph, ordering, source: str):
    """The linear graph's solution, or the one-line error when GTSAM finds it singular."""
    import gtsam
    try:
        return graph.eliminateMultifrontal(ordering, gtsam.EliminateQR).optimize()
    except RuntimeError as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise SymkinError(f"{source}: the whole-run fit is singular ({first}): give --fit "
                          "windows") from None


def _mad(v: np.ndarray) -> float:
    return float(1.4826 * np.median(np.abs(v - np.median(v))))


def smooth(odo: Odometry, names: list[str], start: dict[str, float],
           sigma: tuple[float, float], spacing: float = KEYFRAME,
           robust: bool = True) -> RunFit:
    """The whole-run estimate of ``names``: the model's unknowns (``odo``'s, in its order),
    the time offset if among them (the odometry's derivative in it by forward differences),
    any of ``BODY``; from ``start`` (every unknown, the time offset, ``BODY`` values,
    default 0); ``sigma``: the windowed fit's noise scales (m, rad per window, two pose
    samples' worth) to begin with; ``robust`` False: plain least squares (for comparison)."""
    gtsam = require_gtsam()
    offset = TIME_OFFSET in names
    model_names = [n for n in names if n not in BODY and n != TIME_OFFSET]
    z_names = model_names + ([TIME_OFFSET] if offset else [])
    fitted_body = [BODY.index(n) for n in names if n in BODY]
    chain = _Chain(odo, model_names, start, spacing, offset)
    graph = _Graph(chain, fitted_body, _lever(odo))
    n, K, p, nb = chain.n, chain.K, len(z_names), len(fitted_body)
    body = np.array([float(start.get(b, 0.0)) for b in BODY])
    # the base's keyframe poses from the measured body poses
    measured = odo.log.pose.pose[chain.keyframes]
    heading = measured[:, 2] - body[2]
    base = measured[:, :2] - np.einsum("nab,b->na", _rot(heading), body[:2])
    state = _State(np.column_stack([base, heading]),
                   np.array([start[m] for m in z_names], dtype=float), body)
    sig = np.array([sigma[0], sigma[0], sigma[1]]) / math.sqrt(2)  # per sample
    q = _process_noise(odo, start)
    Z, B = gtsam.symbol("z", 0), gtsam.symbol("b", 0)
    keys = [gtsam.symbol("x", k) for k in range(n + 1)]
    ordering = gtsam.Ordering()
    for key in keys + [Z] + ([B] if nb else []):
        ordering.push_back(key)
    unit3, unitK = gtsam.noiseModel.Unit.Create(3), gtsam.noiseModel.Unit.Create(3 * K)

    # the encoders' resolution: keyframe increments are differences of quantised angles
    floor = np.array([1.0, 1.0, 1.0 / graph.lever]) * _quantum(odo) / math.sqrt(6)

    def odometry_sigma(q: float) -> np.ndarray:
        m = chain.travel + _FLOOR_TRAVEL
        var = np.column_stack([q * graph.lever**2 * m, q * graph.lever**2 * m, q * m])
        return np.sqrt(var + np.maximum(floor, _NOISE_FLOOR)**2)

    def cost(s: _State, wm: np.ndarray, wo: np.ndarray, so: np.ndarray) -> float:
        em = graph.measurements(s) / sig
        eo = graph.odometry(s) / so
        return float(0.5 * np.sum(wm[..., None] * em**2) + 0.5 * np.sum(wo[:, None] * eo**2))

    def linear(s: _State, wm: np.ndarray, wo: np.ndarray, so: np.ndarray):
        e, Hx, Hz, Hb = graph.measurements(s, jacobians=True)
        scale = (np.sqrt(wm)[..., None] / sig)[..., None]  # (n, K, 3, 1)
        e, Hx, Hz, Hb = e * scale[..., 0], Hx * scale, Hz * scale, Hb * scale
        eo, Ha, Hn, Hzo = graph.odometry(s, jacobians=True)
        so_scale = (np.sqrt(wo)[:, None] / so)[..., None]
        eo, Ha, Hn, Hzo = eo * so_scale[..., 0], Ha * so_scale, Hn * so_scale, Hzo * so_scale
        gfg = gtsam.GaussianFactorGraph()
        for k in range(n):
            rows = (3 * K, -1)
            if nb:
                gfg.add(gtsam.JacobianFactor(keys[k], Hx[k].reshape(rows), Z, Hz[k].reshape(rows),
                                             B, Hb[k].reshape(rows), -e[k].ravel(), unitK))
            else:
                gfg.add(gtsam.JacobianFactor(keys[k], Hx[k].reshape(rows), Z, Hz[k].reshape(rows),
                                             -e[k].ravel(), unitK))
            gfg.add(gtsam.JacobianFactor(keys[k], Ha[k], keys[k + 1], Hn[k], Z, Hzo[k],
                                         -eo[k], unit3))
        return gfg

    def step(s: _State, delta, factor: float) -> _State:
        d = np.array([delta.at(key) for key in keys]) * factor
        body = s.body.copy()
        if nb:
            body[fitted_body] += delta.at(B) * factor
        return _State(_retract(s.poses, d), s.z + delta.at(Z) * factor, body)

    def weights(s: _State, so: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not robust:
            return np.ones((n, K)), np.ones(n)
        wm = _robust(np.linalg.norm(graph.measurements(s) / sig, axis=-1))
        wo = _robust(np.linalg.norm(graph.odometry(s) / so, axis=-1))
        return wm, wo

    iterations = 0
    for stage in range(2):  # the noise as first judged, then as the smoother's residuals say
        so = odometry_sigma(q)
        # the first step unweighted: the keyframes start at measured poses, whose noise would
        # make every odometry factor look like an outlier and cut the chain
        wm, wo = np.ones((n, K)), np.ones(n)
        for _ in range(_MAX_ITER):
            iterations += 1
            current = cost(state, wm, wo, so)
            delta = _solve(linear(state, wm, wo, so), ordering, odo.log.source)
            factor = 1.0
            trial = step(state, delta, factor)
            trial_cost = cost(trial, wm, wo, so)
            while not trial_cost <= current and factor > 1e-3:  # halve a step that overshoots
                factor *= 0.5
                trial = step(state, delta, factor)
                trial_cost = cost(trial, wm, wo, so)
            if not trial_cost <= current:
                break
            state = trial
            wm, wo = weights(state, so)
            if current - trial_cost <= _CONVERGED * trial_cost:
                break
        if stage == 0:
            e = graph.measurements(state)
            position = _mad(e[..., :2].ravel())
            sig = np.maximum([position, position, _mad(e[..., 2].ravel())], _NOISE_FLOOR)
            q = _process_noise(odo, dict(start, **dict(zip(z_names, state.z))))
    gfg = linear(state, wm, wo, so)
    marginals = gtsam.Marginals(gfg, _solve(gfg, ordering, odo.log.source))
    covariance = marginals.marginalCovariance(Z)
    if nb:
        joint = gtsam.KeyVector()
        joint.append(Z)
        joint.append(B)
        covariance = marginals.jointMarginalCovariance(joint).fullMatrix()
    # whitened costs per degree of freedom: 2 cost / (residuals - unknowns)
    dof = 3 * n * K + 3 * n - 3 * (n + 1) - p - nb
    covariance = covariance * max(1.0, 2.0 * cost(state, wm, wo, so) / max(dof, 1))
    values = dict(zip(z_names, map(float, state.z)))
    values.update({BODY[i]: float(state.body[i]) for i in fitted_body})
    order = z_names + [BODY[i] for i in fitted_body]
    index = [order.index(name) for name in names]
    return RunFit(list(names), {name: values[name] for name in names},
                  covariance[np.ix_(index, index)], (float(sig[0]), float(sig[2])), q, n + 1,
                  n * K, int(np.sum(wm < 1.0)), iterations, _outliers(chain, graph, state, sig))


def _outliers(chain: _Chain, graph: _Graph, state: _State, sig: np.ndarray
              ) -> tuple[tuple[float, float, float], ...]:
    """The pose samples beyond twice the Huber threshold, largest first."""
    e = graph.measurements(state)
    norm = np.linalg.norm(e / sig, axis=-1)
    far = np.argwhere(norm > 2 * _HUBER)
    times = chain.odo.log.pose.time[chain.keyframes[:-1, None] + np.arange(chain.K)[None, :]]
    found = sorted(((float(norm[k, i]), float(times[k, i]), float(np.hypot(*e[k, i, :2])),
                     float(e[k, i, 2])) for k, i in far), reverse=True)
    return tuple((t, d, h) for _, t, d, h in found)
