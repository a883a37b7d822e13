"""A differential-drive simulator written apart from symkin (no symkin import): the reference
the calibration tests judge against.

Its own model (the unicycle of two wheels of radii r_left, r_right on a track b: v = (r_r
w_r + r_l w_l) / 2, omega = (r_r w_r - r_l w_l) / b), its own integration (Simpson's
rule at 1 kHz), its own plans (UMBmark squares, a validation drive of figure-eights) and its own
sensors: quantised incremental encoders (counts per revolution, optional counter width), a
motion-capture pose at its own rate with Gaussian noise, a delay behind the wheel clock, a
tracked body mounted off the base frame, dropped samples. It writes the CSV logs symkin
reads (one ``t`` column, or one time column per stream).

A TurtleBot3 Burger is the default: 33 mm wheels, 160 mm track, 0.22 m/s top speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

RATE = 1000.0  # Hz, the integration rate


@dataclass(frozen=True)
class Truth:
    """The robot as it is: wheel radii (m), track (m), and the motion-capture body's pose in
    the base frame (x, y m, yaw rad)."""

    r_left: float = 0.0335
    r_right: float = 0.0330
    track: float = 0.160
    body: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Sensors:
    """Encoders sampled at ``wheel_rate`` Hz with ``counts`` per revolution (``bits``: the
    counter wraps at 2^bits, None: never); poses at ``pose_rate`` Hz with noise (m, rad),
    recorded ``delay`` s late; a fraction ``dropped`` of the pose samples lost."""

    counts: int = 4096
    bits: int | None = None
    wheel_rate: float = 100.0
    pose_rate: float = 100.0
    position_noise: float = 0.002
    heading_noise: float = math.radians(0.5)
    delay: float = 0.020
    dropped: float = 0.01


@dataclass
class Plan:
    """Wheel angular-speed commands (rad/s) as a piecewise-constant-acceleration profile:
    segments of (duration s, v m/s, omega rad/s) at the nominal geometry, ramped at
    ``accel`` m/s^2 and ``alpha`` rad/s^2."""

    segments: list[tuple[float, float, float]] = field(default_factory=list)
    r_nominal: float = 0.033
    track_nominal: float = 0.160

    def duration(self) -> float:
        return sum(s[0] for s in self.segments)

    def body_command(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(v, omega) commanded at times t, with ramps of 0.3 s at each segment's ends."""
        v = np.zeros_like(t)
        w = np.zeros_like(t)
        start = 0.0
        for duration, speed, turn in self.segments:
            inside = (t >= start) & (t < start + duration)
            tau = t[inside] - start
            ramp = np.clip(np.minimum(tau, duration - tau) / 0.3, 0.0, 1.0)
            v[inside] = speed * ramp
            w[inside] = turn * ramp
            start += duration
        return v, w

    def wheel_rates(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Commanded wheel rates (rad/s) that give (v, omega) at the nominal geometry."""
        v, w = self.body_command(t)
        half = 0.5 * self.track_nominal
        return (v - half * w) / self.r_nominal, (v + half * w) / self.r_nominal


def umbmark_plan(squares: int, side: float = 4.0, speed: float = 0.22, turn_rate: float = 0.8,
                 rest: float = 2.0, **nominal: float) -> Plan:
    """``squares`` squares of ``side`` m, alternating clockwise and counter-clockwise (the
    UMBmark test, Borenstein & Feng 1996), each leg and turn followed by a rest."""
    segments: list[tuple[float, float, float]] = []
    leg = side / speed + 0.3  # the ramps lose 0.3 s of full speed
    turn = (math.pi / 2) / turn_rate + 0.3
    for k in range(squares):
        sign = -1.0 if k % 2 == 0 else 1.0
        for _ in range(4):
            segments += [(leg, speed, 0.0), (rest, 0.0, 0.0),
                         (turn, 0.0, sign * turn_rate), (rest, 0.0, 0.0)]
    return Plan(segments, **nominal)


def drive_plan(length: float = 37.0, speed: float = 0.22, seed: int | None = 7,
               **nominal: float) -> Plan:
    """A validation drive of about ``length`` m: straight runs and arcs both ways, of
    random lengths and curvatures (up to 2 1/m); ``seed`` None: one straight line, where
    a heading error grows the position error fastest."""
    if seed is None:
        return Plan([(length / speed + 0.3, speed, 0.0)], **nominal)
    rng = np.random.default_rng(seed)
    segments: list[tuple[float, float, float]] = []
    travelled = 0.0
    while travelled < length:
        duration = float(rng.uniform(4.0, 12.0))
        curvature = float(rng.choice([0.0, rng.uniform(-2.0, 2.0)]))
        segments.append((duration, speed, speed * curvature))
        travelled += speed * (duration - 0.3)
    return Plan(segments, **nominal)


@dataclass(frozen=True)
class Run:
    """What happened: the true base pose at 1 kHz, the wheel angles at 1 kHz (rad)."""

    time: np.ndarray
    pose: np.ndarray  # (n, 3)
    angles: np.ndarray  # (n, 2) left, right

    def travel(self) -> float:
        d = np.diff(self.pose[:, :2], axis=0)
        return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def simulate(plan: Plan, truth: Truth = Truth(), start=(0.0, 0.0, 0.0), slip: float = 0.0,
             seed: int = 0) -> Run:
    """The wheels turn as commanded; with ``slip``, each wheel's rolling (the rate that moves
    the base, not the one its encoder counts) has white noise of up to ``slip`` rad/s per
    sqrt(Hz) (at the top rate, in proportion to the wheel's rate below it: no slip at rest);
    the base moves as the true geometry says. The
    wheel rates are linear between the 1 kHz samples, so the heading is integrated exactly
    (Simpson's rule on a linear rate) and the position by Simpson's rule over each step."""
    rng = np.random.default_rng(seed)
    n = int(round(plan.duration() * RATE)) + 1
    h = 1.0 / RATE
    t = np.arange(n) * h
    wl, wr = plan.wheel_rates(t)
    rl, rr = wl, wr  # the rolling rates
    if slip:
        # a wheel slips as it rolls: the noise scales with its rate against the top rate
        top = max(float(np.max(np.abs(np.concatenate([wl, wr])))), 1e-9)
        noise = rng.normal(0.0, slip / math.sqrt(h), (n, 2))
        rl, rr = wl + noise[:, 0] * np.abs(wl) / top, wr + noise[:, 1] * np.abs(wr) / top
    v = 0.5 * (truth.r_right * rr + truth.r_left * rl)
    w = (truth.r_right * rr - truth.r_left * rl) / truth.track
    v_mid, w_mid = 0.5 * (v[1:] + v[:-1]), 0.5 * (w[1:] + w[:-1])
    heading = start[2] + np.concatenate([[0.0], np.cumsum(h / 6 * (w[:-1] + 4 * w_mid + w[1:]))])
    heading_mid = heading[:-1] + h / 8 * (3 * w[:-1] + w[1:])
    pose = np.empty((n, 3))
    pose[:, 2] = heading
    for k, f in ((0, np.cos), (1, np.sin)):
        rate = h / 6 * (v[:-1] * f(heading[:-1]) + 4 * v_mid * f(heading_mid)
                        + v[1:] * f(heading[1:]))
        pose[:, k] = start[k] + np.concatenate([[0.0], np.cumsum(rate)])
    angles = np.vstack([np.zeros(2), np.cumsum(0.5 * h * np.column_stack(
        [wl[1:] + wl[:-1], wr[1:] + wr[:-1]]), axis=0)])
    return Run(t, pose, angles)


def _sample(run: Run, rate: float) -> np.ndarray:
    step = int(round(RATE / rate))
    return np.arange(0, run.time.size, step)


def body_pose(pose: np.ndarray, body: tuple[float, float, float]) -> np.ndarray:
    """The tracked body's world pose: the base pose composed with the body's mounting."""
    bx, by, byaw = body
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    return np.column_stack([pose[:, 0] + c * bx - s * by, pose[:, 1] + s * bx + c * by,
                            pose[:, 2] + byaw])


def log_rows(run: Run, truth: Truth = Truth(), sensors: Sensors = Sensors(), seed: int = 1,
             ticks: bool = True) -> dict[str, np.ndarray]:
    """The sensor streams: ``wheel_t``, ``left``/``right`` (counts, or rad), ``pose_t``,
    ``x``/``y``/``theta`` (the body's pose at pose_t - delay, with noise; theta wrapped to
    (-pi, pi])."""
    rng = np.random.default_rng(seed)
    wi = _sample(run, sensors.wheel_rate)
    counts = np.floor(run.angles[wi] / (2 * math.pi) * sensors.counts)
    if sensors.bits is not None:
        counts = np.mod(counts, 2 ** sensors.bits)
    wheels = counts if ticks else counts * (2 * math.pi / sensors.counts)
    pi = _sample(run, sensors.pose_rate)
    delay = int(round(sensors.delay * RATE))
    pi = pi[pi >= delay]
    keep = rng.random(pi.size) >= sensors.dropped
    keep[0] = keep[-1] = True
    pi = pi[keep]
    seen = body_pose(run.pose[pi - delay], truth.body)
    noise = rng.normal(0.0, 1.0, (pi.size, 3)) * np.array(
        [sensors.position_noise, sensors.position_noise, sensors.heading_noise])
    seen = seen + noise
    seen[:, 2] = np.angle(np.exp(1j * seen[:, 2]))
    return {"wheel_t": run.time[wi], "left": wheels[:, 0], "right": wheels[:, 1],
            "pose_t": run.time[pi], "x": seen[:, 0], "y": seen[:, 1], "theta": seen[:, 2]}


def write_csv(path, rows: dict[str, np.ndarray], ticks: bool = True) -> None:
    """One ``t`` column: the rows at the times both streams have a sample (the pose stream's
    times, each with the latest wheel sample at or before it)."""
    wheel_t, pose_t = rows["wheel_t"], rows["pose_t"]
    k = np.searchsorted(wheel_t, pose_t + 1e-9) - 1
    ok = k >= 0
    prefix = "ticks" if ticks else "phi"
    with open(path, "w") as f:
        f.write(f"t,{prefix}_left,{prefix}_right,x,y,theta\n")
        for t, i, x, y, th in zip(pose_t[ok], k[ok], rows["x"][ok], rows["y"][ok],
                                  rows["theta"][ok]):
            left, right = rows["left"][i], rows["right"][i]
            if ticks:
                f.write(f"{t:.4f},{int(left)},{int(right)},{x:.6f},{y:.6f},{th:.6f}\n")
            else:
                f.write(f"{t:.4f},{left:.9f},{right:.9f},{x:.6f},{y:.6f},{th:.6f}\n")


def dead_reckoning(time: np.ndarray, left: np.ndarray, right: np.ndarray, r_left: float,
                   r_right: float, track: float, start) -> np.ndarray:
    """The odometry a robot computes from its wheel angles (rad) with the given geometry:
    midpoint-heading integration per sample, (n, 3)."""
    dl, dr = np.diff(left) * r_left, np.diff(right) * r_right
    ds, dth = 0.5 * (dl + dr), (dr - dl) / track
    heading = start[2] + np.concatenate([[0.0], np.cumsum(dth)])
    mid = heading[:-1] + 0.5 * dth
    x = start[0] + np.concatenate([[0.0], np.cumsum(ds * np.cos(mid))])
    y = start[1] + np.concatenate([[0.0], np.cumsum(ds * np.sin(mid))])
    return np.column_stack([x, y, heading])


def validation_drift(truth: Truth, r_left: float, r_right: float, track: float,
                     length: float = 37.0, seed: int | None = 7) -> float:
    """The final position error (m) of the odometry with the given geometry over a fresh
    validation drive of about ``length`` m, from exact (noise-free, 1 kHz) wheel angles."""
    run = simulate(drive_plan(length, seed=seed), truth)
    odometry = dead_reckoning(run.time, run.angles[:, 0], run.angles[:, 1], r_left, r_right,
                              track, run.pose[0])
    return float(np.hypot(*(odometry[-1, :2] - run.pose[-1, :2])))


def write_csv_streams(path, rows: dict[str, np.ndarray]) -> None:
    """Each stream on its own clock: ``t_wheels,ticks_left,ticks_right,t_pose,x,y,theta``,
    the rows of the two streams merged in time order, each row's cells of the other stream
    empty (one row for both where their times coincide)."""
    events: dict[float, list[str]] = {}
    for k, t in enumerate(rows["wheel_t"]):
        events.setdefault(round(float(t), 6), ["", "", "", "", "", "", ""])[:3] = [
            f"{t:.4f}", str(int(rows["left"][k])), str(int(rows["right"][k]))]
    for k, t in enumerate(rows["pose_t"]):
        events.setdefault(round(float(t), 6), ["", "", "", "", "", "", ""])[3:] = [
            f"{t:.4f}", f"{rows['x'][k]:.6f}", f"{rows['y'][k]:.6f}", f"{rows['theta'][k]:.6f}"]
    with open(path, "w") as f:
        f.write("t_wheels,ticks_left,ticks_right,t_pose,x,y,theta\n")
        for t in sorted(events):
            f.write(",".join(events[t]) + "\n")
