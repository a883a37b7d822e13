"""What a calibration prints and writes: the report (estimates with standard errors,
correlations, what was held and why, residuals before and after), the residual figure, and
the calibrated description (the input description with its ``[calibration]`` table).
"""

from __future__ import annotations

import math
import re
import tomllib

from symkin.calibration.fit import Calibration
from symkin.description.loader import parse_robot, preset_path
from symkin.description.schema import Robot
from symkin.errors import SymkinError

__all__ = ["format_report", "residual_figure", "calibrated_description", "description_text"]

_SHOWN = 5  # outliers named in the report, the largest first


def _value(value: float, unit: str) -> str:
    if unit == "rad":
        return f"{value:+.6f} rad ({math.degrees(value):+.4f} deg)"
    if unit == "s":
        return f"{value * 1e3:+.3f} ms"
    return f"{value:.6f} {unit}"


def _error(value: float, unit: str) -> str:
    if unit == "rad":
        return f"{value:.2g} rad ({math.degrees(value):.2g} deg)"
    if unit == "s":
        return f"{value * 1e3:.2g} ms"
    return f"{value:.2g} {unit}"


def _drift_lines(cal: Calibration) -> list[str]:
    """The drift the standard errors predict on a straight run, and what would lower it."""
    drift = cal.drift
    if drift is None:
        return []
    far = max(drift.position)
    lines = ["", "predicted drift of the calibrated odometry on a straight run (1 sigma, from "
             "the standard errors):",
             f"  heading {math.degrees(drift.heading):.3g} deg per m; position "
             + ", ".join(f"{_length(e)} after {d:g} m" for d, e in drift.position.items())]
    if cal.run is None:
        lines.append("  the whole-run fit (--fit run) uses every pose sample and the path "
                     "between them: on a long log it pins the radius ratio far closer")
    elif drift.position[far] > 0.01 * far:
        lines.append(f"  more than 1 % of {far:g} m: a log four times as long halves it (the "
                     "standard errors fall as one over the square root of the travel); "
                     "symkin calibrate --plan prints a run that excites every unknown")
    return lines


def _length(metres: float) -> str:
    return f"{metres * 1e3:.3g} mm" if metres < 1 else f"{metres:.3g} m"


def format_report(cal: Calibration) -> str:
    """The printed report (plain text, fixed-width tables)."""
    lines = [f"calibration of {cal.robot} from {cal.log}: {cal.windows} windows of "
             f"{cal.window:g} s, {cal.iterations} iterations; noise scales "
             f"{cal.sigma[0] * 1e3:.3g} mm and {math.degrees(cal.sigma[1]):.3g} deg per window"
             + (f", {cal.downweighted} windows down-weighted (Huber)" if cal.downweighted
                else "")]
    run = cal.run
    if run is not None:
        lines.append(
            f"whole-run fit: {run.samples} pose samples on {run.keyframes} keyframes, "
            f"{run.iterations} iterations; noise {run.sigma[0] * 1e3:.3g} mm and "
            f"{math.degrees(run.sigma[1]):.3g} deg per sample, wheel slip "
            f"{math.degrees(math.sqrt(run.process)):.3g} deg per sqrt(m) of travel"
            + (f", {run.downweighted} samples down-weighted (robust)" if run.downweighted
               else ""))
    if run is not None and run.outliers:
        shown = ", ".join(f"{t:.2f} s ({_length(d)}, {math.degrees(h):+.2g} deg)"
                          for t, d, h in run.outliers[:_SHOWN])
        more = f" and {len(run.outliers) - _SHOWN} more" if len(run.outliers) > _SHOWN else ""
        lines.append(f"{len(run.outliers)} pose samples off the smoothed path (tracking "
                     f"glitches?), left out: at {shown}{more}")
    lines.append("")
    # a calibrated description starts from its calibration: "before", not "nominal"
    rows = [("parameter", "before" if cal.previous else "nominal", "estimate", "std. error",
             "change")]
    for u in cal.unknowns:
        est, se = cal.estimate[u.name], cal.stderr[u.name]
        if u.kind in ("radius", "parameter") and u.unit == "m" and u.nominal:
            change = f"{(est / u.nominal - 1) * 100:+.3f} %"
        else:
            change = f"{(est - u.nominal) / se:+.1f} sigma" if se > 0 else ""
        rows.append((cal.keys.get(u.name, u.name), _value(u.nominal, u.unit),
                     _value(est, u.unit), _error(se, u.unit), change))
    lines += _table(rows)
    if len(cal.unknowns) > 1:
        lines += ["", "correlations:"]
        names = [cal.keys.get(u.name, u.name) for u in cal.unknowns]
        width = max(len(n) for n in names)
        lines.append(" " * (width + 2) + " ".join(f"{n[:8]:>8}" for n in names))
        for name, row in zip(names, cal.correlation):
            lines.append(f"  {name:<{width}}" + " ".join(f"{v:+8.3f}" for v in row))
        strong = [(names[i], names[j], cal.correlation[i, j])
                  for i in range(len(names)) for j in range(i)
                  if abs(cal.correlation[i, j]) > 0.95]
        for a, b, c in strong:
            lines.append(f"  {a} and {b} are strongly correlated ({c:+.3f}): the log "
                         "separates them only weakly")
    if cal.held:
        lines += ["", "held at their nominal values (not identifiable):"]
        lines += [f"  {h.name}: {h.reason}" for h in cal.held]
    before, after = cal.before.rms, cal.after.rms
    b_path, a_path = (r.path_error(cal.reference) for r in (cal.before, cal.after))
    span = cal.after.path_time[-1] - cal.after.path_time[0]
    lines += ["", "residuals (nominal -> calibrated):",
              f"  per window, RMS: x {before[0] * 1e3:.3g} -> {after[0] * 1e3:.3g} mm, "
              f"y {before[1] * 1e3:.3g} -> {after[1] * 1e3:.3g} mm, heading "
              f"{math.degrees(before[2]):.3g} -> {math.degrees(after[2]):.3g} deg",
              f"  dead reckoning over the whole log ({span:.4g} s): "
              f"RMS position error {b_path[0]:.4g} -> {a_path[0]:.4g} m, final "
              f"{b_path[1]:.4g} -> {a_path[1]:.4g} m"]
    lines += _drift_lines(cal)
    lines += _umbmark_lines(cal)
    return "\n".join(lines) + "\n"


def _umbmark_lines(cal: Calibration) -> list[str]:
    """UMBmark's correction from the log's squares, and E_max,syst at each set of values."""
    check = cal.umbmark
    if check is None:
        return []
    side = sum(s.side for s in check.squares) / len(check.squares)
    lines = ["", f"UMBmark (Borenstein & Feng 1996) on the log's squares: {check.clockwise} "
             f"clockwise and {check.counter_clockwise} counter-clockwise, side {side:.3g} m"]
    if check.values:
        shown = ", ".join(f"{cal.keys.get(n, n)} {v:.6f} m" for n, v in check.values.items())
        lines.append(f"  its one-shot correction: {shown}")
    else:
        lines.append("  its correction needs squares in both directions")
    e = check.e_max
    lines.append("  return error E_max,syst (the larger centre of gravity of the two "
                 f"directions): nominal {_length(e['nominal'])}"
                 + (f", UMBmark {_length(e['umbmark'])}" if check.values else "")
                 + f", this calibration {_length(e['fit'])}")
    return lines


def _table(rows: list[tuple[str, ...]]) -> list[str]:
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    return ["  " + "  ".join(f"{c:<{w}}" for c, w in zip(r, widths)).rstrip() for r in rows]


def residual_figure(cal: Calibration, fmt: str = "png") -> bytes:
    """The figure: the window residuals x, y, heading over time, nominal and calibrated, and
    the dead-reckoned paths against the reference; the file's bytes in ``fmt``."""
    from symkin.sim.figure_output import figure_fonts, new_figure, render_figure

    with figure_fonts():
        fig = new_figure(figsize=(10.0, 6.2), layout="constrained")
        grid = fig.add_gridspec(3, 2, width_ratios=(1.5, 1.0))
        times = cal.window_times
        labels = (("x residual [mm]", 1e3), ("y residual [mm]", 1e3),
                  ("heading residual [deg]", 180 / math.pi))
        for k, (label, scale) in enumerate(labels):
            ax = fig.add_subplot(grid[k, 0])
            ax.plot(times, cal.before.windows[k] * scale, ".", ms=2.5, color="C3",
                    label="nominal")
            ax.plot(times, cal.after.windows[k] * scale, ".", ms=2.5, color="C0",
                    label="calibrated")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
            if k == 0:
                ax.set_title(f"window residuals ({cal.window:g} s windows)")
                ax.legend(loc="upper right", markerscale=3)
            if k == 2:
                ax.set_xlabel("t [s]")
        ax = fig.add_subplot(grid[:, 1])
        ax.plot(cal.reference[:, 0], cal.reference[:, 1], "-", color="k", lw=1.2,
                label="reference")
        ax.plot(cal.before.path[:, 0], cal.before.path[:, 1], "--", color="C3", lw=1.0,
                label="nominal odometry")
        ax.plot(cal.after.path[:, 0], cal.after.path[:, 1], "-", color="C0", lw=1.0,
                label="calibrated odometry")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("dead reckoning over the log")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        fig.suptitle(f"{cal.robot}: calibration from {cal.log}")
        return render_figure(fig, fmt)


def description_text(robot: Robot) -> str:
    """The text of the description ``robot`` was loaded from (a preset's file, a .toml
    file, or the description imported from a URDF)."""
    if robot.imported is not None:
        return robot.imported
    if robot.source.startswith("preset "):
        return preset_path(robot.source.removeprefix("preset ")).read_text(encoding="utf-8")
    try:
        with open(robot.source, encoding="utf-8") as f:
            return f.read()
    except OSError as exc:
        raise SymkinError(f"{robot.source}: cannot read: {exc.strerror or exc}") from None


# the comment lines calibrated_description writes above its table (removed on a rewrite)
_HEADER = ("# Calibrated by symkin calibrate from",
           "# derive applies them over the nominal values above.")
_TABLE = re.compile(r"^\s*\[\[?\s*([A-Za-z0-9_.\"' -]+?)\s*\]\]?\s*(#.*)?$")


def _without_calibration(text: str) -> str:
    """``text`` without its ``[calibration]`` table (header and keys, up to the next table)."""
    out: list[str] = []
    skipping = False
    for line in text.splitlines(keepends=True):
        match = _TABLE.match(line)
        if match:
            skipping = match.group(1).strip().strip("\"'") == "calibration"
        if not skipping:
            out.append(line)
    return "".join(out).rstrip("\n") + "\n"


_FORWARD = re.compile(r'^\s*forward\s*=.*$', re.M)


def _with_forward(text: str, robot: Robot) -> str:
    """``text`` whose ``[robot]`` table states ``robot``'s forward rule (the model the
    estimates belong to: ``calibrate --model contact`` fits the contact model)."""
    data = tomllib.loads(text)
    if data.get("robot", {}).get("forward", "least-squares") == robot.forward.value:
        return text
    line = f'forward = "{robot.forward.value}"  # the model calibrated (symkin calibrate)'
    lines = text.splitlines(keepends=True)
    in_robot = False
    for i, raw in enumerate(lines):
        match = _TABLE.match(raw)
        if match:
            if in_robot:  # [robot] without a forward key: add it at its end
                lines.insert(i, line + "\n")
                return "".join(lines)
            in_robot = match.group(1).strip() == "robot"
        elif in_robot and _FORWARD.match(raw):
            lines[i] = line + "\n"
            return "".join(lines)
    if in_robot:
        return "".join(lines).rstrip("\n") + "\n" + line + "\n"
    raise SymkinError(f"{robot.source}: no [robot] table to state forward = "
                      f"\"{robot.forward.value}\" in")


def calibrated_description(robot: Robot, cal: Calibration, log_name: str) -> str:
    """The description text with a ``[calibration]`` table of the estimates (SI units,
    plain numbers; the standard errors as comments), checked by loading it."""
    text = _with_forward(_without_calibration(description_text(robot)), robot)
    text = "".join(line for line in text.splitlines(keepends=True)
                   if not line.startswith(_HEADER)).rstrip("\n") + "\n"
    lines = ["", f"{_HEADER[0]} {log_name}: estimates with their standard errors;",
             _HEADER[1], "[calibration]", f"source = {_toml_string(log_name)}"]
    for u in cal.unknowns:
        if u.kind == "time_offset":
            lines.append(f"# time offset of the pose stream: {cal.estimate[u.name]:.6g} s "
                         f"+- {cal.stderr[u.name]:.2g} s (not a model parameter)")
            continue
        if u.kind == "extrinsic":
            lines.append(f"# {u.name} of the tracked body: {cal.estimate[u.name]:.6g} "
                         f"{u.unit} +- {cal.stderr[u.name]:.2g} {u.unit} (the log's, not a "
                         "model parameter)")
            continue
        key = cal.keys[u.name]
        lines.append(f"{key} = {cal.estimate[u.name]!r}  # +- {cal.stderr[u.name]:.3g} "
                     f"{u.unit} ({'before' if key in cal.previous else 'nominal'} "
                     f"{u.nominal:.6g})")
    estimated = set(cal.values())
    for key, value in cal.previous.items():
        if key not in estimated:
            lines.append(f"{key} = {float(value)!r}  # kept from the earlier calibration "
                         f"({robot.calibrated_from})")
    for h in cal.held:
        lines.append(f"# {h.name} not identifiable, left nominal: {h.reason}")
    out = text + "\n".join(lines) + "\n"
    try:
        parse_robot(tomllib.loads(out), robot.source)
    except tomllib.TOMLDecodeError as exc:  # a description the table cannot be appended to
        raise SymkinError(f"{robot.source}: cannot add a [calibration] table: {exc}") from None
    return out


def _toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
