"""Integrated odometry over windows of a log, as a CasADi function of the unknowns.

The pose stream's samples s_0 < s_1 < ... cut the log into intervals. On interval j the
driven wheels' travel is read from their cumulative travel (linear between wheel samples) at
the wheel-clock times s_j - tau and s_{j+1} - tau (tau, the time offset: a pose recorded at s
is the robot's pose at wheel time s - tau), the steering angles at the interval's midpoint.
The mean wheel speeds of the interval, each times its wheel's radius ratio (calibrated /
nominal radius: the log's travel is at the nominal radius), go through the generated CasADi
``fk_local`` to a body twist, constant over the interval, and so to the exact SE(2)
increment (an arc). A window of ``span`` intervals composes its increments from the
reference pose at its start; its residual is the predicted minus the reference pose at its
end, in the start pose's frame (x, y in m, theta in rad). Consecutive windows leave one
interval between them, so no reference sample is shared and windows carry independent pose
noise (the fit's covariance treats each window as one independent cluster).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from types import ModuleType

import casadi as ca
import numpy as np

from symkin.calibration.log import Log
from symkin.calibration.unknowns import BODY
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError

__all__ = ["Windows", "Odometry", "arc_increments", "integrate"]

_SMALL_TURN = 1e-4  # rad per interval: below it the arc's series replaces sin(phi)/phi


@dataclass(frozen=True)
class Windows:
    """How the pose samples are grouped: window w runs from pose sample ``starts[w]`` over
    ``span`` intervals to ``starts[w] + span``; ``starts`` (n_windows,)."""

    span: int
    starts: np.ndarray

    @staticmethod
    def of(pose_time: np.ndarray, window: float, first: int, last: int) -> Windows:
        """Windows of about ``window`` s (at least 1 interval) between pose samples ``first``
        and ``last`` (inclusive), one interval apart."""
        step = float(np.median(np.diff(pose_time[first:last + 1])))
        span = max(1, int(round(window / step)))
        starts = np.arange(first, last - span + 1, span + 1)
        return Windows(span, starts)

    @property
    def ends(self) -> np.ndarray:
        return self.starts + self.span

    def __len__(self) -> int:
        return len(self.starts)


def relative_poses(pose: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """(3, n) the poses at ``ends`` in the frames of the poses at ``starts`` (m, m, rad)."""
    a, b = pose[starts], pose[ends]
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    return np.vstack([c * dx + s * dy, -s * dx + c * dy, b[:, 2] - a[:, 2]])


class Odometry:
    """The log's data on the pose intervals and the CasADi residual function.

    ``unknowns``: the names fitted, each a model parameter (by name), ``radius_<wheel>``
    (a driven wheel's radius, m), ``time_offset`` (s; applied to the data, not a CasADi
    input) or one of ``BODY`` (the tracked body's pose in the base frame: the windows
    compare B^-1 (odometry) B with the reference). ``defaults``: every model parameter's
    value (name -> SI value) for what is not fitted; ``radii``: the driven wheels' nominal
    radii (m), with which the log's travel was computed."""

    def __init__(self, model: KinematicModel, module: ModuleType, log: Log,
                 unknowns: list[str], defaults: dict[str, float], radii: np.ndarray,
                 window: float, max_offset: float) -> None:
        self.model = model
        self.module = module
        self.log = log
        self.unknowns = list(unknowns)
        # the model's unknowns (the forward kinematics' inputs): no time offset, no body pose
        self.model_unknowns = [n for n in unknowns if n != "time_offset" and n not in BODY]
        self.defaults = dict(defaults)
        self.radii = np.asarray(radii, dtype=float)
        self.travel = log.travel(self.radii)
        self.max_offset = max_offset
        pt = log.pose.time
        # the pose samples whose interval ends stay inside the wheel stream for |tau| <= max
        inside = (pt - max_offset >= log.wheels.time[0]) & (pt + max_offset
                                                              <= log.wheels.time[-1])
        if log.steering is not None:
            inside &= (pt - max_offset >= log.steering.time[0]) & (
                pt + max_offset <= log.steering.time[-1])
        index = np.flatnonzero(inside)
        if index.size < 2:
            if max_offset:
                raise SymkinError(f"{log.source}: shifted by a time offset of up to "
                                  f"{max_offset:g} s, the wheel and pose streams (overlapping "
                                  f"{log.duration:.3g} s) leave nothing to integrate")
            raise SymkinError(f"{log.source}: the wheel and pose streams overlap by "
                              f"{log.duration:.3g} s, too little to integrate anything")
        self.first, self.last = int(index[0]), int(index[-1])
        self.windows = Windows.of(pt, window, self.first, self.last)
        if len(self.windows) == 0:
            raise SymkinError(f"{log.source}: {log.duration:.3g} s of overlapping wheel and "
                              f"pose data hold no window of {window:g} s: record longer or "
                              "choose a shorter --window")
        self.reference = relative_poses(log.pose.pose, self.windows.starts, self.windows.ends)
        # the increments' functions mapped over one number of intervals
        self._mapped: tuple[int, ca.Function, ca.Function] | None = None

    # -- data on the intervals ----------------------------------------------------------

    @cached_property
    def intervals(self) -> np.ndarray:
        """Indices j of the intervals [s_j, s_j+1] the windows use, window by window."""
        w = self.windows
        return (w.starts[:, None] + np.arange(w.span)[None, :]).ravel()

    def inputs(self, offset: float, intervals: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """(n_inputs, n) mean inputs over the intervals (default: those the windows use) at
        the nominal radii, and (n,) their durations (s), at time offset ``offset`` (s)."""
        j = self.intervals if intervals is None else intervals
        pt = self.log.pose.time
        t0, t1 = pt[j] - offset, pt[j + 1] - offset
        wt = self.log.wheels.time
        travel = np.empty((self.travel.shape[1], j.size))
        for i in range(self.travel.shape[1]):
            column = self.travel[:, i]
            travel[i] = np.interp(t1, wt, column) - np.interp(t0, wt, column)
        dt = t1 - t0
        speeds = travel / dt
        if self.log.steering is None:
            return speeds, dt
        st = self.log.steering
        middle = 0.5 * (t0 + t1)
        steer = np.vstack([np.interp(middle, st.time, st.values[:, k])
                           for k in range(st.values.shape[1])])
        return np.vstack([speeds, steer]), dt

    # -- the CasADi function ------------------------------------------------------------

    @cached_property
    def _window_functions(self) -> tuple[ca.Function, ca.Function]:
        """One window as an SX function mapped over the windows: (prediction, Jacobian).

        window(z, U (n_inputs, span), dt (1, span)) -> the predicted pose at the window's
        end in its start frame (3,) and d/dz (3, n_z); z: the unknowns other than the time
        offset. The generated parameter stage (``prepare``) runs once per window and each
        interval evaluates ``fk_local_prepared``; SX keeps the evaluation a tight
        virtual-machine loop, mapped serially over the windows with z shared."""
        span = self.windows.span
        names = [n for n in self.unknowns if n != "time_offset"]
        z, U, dt, twist = self._twists(span, names)
        dx, dy, dth = arc_increments(twist, dt)
        x = y = heading = 0
        for j in range(span):
            c, s = ca.cos(heading), ca.sin(heading)
            x, y = x + c * dx[j] - s * dy[j], y + s * dx[j] + c * dy[j]
            heading = heading + dth[j]
        # the tracked body B (base frame) moves as B^-1 (base motion) B: its displacement is
        # R(-yaw) (d + R(dtheta) b - b), its turn the base's
        bx, by, yaw = (z[names.index(n)] if n in names else 0.0 for n in BODY)
        rx = x + ca.cos(heading) * bx - ca.sin(heading) * by - bx
        ry = y + ca.sin(heading) * bx + ca.cos(heading) * by - by
        end = ca.vertcat(ca.cos(yaw) * rx + ca.sin(yaw) * ry,
                         -ca.sin(yaw) * rx + ca.cos(yaw) * ry, heading)
        count = len(self.windows)
        window = ca.Function("window", [z, U, dt], [end, ca.jacobian(end, z)])
        mapped = window.map("windows", "serial", count, [0], [])
        only = ca.Function("window_end", [z, U, dt], [end]).map("ends", "serial", count,
                                                                 [0], [])
        return mapped, only

    def _twists(self, span: int, fitted: list[str] | None = None
                ) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """Symbols z (the unknowns ``fitted``, default the model's: no time offset, no
        tracked body), U (n_inputs, span) and dt (1, span), and the body twists (3, span) of
        the intervals: each wheel's speed times its radius ratio, the generated parameter
        stage (``prepare``) once, then ``fk_local_prepared`` per interval."""
        fitted = self.model_unknowns if fitted is None else fitted
        z = ca.SX.sym("z", len(fitted))
        params = ca.vertcat(*[z[fitted.index(n)] if n in fitted else self.defaults[n]
                              for n in self.module.PARAM_NAMES])
        n_speed = len(self.model.speeds)
        U = ca.SX.sym("U", len(self.model.inputs), span)
        dt = ca.SX.sym("dt", 1, span)
        scale = ca.vertcat(*[
            z[fitted.index(f"radius_{w.name}")] / self.radii[i]
            if f"radius_{w.name}" in fitted else 1.0
            for i, w in enumerate(self.model.robot.driven)])
        speeds = U[:n_speed, :] * ca.repmat(scale, 1, span)
        actual = ca.vertcat(speeds, U[n_speed:, :]) if self.model.steers else speeds
        functions = self.module.functions("SX")
        prepared = functions["prepare"](params)
        fk = functions["fk_local_prepared"]
        return z, U, dt, ca.horzcat(*[fk(actual[:, j], prepared) for j in range(span)])

    @cached_property
    def _increment_functions(self) -> tuple[ca.Function, ca.Function]:
        """increment(z, u (n_inputs, 1), dt) -> the interval's SE(2) increment (3,) in its
        start frame and d/dz (3, n_z); and the increment alone."""
        z, U, dt, twist = self._twists(1)
        d = ca.vertcat(*arc_increments(twist, dt))
        return (ca.Function("increment", [z, U, dt], [d, ca.jacobian(d, z)]),
                ca.Function("increment_only", [z, U, dt], [d]))

    def increments(self, values: dict[str, float], intervals: np.ndarray,
                   jacobians: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """The SE(2) increments (3, n) (m, m, rad) of the pose intervals ``intervals`` (n,)
        at ``values`` (the time offset applied to the data), each in its interval's start
        frame, and (if ``jacobians``, else None) their derivatives (3, n, n_z) with respect
        to the fitted unknowns but the time offset (in ``unknowns`` order)."""
        U, dt = self.inputs(float(values.get("time_offset", 0.0)), intervals)
        if self._mapped is None or self._mapped[0] != intervals.size:  # one size per fit
            self._mapped = (intervals.size, *(f.map(intervals.size, "serial")
                                              for f in self._increment_functions))
        z = self._z(values)
        if not jacobians:
            return self._mapped[2](z, U, dt[None, :]).full(), None
        inc, jac = self._mapped[1](z, U, dt[None, :])
        jac = jac.full().reshape(3, intervals.size, z.size) if z.size else \
            np.zeros((3, intervals.size, 0))
        return inc.full(), jac

    def twist_jacobian(self, values: dict[str, float], u: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """The body twist (3,) of the inputs ``u`` (n_inputs,) at ``values`` and its
        derivatives (3, n_z) with respect to the fitted unknowns but the time offset."""
        z, U, _, twist = self._twists(1)
        f = ca.Function("twist", [z, U], [twist, ca.jacobian(twist, z)])
        xi, jac = f(self._z(values), np.asarray(u, dtype=float).reshape(-1, 1))
        return np.array(xi).ravel(), np.array(jac).reshape(3, -1)

    def _z(self, values: dict[str, float]) -> np.ndarray:
        """The model's unknowns (no time offset, no tracked body) at ``values``."""
        return np.array([values[n] for n in self.model_unknowns], dtype=float)

    def _window_z(self, values: dict[str, float]) -> np.ndarray:
        """Every unknown but the time offset, in ``unknowns`` order (the windows' z)."""
        return np.array([values[n] for n in self.unknowns if n != "time_offset"], dtype=float)

    def evaluate_residual(self, values: dict[str, float]) -> tuple[np.ndarray, None]:
        """(3, n_windows) residuals only (m, m, rad), and None."""
        _, only = self._window_functions
        U, dt = self.inputs(float(values.get("time_offset", 0.0)))
        return np.array(only(self._window_z(values), U, dt[None, :])) - self.reference, None

    def path_twists(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dead reckoning over every pose interval from the first usable sample to the last:
        ((n + 1,) pose times (s), (3, n) body twists, (n,) durations (s)).

        The wheels' angular rates (the travel at the nominal radii over each interval, over
        the radius) become speeds through the generated ``wheel_speeds`` (so a calibrated
        description's radii apply as in firmware), times the ratio of a ``radius_<wheel>`` in
        ``values`` to the model's radius (one fitted here, not yet in the description)."""
        j = np.arange(self.first, self.last)
        U, dt = self.inputs(float(values.get("time_offset", 0.0)), j)
        params = np.array([values.get(n, self.defaults[n]) for n in self.module.PARAM_NAMES])
        functions = self.module.functions("SX")
        n = len(self.radii)
        wheel_speeds = functions["wheel_speeds"]
        model_radii = np.array(wheel_speeds(np.ones(n), params)).ravel()
        scale = np.array([values.get(f"radius_{w.name}", r) / r
                          for w, r in zip(self.model.robot.driven, model_radii)])
        U = U.copy()
        rates = U[:n] / self.radii[:, None]
        U[:n] = np.array(wheel_speeds.map(j.size, "serial")(
            rates, np.repeat(params[:, None], j.size, axis=1))) * scale[:, None]
        fk = functions["fk_local"].map(j.size, "serial")
        twists = np.array(fk(U, np.repeat(params[:, None], j.size, axis=1)))
        return self.log.pose.time[self.first:self.last + 1], twists, dt

    def evaluate(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """(3, n_windows) residuals and (3 n_windows, n_unknowns) their Jacobian (columns in
        ``unknowns`` order; rows window-major: x, y, theta of window 0, then window 1, ...),
        the time offset's column by central differences (the data are piecewise linear in
        it)."""
        mapped, _ = self._window_functions
        z = self._window_z(values)
        offset = float(values.get("time_offset", 0.0))
        U, dt = self.inputs(offset)
        end, jac = mapped(z, U, dt[None, :])
        residual = np.array(end) - self.reference
        count, n_z = len(self.windows), z.size
        # (3, n_z * count), window by window -> rows window-major
        jac = np.array(jac).reshape(3, count, n_z).transpose(1, 0, 2).reshape(3 * count, n_z) \
            if n_z else np.zeros((3 * count, 0))
        columns, k = [], 0
        for name in self.unknowns:
            if name == "time_offset":
                h = 1e-3
                up = self.evaluate_residual({**values, "time_offset": offset + h})[0]
                down = self.evaluate_residual({**values, "time_offset": offset - h})[0]
                columns.append(((up - down) / (2 * h)).ravel(order="F"))
            else:
                columns.append(jac[:, k])
                k += 1
        return residual, np.column_stack(columns) if columns else np.zeros((3 * count, 0))


def arc_increments(twist, dt):
    """The exact SE(2) increment (dx, dy, dtheta) of a twist (3, n) held for dt (1, n), in
    the interval's start frame: an arc (a line when the turn is below _SMALL_TURN, through
    the second-order series of sin(phi)/phi and (1 - cos(phi))/phi). CasADi or NumPy."""
    lib = ca if isinstance(twist, (ca.MX, ca.SX, ca.DM)) else np
    vx, vy, om = twist[0, :], twist[1, :], twist[2, :]
    phi = om * dt
    small = lib.fabs(phi) < _SMALL_TURN
    safe = lib.if_else(small, 1.0, phi) if lib is ca else np.where(small, 1.0, phi)
    sinc = (lib.sin(safe) / safe)
    cosc = ((1 - lib.cos(safe)) / safe)
    if lib is ca:
        sinc = ca.if_else(small, 1 - phi**2 / 6, sinc)
        cosc = ca.if_else(small, phi / 2 - phi**3 / 24, cosc)
    else:
        sinc = np.where(small, 1 - phi**2 / 6, sinc)
        cosc = np.where(small, phi / 2 - phi**3 / 24, cosc)
    dx = (vx * sinc - vy * cosc) * dt
    dy = (vx * cosc + vy * sinc) * dt
    return dx, dy, phi


def integrate(twists: np.ndarray, dt: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Dead reckoning: (n + 1, 3) poses from ``start`` (3,) through the twists (3, n) held
    for dt (n,) s each (the exact arcs)."""
    dx, dy, dth = arc_increments(twists, dt[None, :])
    dx, dy, dth = (np.asarray(v).ravel() for v in (dx, dy, dth))
    heading = start[2] + np.concatenate([[0.0], np.cumsum(dth)])
    c, s = np.cos(heading[:-1]), np.sin(heading[:-1])
    x = start[0] + np.concatenate([[0.0], np.cumsum(c * dx - s * dy)])
    y = start[1] + np.concatenate([[0.0], np.cumsum(s * dx + c * dy)])
    return np.column_stack([x, y, heading])
