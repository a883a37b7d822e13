"""The calibration fit: weighted, robust nonlinear least squares over windowed odometry.

Unknowns z (``unknowns``) are estimated by Levenberg-Marquardt on the window residuals of
``odometry.Odometry`` (exact Jacobians from CasADi's AD of the generated ``fk_local``),

    minimise  sum_w  rho_w(z) * sum_c (r_wc(z) / sigma_c)^2 ,

with per-component noise scales sigma_c (x and y pooled, theta on its own) estimated
robustly (1.4826 MAD) from the residuals, first at the nominal values, then at the first
estimate; and Huber weights rho_w = min(1, c / e_w) on each window's RMS normalised residual
e_w (c = 2: a window with a pose glitch or a slipping wheel counts less; Gaussian windows
exceed c with probability 0.7 %), by iterative reweighting.

Covariance: the cluster-robust sandwich A^-1 B A^-1 (with the CR1 small-sample factor),
A = J^T W J and B the sum over windows of g_w g_w^T, g_w = J_w^T W_w r_w: right when the
noise scales are misjudged, heteroscedastic (noise growing with speed) or correlated
within a window (wheel noise accumulates along it); windows are independent by
construction (one interval apart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from symkin.calibration.drift import Drift, straight_drift
from symkin.calibration.identify import Held, identifiable, on_log
from symkin.calibration.log import Log
from symkin.calibration.odometry import Odometry, integrate
from symkin.calibration.smoother import RunFit, smooth
from symkin.calibration.squares import UmbmarkCheck, umbmark_check
from symkin.calibration.unknowns import (
    LIKELY_CAUSES,
    TIME_OFFSET,
    Unknown,
    calibration_key,
    default_unknowns,
    far_from_nominal,
    nominal_radii,
    resolve_unknowns,
)
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.runtime import casadi_module

__all__ = ["Options", "Residuals", "Calibration", "calibrate", "odometry_path", "HUBER"]

HUBER = 2.0  # the default Huber threshold on a window's RMS normalised residual
_MAX_ITER = 60
_FLOOR = 1e-6  # m and rad: the smallest noise scale a log is credited with


@dataclass(frozen=True)
class Options:
    """``params``: the unknowns' names (None: the defaults); ``time_offset``: None to
    estimate it within ±``max_offset`` s, else the known offset (s); ``window``: the
    odometry window (s); ``huber``: the robust loss's threshold (see HUBER)."""

    params: list[str] | None = None
    time_offset: float | None = None
    max_offset: float = 0.5
    window: float = 2.0
    # None: plain least squares (for comparison; the whole-run fit unweighted too)
    huber: float | None = HUBER
    # "run": the windowed fit, then the whole-run smoother (``smoother``) from its estimate;
    # "windows": the windowed fit alone
    fit: str = "run"


@dataclass(frozen=True)
class Residuals:
    """Window residuals (3, n_windows) (m, m, rad) at some values, with their RMS, and the
    dead-reckoned path over the whole log (n, 3) with its RMS and final position error."""

    windows: np.ndarray
    path: np.ndarray
    path_time: np.ndarray

    @property
    def rms(self) -> tuple[float, float, float]:
        return tuple(float(np.sqrt(np.mean(c**2))) for c in self.windows)  # type: ignore

    def path_error(self, reference: np.ndarray) -> tuple[float, float]:
        """(RMS, final) position error of the dead-reckoned path against ``reference``
        (n, 3), m."""
        d = np.hypot(*(self.path[:, :2] - reference[:, :2]).T)
        return float(np.sqrt(np.mean(d**2))), float(d[-1])


@dataclass
class Calibration:
    """The result: estimates (SI units) with standard errors and correlations, what was
    held with the reason, and the residuals before and after."""

    robot: str
    log: str
    unknowns: list[Unknown]
    estimate: dict[str, float]
    stderr: dict[str, float]
    correlation: np.ndarray
    held: list[Held]
    before: Residuals
    after: Residuals
    reference: np.ndarray  # (n, 3) the reference poses of the dead-reckoned path
    window_times: np.ndarray  # (n_windows,) s: each window's end on the pose clock
    sigma: tuple[float, float]  # the noise scales (m, rad) of the final weighting
    windows: int
    window: float  # s
    downweighted: int  # windows with a Huber weight below 1
    iterations: int
    keys: dict[str, str] = field(default_factory=dict)  # unknown -> [calibration] key
    run: RunFit | None = None  # the whole-run fit, when it ran (Options.fit "run")
    drift: Drift | None = None  # the straight-run drift the covariance predicts
    # UMBmark on the log's squares beside the fit (a differential drive's log with squares)
    umbmark: UmbmarkCheck | None = None
    # the description's [calibration] before this one (key -> value): the unknowns started
    # there, and the keys not estimated again are kept
    previous: dict = field(default_factory=dict)

    def values(self) -> dict[str, float]:
        """The ``[calibration]`` table: key -> estimate (rad, m); the time offset and the
        tracked body's pose (the log's, not the robot's) excluded."""
        return {self.keys[u.name]: self.estimate[u.name] for u in self.unknowns
                if u.kind not in ("time_offset", "extrinsic")}


def calibrate(model: KinematicModel, log: Log, options: Options = Options(),
              module: ModuleType | None = None) -> Calibration:
    """Estimate the unknowns of ``model`` (tangential wheel speeds) from ``log``; ``module``:
    the model's generated CasADi module (default: rendered here)."""
    if model.wheel_speed != "tangential":
        raise SymkinError("calibration works on the model with tangential wheel speeds")
    if options.fit not in ("run", "windows"):
        raise SymkinError(f"--fit {options.fit!r}: expected run or windows")
    robot = model.robot
    module = casadi_module(model) if module is None else module
    defaults = {name: float(value) for name, value in module.DEFAULT_PARAMS.items()}
    radii = np.array(nominal_radii(robot))
    estimate_offset = options.time_offset is None
    if options.params is None:
        candidates = default_unknowns(model, estimate_offset, body=True)
    else:
        candidates = resolve_unknowns(model, options.params, estimate_offset, body=True)
    candidates, held = identifiable(model, module, candidates)
    start = {u.name: u.nominal for u in candidates}
    start.update({n: defaults[n] for n in defaults if n not in start})
    fixed_offset = 0.0 if options.time_offset is None else float(options.time_offset)
    max_offset = options.max_offset if estimate_offset else abs(fixed_offset)
    odo = Odometry(model, module, log, [u.name for u in candidates], defaults, radii,
                   options.window, max_offset)
    if estimate_offset:
        start[TIME_OFFSET] = _offset_guess(odo, start, options.max_offset)
    else:
        start[TIME_OFFSET] = fixed_offset
    # identifiability on this log, at the start values
    residual, jac = odo.evaluate(start)
    sigma = _noise_scales(residual)
    weights = _row_weights(residual, sigma, np.ones(residual.shape[1]))
    kept, held_log = on_log(jac, weights, candidates, _facts(odo, model))
    held += held_log
    if any(h.name == TIME_OFFSET for h in held_log):  # not in this log: none is applied
        start[TIME_OFFSET] = 0.0
    if not kept:
        reasons = "; ".join(f"{h.name}: {h.reason}" for h in held) or "nothing to estimate"
        raise SymkinError(f"{log.source}: the log identifies none of the parameters ({reasons})")
    odo = Odometry(model, module, log, [u.name for u in kept], defaults, radii,
                   options.window, max_offset)
    values = dict(start)
    iterations = 0
    for _ in range(2):  # noise scales at the start values, then at the first estimate
        residual, _ = odo.evaluate(values)
        sigma = _noise_scales(residual)
        values, n = _levenberg_marquardt(odo, kept, values, sigma, options.huber)
        iterations += n
    residual, jac = odo.evaluate(values)
    rho = _huber(residual, sigma, options.huber)
    cov = _sandwich(residual, jac, sigma, rho)
    if TIME_OFFSET in values and estimate_offset and abs(values[TIME_OFFSET]) >= (
            options.max_offset - 1e-9):
        raise SymkinError(f"{log.source}: the time offset between the wheel and pose streams "
                          f"reaches the search limit of {options.max_offset:g} s: the streams "
                          "are not synchronised; give --time-offset SECONDS or a larger "
                          "--max-offset")
    run = None
    if options.fit == "run":
        try:
            run = smooth(odo, [u.name for u in kept], values, sigma,
                         robust=options.huber is not None)
        except SymkinError:  # singular: name what the windowed fit found, if it is absurd
            far = far_from_nominal(kept, values, {u.name: calibration_key(robot, u)
                                                  for u in kept})
            if not far:
                raise
            raise SymkinError(f"{log.source}: the windowed fit ends far from any tolerance "
                              f"({', '.join(far)}) and the whole-run fit cannot start from "
                              f"there: {LIKELY_CAUSES}") from None
        values.update(run.values)
        cov = run.covariance
    stderr = {u.name: float(math.sqrt(max(cov[k, k], 0.0))) for k, u in enumerate(kept)}
    d = np.sqrt(np.maximum(np.diag(cov), 1e-300))
    correlation = cov / np.outer(d, d)
    # before: the model as it was, no time offset either (unless one was given)
    nominal_values = dict(start, **{TIME_OFFSET: fixed_offset})
    nominal_values.update({u.name: u.nominal for u in kept if u.kind != "time_offset"})
    before = _residuals(odo, nominal_values)
    after = _residuals(odo, values)
    return Calibration(
        robot=robot.name, log=log.source, unknowns=kept,
        estimate={u.name: float(values[u.name]) for u in kept}, stderr=stderr,
        correlation=correlation, held=held, before=before, after=after,
        reference=log.pose.pose[odo.first:odo.last + 1],
        window_times=log.pose.time[odo.windows.ends], sigma=sigma,
        previous=dict(robot.calibration),
        windows=len(odo.windows), window=options.window,
        downweighted=int(np.sum(rho < 1.0)), iterations=iterations,
        keys={u.name: calibration_key(robot, u) for u in kept}, run=run,
        drift=straight_drift(odo, values, cov, [u.name for u in kept]),
        umbmark=umbmark_check(model, module, log, radii, values))


def _noise_scales(residual: np.ndarray) -> tuple[float, float]:
    """Robust (MAD) scales of the window residuals: position (x and y pooled, m), heading
    (rad); floored so that a noise-free log still weighs both."""
    def mad(v: np.ndarray) -> float:
        return float(1.4826 * np.median(np.abs(v - np.median(v))))
    pos = mad(np.concatenate([residual[0], residual[1]]))
    ang = mad(residual[2])
    # floors far below any sensor's noise (1 um, 1 urad) but above a computed log's rounding,
    # so that neither component outweighs the other by orders of magnitude
    return max(pos, _FLOOR), max(ang, _FLOOR)


def _huber(residual: np.ndarray, sigma: tuple[float, float], threshold: float | None
           ) -> np.ndarray:
    """(n_windows,) Huber weights on each window's RMS normalised residual (all 1 without a
    threshold)."""
    if threshold is None:
        return np.ones(residual.shape[1])
    scale = np.array([sigma[0], sigma[0], sigma[1]])[:, None]
    e = np.sqrt(np.mean((residual / scale) ** 2, axis=0))
    return np.minimum(1.0, threshold / np.maximum(e, 1e-300))


def _row_weights(residual: np.ndarray, sigma: tuple[float, float], rho: np.ndarray
                 ) -> np.ndarray:
    """(3 n_windows,) weights of the residual rows (window-major): rho_w / sigma_c^2."""
    scale = np.array([sigma[0], sigma[0], sigma[1]]) ** -2
    return (rho[:, None] * scale[None, :]).ravel()


def _cost(residual: np.ndarray, weights: np.ndarray) -> float:
    r = residual.ravel(order="F")
    return float(np.sum(weights * r * r))


def _levenberg_marquardt(odo: Odometry, unknowns: list[Unknown], values: dict[str, float],
                         sigma: tuple[float, float], huber: float | None
                         ) -> tuple[dict[str, float], int]:
    """Minimise the weighted cost over the unknowns, the Huber weights renewed at every
    accepted step. Returns (values, iterations)."""
    names = [u.name for u in unknowns]
    scales = np.array([u.scale for u in unknowns])
    values = dict(values)
    residual, jac = odo.evaluate(values)
    rho = _huber(residual, sigma, huber)
    weights = _row_weights(residual, sigma, rho)
    cost = _cost(residual, weights)
    damping = 1e-3
    for iteration in range(1, _MAX_ITER + 1):
        r = residual.ravel(order="F")
        A = jac.T @ (weights[:, None] * jac)
        g = jac.T @ (weights * r)
        diag = np.maximum(np.diag(A), 1e-12 * max(float(np.max(np.diag(A))), 1e-300))
        improved = False
        for _ in range(30):
            try:
                step = -np.linalg.solve(A + damping * np.diag(diag), g)
            except np.linalg.LinAlgError:
                damping *= 10.0
                continue
            trial = dict(values)
            for k, n in enumerate(names):
                trial[n] = values[n] + float(step[k])
            if TIME_OFFSET in trial and abs(trial[TIME_OFFSET]) > odo.max_offset:
                trial[TIME_OFFSET] = math.copysign(odo.max_offset, trial[TIME_OFFSET])
            t_res, _ = odo.evaluate_residual(trial)  # the Jacobian only once accepted
            t_cost = _cost(t_res, weights)
            if np.isfinite(t_cost) and t_cost <= cost:
                improved = True
                break
            damping *= 4.0
        if not improved:
            return values, iteration
        values = trial
        residual, jac = odo.evaluate(values)
        damping = max(damping / 3.0, 1e-9)
        rho = _huber(residual, sigma, huber)
        weights = _row_weights(residual, sigma, rho)
        old, cost = cost, _cost(residual, weights)
        if np.all(np.abs(step) <= 1e-6 * scales) or old - cost <= 1e-10 * max(cost, 1e-300):
            return values, iteration
    return values, _MAX_ITER


def _sandwich(residual: np.ndarray, jac: np.ndarray, sigma: tuple[float, float],
              rho: np.ndarray) -> np.ndarray:
    """The cluster-robust covariance (windows as clusters), small-sample corrected.

    In whitened coordinates (each residual over its sigma_c) window w contributes the score
    g_w = rho_w J_w^T s_w and the Hessian of its loss to the bread: J_w^T J_w where the loss
    is quadratic (rho_w = 1), rho_w J_w^T (I - s s^T / |s|^2) J_w where the Huber loss is
    linear in |s| (a down-weighted window informs only across its residual's direction)."""
    n_w, p = residual.shape[1], jac.shape[1]
    scale = 1.0 / np.array([sigma[0], sigma[0], sigma[1]])
    s = (residual * scale[:, None]).T  # (n_w, 3)
    Jw = jac.reshape(n_w, 3, p) * scale[None, :, None]
    H = np.broadcast_to(np.eye(3), (n_w, 3, 3)).copy()
    linear = rho < 1.0
    if linear.any():
        unit = s[linear] / np.linalg.norm(s[linear], axis=1, keepdims=True)
        H[linear] = rho[linear, None, None] * (np.eye(3) - unit[:, :, None] * unit[:, None, :])
    A = np.einsum("wcp,wcd,wdq->pq", Jw, H, Jw)
    scores = np.einsum("wcp,wc->wp", Jw, rho[:, None] * s)
    B = scores.T @ scores
    try:
        inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        inv = np.linalg.pinv(A)
    # CR1: G / (G - 1) (N - 1) / (N - K), G windows, N = 3 G residuals, K unknowns
    n = 3 * n_w
    return inv @ B @ inv * (n_w / max(n_w - 1, 1)) * ((n - 1) / max(n - p, 1))


def _offset_guess(odo: Odometry, values: dict[str, float], max_offset: float) -> float:
    """The time offset (s) within +-max_offset that best aligns the heading rate the nominal
    model computes from the wheels with the reference's: the peak of their cross-correlation
    on a common grid of half the pose interval, refined by a parabola through its
    neighbours (the fit then estimates it with the rest)."""
    times, twists, dt = odo.path_twists({**values, TIME_OFFSET: 0.0})
    pose = odo.log.pose.pose[odo.first:odo.last + 1]
    step = 0.5 * float(np.median(dt))
    grid = np.arange(times[0], times[-1], step)
    middle = 0.5 * (times[1:] + times[:-1])
    model_rate = np.interp(grid, middle, twists[2])
    reference_rate = np.interp(grid, middle, np.diff(pose[:, 2]) / dt)
    a = model_rate - model_rate.mean()
    b = reference_rate - reference_rate.mean()
    lags = np.arange(-int(max_offset / step), int(max_offset / step) + 1)
    n = a.size
    size = 1 << int(np.ceil(np.log2(2 * n)))
    full = np.fft.irfft(np.conj(np.fft.rfft(a, size)) * np.fft.rfft(b, size), size)
    # full[k] = sum_i a[i] b[i + k] (negative k wrap around): per overlapping sample
    score = full[lags % size] / np.maximum(n - np.abs(lags), 1)
    best = int(np.argmax(score))
    shift = float(lags[best])
    if 0 < best < lags.size - 1:
        y0, y1, y2 = score[best - 1], score[best], score[best + 1]
        curvature = y0 - 2 * y1 + y2
        if curvature < 0:
            shift += 0.5 * (y0 - y2) / curvature
    # b lags a by k samples when the pose stream is behind: tau = k step
    return float(np.clip(shift * step, -max_offset, max_offset))


def _facts(odo: Odometry, model: KinematicModel) -> dict[str, float]:
    """What the log holds, for the reasons of identifiability (see identify.on_log)."""
    pose = odo.log.pose.pose[odo.first:odo.last + 1]
    d = np.diff(pose, axis=0)
    c, s = np.cos(pose[:-1, 2]), np.sin(pose[:-1, 2])
    lateral = -s * d[:, 0] + c * d[:, 1]
    speeds = np.diff(odo.travel, axis=0) / np.diff(odo.log.wheels.time)[:, None]
    _, twists, dt = odo.path_twists({})  # heading rate from the wheels: little noise
    return {"turning": float(np.sum(np.abs(twists[2]) * dt)),
            "sideways": float(np.sum(np.abs(lateral))),
            "travel": float(np.sum(np.hypot(d[:, 0], d[:, 1]))),
            "speed_change": float(np.ptp(speeds, axis=0).max()) if speeds.size else 0.0,
            "holonomic": float(model.structure.mobility == 3)}


def _residuals(odo: Odometry, values: dict[str, float]) -> Residuals:
    residual, _ = odo.evaluate_residual(values)
    times, twists, dt = odo.path_twists(values)
    start = odo.log.pose.pose[odo.first]
    return Residuals(residual, integrate(twists, dt, start), times)


def odometry_path(model: KinematicModel, log: Log, values: dict[str, float] | None = None,
                  module: ModuleType | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dead reckoning of ``log`` with ``model`` at ``values`` (parameter names and
    ``radius_<wheel>``, m; ``time_offset``, s; the rest nominal) from the first usable
    reference pose: (n,) times (s), (n, 3) odometry poses and (n, 3) the reference poses
    at those times (validation runs: compare the ends)."""
    module = casadi_module(model) if module is None else module
    values = dict(values or {})
    offset = abs(float(values.get(TIME_OFFSET, 0.0)))
    odo = Odometry(model, module, log, [], dict(module.DEFAULT_PARAMS),
                   np.array(nominal_radii(model.robot)), 1e-9, offset)
    times, twists, dt = odo.path_twists(values)
    return times, integrate(twists, dt, log.pose.pose[odo.first]), \
        log.pose.pose[odo.first:odo.last + 1]
