"""UMBmark on a calibration log: the squares a differential drive drove in it, found from its
wheels, and Borenstein & Feng's correction (``umbmark``) computed from them beside the fit.

A square is four straight legs of about the same length joined by three turns of about 90 deg
the same way, ending near where it started by the robot's own (nominal) odometry: UMBmark's
test run, driven with or without rests, turning on the spot, under the odometry's control
(where the truth ends, metres away for a robot with large errors, is what UMBmark measures).
The legs are found on the wheels' own path (travel and heading at the nominal radii and
track, sampled every ``_STEP`` s): a leg is where the robot moves at more than a fifth of its
typical speed with its heading rate below a tenth of that; the square's run starts where the
first leg's motion starts and ends where the fourth leg's motion stops (while the robot
translates its way, however slowly).

Each square's return error is UMBmark's epsilon (true end minus dead-reckoned end, in the
start pose's frame), with the reference poses moved from the tracked body to the base frame by
the fit's estimate of the body's pose and onto the wheels' clock by its time offset, and
averaged over up to ``_AVERAGED`` s where the robot stands still at the run's ends: so the
nominal values, UMBmark's correction and the fit are compared on the same runs with the same
extrinsics (without them a body 50 mm from the base would add 71 mm to every return error:
the fourth leg ends turned by 270 deg). UMBmark's own measure of what is left, E_max,syst, is
the larger distance of the two directions' centres of gravity from zero.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from types import ModuleType

import numpy as np

from symkin.calibration.log import Log
from symkin.calibration.odometry import integrate
from symkin.calibration.umbmark import centre_of_gravity, umbmark_correction
from symkin.calibration.unknowns import BODY, TIME_OFFSET
from symkin.derivation.model import KinematicModel

__all__ = ["Square", "DiffDrive", "UmbmarkCheck", "differential_drive", "find_squares",
           "diff_drive_twists", "model_twists", "return_errors", "umbmark_check"]

_STEP = 0.05  # s: the grid the legs are found on (a few encoder counts per step)
_MOVING = 0.2  # a leg: speed above this fraction of the typical speed ...
_STRAIGHT = 0.1  # ... and the heading rate (times half the track) below this fraction of it
_STILL = 0.02  # standing still: the speed below this fraction of the typical speed
_MIN_SIDE = 0.25  # m: shorter legs are not a square's
_SIDES = 0.15  # the legs' lengths within this fraction of their mean
_CORNER = math.radians(20)  # each turn within this of 90 deg
_AWAY = 0.1  # the travel between two legs below this fraction of the side
_CLOSED = 0.25  # the run ends within this fraction of the side from its start
# s: the reference poses averaged where the robot stands still at a square's ends (the start
# heading's noise turns the whole return error: 0.5 deg of one sample on 3 m is 26 mm)
_AVERAGED = 1.0


@dataclass(frozen=True)
class Square:
    """One UMBmark run found in a log: ``start``, ``end`` s (wheel clock: the first leg's
    start, the fourth leg's end), ``side`` m (the legs' mean wheel travel at the nominal
    radii: the side the robot drove by its odometry), ``clockwise`` (turning right)."""

    start: float
    end: float
    side: float
    clockwise: bool
    # s: how long the robot stood still just before the start and just after the end (up to
    # _AVERAGED): the reference poses there are averaged, not one sample's noise taken
    still_before: float = 0.0
    still_after: float = 0.0


@dataclass(frozen=True)
class DiffDrive:
    """A differential drive's geometry at its nominal parameters: ``left``, ``right`` the
    indices of its wheels in ``robot.driven``, ``track`` m (the distance between them);
    ``track_parameter`` the one parameter the track is proportional to (None: none is)."""

    left: int
    right: int
    track: float
    track_parameter: str | None


@dataclass(frozen=True)
class UmbmarkCheck:
    """UMBmark on a log: the ``squares`` found; the paper's one-shot correction ``values``
    as unknowns (``radius_<wheel>`` m, and the track's parameter or ``track`` m; empty
    without squares in both directions); ``e_max``: E_max,syst (m) at the "nominal" values,
    "umbmark"'s correction and the "fit"'s estimate."""

    squares: tuple[Square, ...]
    values: dict[str, float]
    e_max: dict[str, float]
    track_parameter: str | None  # the parameter the track is proportional to (None: none)

    @property
    def clockwise(self) -> int:
        return sum(s.clockwise for s in self.squares)

    @property
    def counter_clockwise(self) -> int:
        return len(self.squares) - self.clockwise


def _params(module: ModuleType, values: dict[str, float]) -> np.ndarray:
    return np.array([values.get(n, float(module.DEFAULT_PARAMS[n]))
                     for n in module.PARAM_NAMES], dtype=float)


def _ik(module: ModuleType, params: np.ndarray, xi: tuple[float, float, float]) -> np.ndarray:
    ik = module.functions("SX")["ik_local"]
    with warnings.catch_warnings():  # a sideways probe of a contact model: not achievable
        warnings.simplefilter("ignore")
        return np.array(ik(np.array(xi, dtype=float), params), dtype=float).ravel()


def differential_drive(model: KinematicModel, module: ModuleType) -> DiffDrive | None:
    """The model as a differential drive at its nominal parameters, from its generated CasADi
    ``module``'s inverse kinematics (tangential wheel speeds): two
    driven wheels, no steering, u = (vx - track/2 omega, vx + track/2 omega) and blind to
    vy; None for any other robot."""
    if len(model.robot.driven) != 2 or model.steers or model.wheel_speed != "tangential":
        return None
    params = _params(module, {})
    forward, sideways, turn = (_ik(module, params, xi) for xi in
                               ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    if not (np.allclose(forward, 1.0, atol=1e-9) and np.allclose(sideways, 0.0, atol=1e-9)
            and abs(turn[0] + turn[1]) < 1e-9 * max(1.0, abs(turn[0])) and turn[0] != 0):
        return None
    left, right = (0, 1) if turn[0] < 0 else (1, 0)
    track = float(turn[right] - turn[left])
    return DiffDrive(left, right, track, _track_parameter(module, params, track))


def _track_parameter(module: ModuleType, params: np.ndarray, track: float) -> str | None:
    """The parameter the track is proportional to: doubling it, and only it, doubles it."""
    found = None
    for k, name in enumerate(module.PARAM_NAMES):
        changed = params.copy()
        changed[k] *= 2.0
        turn = _ik(module, changed, (0.0, 0.0, 1.0))
        doubled = abs(turn).sum()
        if abs(doubled - track) <= 1e-9 * track:
            continue
        if found is not None or abs(doubled - 2 * track) > 1e-9 * track:
            return None
        found = name
    return found


def _grid(log: Log, travel: np.ndarray, track: float, left: int, right: int
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wheels' path on a grid of ``_STEP`` s: times (G,), travel d (G,) m and heading h
    (G,) rad (nominal radii and track)."""
    t = log.wheels.time
    grid = np.arange(t[0], t[-1], _STEP)
    d = 0.5 * (travel[:, left] + travel[:, right])
    h = (travel[:, right] - travel[:, left]) / track
    return grid, np.interp(grid, t, d), np.interp(grid, t, h)


def find_squares(log: Log, travel: np.ndarray, drive: DiffDrive) -> list[Square]:
    """The UMBmark squares of ``log`` (see the module docstring), from its wheels' ``travel``
    (N, 2) m at the nominal radii and ``drive``'s track."""
    grid, d, h = _grid(log, travel, drive.track, drive.left, drive.right)
    if grid.size < 3:
        return []
    v = np.diff(d) / _STEP
    w = np.diff(h) * drive.track / 2 / _STEP
    typical = float(np.percentile(np.abs(v) + np.abs(w), 95))
    if typical <= 0:
        return []
    leg = (np.abs(v) > _MOVING * typical) & (np.abs(w) < _STRAIGHT * np.abs(v))
    moving = np.abs(v) > _STILL * typical
    legs = []  # (first grid index, last grid index) of each leg's motion
    k, n = 0, leg.size
    while k < n:
        if not leg[k]:
            k += 1
            continue
        stop = k
        while stop + 1 < n and leg[stop + 1]:
            stop += 1
        first, last = k, stop
        # the leg's motion: on while the robot still translates its way, however slowly
        ahead = (v * np.sign(v[k]) > 0) & (np.abs(w) <= np.abs(v))
        while first > 0 and ahead[first - 1]:
            first -= 1
        while last + 1 < n and ahead[last + 1]:
            last += 1
        legs.append((first, last + 1))
        k = stop + 1
    heading = 0.5 * (h[1:] + h[:-1])  # the wheels' own path: what the robot thought it drove
    path = np.vstack([np.zeros((1, 2)), np.cumsum(np.column_stack(
        [np.diff(d) * np.cos(heading), np.diff(d) * np.sin(heading)]), axis=0)])
    squares, i = [], 0
    while i + 4 <= len(legs):
        square = _square(legs[i:i + 4], grid, d, h, path)
        if square is None:
            i += 1
            continue
        before = after = 0
        first, last = legs[i][0], legs[i + 3][1]
        while before < _AVERAGED / _STEP and first - before > 0 and not moving[
                first - before - 1]:
            before += 1
        while after < _AVERAGED / _STEP and last + after < n and not moving[last + after]:
            after += 1
        squares.append(replace(square, still_before=before * _STEP, still_after=after * _STEP))
        i += 4
    return squares


def _reference(log: Log, offset: float):
    """The reference pose (3,) at wheel time t (the pose clock's t + offset), interpolated."""
    pt, pp = log.pose.time, log.pose.pose
    return lambda t: np.array([np.interp(t + offset, pt, pp[:, c]) for c in range(3)])


def _square(legs, grid, d, h, path) -> Square | None:
    lengths = np.array([d[b] - d[a] for a, b in legs])
    mean = float(lengths.mean())
    if mean < _MIN_SIDE or np.any(np.abs(lengths - mean) > _SIDES * mean):
        return None
    corners = np.array([h[legs[j + 1][0]] - h[legs[j][1]] for j in range(3)])
    if not (np.all(np.abs(np.abs(corners) - math.pi / 2) < _CORNER)
            and (np.all(corners > 0) or np.all(corners < 0))):
        return None
    if any(abs(d[legs[j + 1][0]] - d[legs[j][1]]) > _AWAY * mean for j in range(3)):
        return None
    if np.hypot(*(path[legs[3][1]] - path[legs[0][0]])) > _CLOSED * mean:
        return None
    return Square(float(grid[legs[0][0]]), float(grid[legs[3][1]]), mean,
                  bool(corners[0] < 0))


Twists = Callable[[np.ndarray], np.ndarray]  # wheel speeds (2, n) m/s -> body twists (3, n)


def diff_drive_twists(drive: DiffDrive, scale: np.ndarray, track: float) -> Twists:
    """UMBmark's odometry: the wheel speeds at the nominal radii times ``scale`` (2,)
    (actual / nominal radius) on a differential drive of ``track`` m."""
    def twists(speeds: np.ndarray) -> np.ndarray:
        left, right = speeds[drive.left] * scale[drive.left], \
            speeds[drive.right] * scale[drive.right]
        return np.vstack([0.5 * (left + right), np.zeros(left.size), (right - left) / track])
    return twists


def model_twists(module: ModuleType, values: dict[str, float], wheels: list[str],
                 radii: np.ndarray) -> Twists:
    """The model's own odometry at ``values`` (its misalignments too, under the contact
    model): each speed times ``radius_<wheel>`` / nominal radius, then ``fk_local``."""
    params = _params(module, values)
    scale = np.array([values.get(f"radius_{w}", r) / r for w, r in zip(wheels, radii)])
    fk = module.functions("SX")["fk_local"]

    def twists(speeds: np.ndarray) -> np.ndarray:
        n = speeds.shape[1]
        return np.array(fk.map(n, "serial")(speeds * scale[:, None],
                                            np.repeat(params[:, None], n, axis=1)))
    return twists


def return_errors(log: Log, squares: list[Square], travel: np.ndarray, twists_of: Twists,
                  values: dict[str, float]) -> np.ndarray:
    """UMBmark's epsilon (n_squares, 2) m of each square (true minus dead-reckoned end, in the
    start pose's frame): the wheels' ``travel`` (N, 2) m at the nominal radii, as speeds over
    each wheel interval, through ``twists_of``; the reference poses moved to the base frame
    and the wheel clock by ``values``' tracked body (``BODY``) and time offset."""
    t = log.wheels.time
    offset = float(values.get(TIME_OFFSET, 0.0))
    pose = _reference(log, offset)
    bx, by, yaw = (float(values.get(n, 0.0)) for n in BODY)

    def base(p: np.ndarray) -> np.ndarray:  # the body at B in the base frame: base = p B^-1
        theta = p[2] - yaw
        c, s = math.cos(theta), math.sin(theta)
        return np.array([p[0] - c * bx + s * by, p[1] - s * bx - c * by, theta])

    out = np.empty((len(squares), 2))
    for k, sq in enumerate(squares):
        inside = (t > sq.start) & (t < sq.end)
        times = np.concatenate([[sq.start], t[inside], [sq.end]])
        run = np.vstack([np.interp(times, t, travel[:, c]) for c in range(2)])
        dt = np.diff(times)
        twists = twists_of(np.diff(run, axis=1) / dt)
        first = base(_still_pose(log, pose, sq.start - sq.still_before, sq.start, offset))
        last = base(_still_pose(log, pose, sq.end, sq.end + sq.still_after, offset))
        end = integrate(twists, dt, first)[-1]
        c, s = math.cos(first[2]), math.sin(first[2])
        dx, dy = last[0] - end[0], last[1] - end[1]
        out[k] = (c * dx + s * dy, -s * dx + c * dy)
    return out


def _still_pose(log: Log, pose, a: float, b: float, offset: float) -> np.ndarray:
    """The mean reference pose over wheel times [a, b] where the robot stood still (the pose
    at a alone when no sample falls inside)."""
    inside = (log.pose.time >= a + offset) & (log.pose.time <= b + offset)
    if b > a and inside.any():
        return log.pose.pose[inside].mean(axis=0)
    return pose(a)


def _e_max(errors: np.ndarray, squares: list[Square]) -> float:
    """E_max,syst (m): the larger distance of the two directions' centres of gravity."""
    sizes = []
    for clockwise in (True, False):
        mine = [e for e, s in zip(errors, squares) if s.clockwise == clockwise]
        if mine:
            sizes.append(math.hypot(*centre_of_gravity(mine)))
    return max(sizes)


def umbmark_check(model: KinematicModel, module: ModuleType, log: Log, radii: np.ndarray,
                  values: dict[str, float]) -> UmbmarkCheck | None:
    """UMBmark on ``log`` beside the fit's ``values`` (unknown names, SI; the time offset and
    the tracked body's pose used for the reference): None unless the model is a differential
    drive and the log holds at least one square. ``radii`` (2,) m: the driven wheels' nominal
    radii (the log's travel)."""
    drive = differential_drive(model, module)
    if drive is None:
        return None
    travel = log.travel(radii)
    squares = find_squares(log, travel, drive)
    if not squares:
        return None
    wheels = [w.name for w in model.robot.driven]
    e_nominal = return_errors(log, squares, travel,
                              diff_drive_twists(drive, np.ones(2), drive.track), values)
    e_max = {"nominal": _e_max(e_nominal, squares),
             "fit": _e_max(return_errors(log, squares, travel,
                                         model_twists(module, values, wheels, radii), values),
                           squares)}
    cw = [e for e, s in zip(e_nominal, squares) if s.clockwise]
    ccw = [e for e, s in zip(e_nominal, squares) if not s.clockwise]
    if not (cw and ccw):
        return UmbmarkCheck(tuple(squares), {}, e_max, drive.track_parameter)
    side = float(np.mean([s.side for s in squares]))
    result = umbmark_correction(cw, ccw, side, drive.track)
    scale = np.ones(2)
    scale[drive.left], scale[drive.right] = result.c_left, result.c_right
    e_max["umbmark"] = _e_max(return_errors(
        log, squares, travel, diff_drive_twists(drive, scale, result.track_actual), values),
        squares)
    return UmbmarkCheck(tuple(squares), _values(drive, module, wheels, radii, scale,
                                                result.track_actual), e_max,
                        drive.track_parameter)


def _values(drive: DiffDrive, module: ModuleType, wheels: list[str], radii: np.ndarray,
            scale: np.ndarray, track: float) -> dict[str, float]:
    """A correction (radius factors (2,), track m) as unknowns: ``radius_<wheel>`` m and the
    track's parameter, or ``track`` (m) where the track is no one parameter's multiple."""
    out = {f"radius_{w}": float(s * r) for w, s, r in zip(wheels, scale, radii)}
    name = drive.track_parameter
    if name is None:
        out["track"] = track
    else:
        out[name] = float(module.DEFAULT_PARAMS[name]) * track / drive.track
    return out
