"""Read a calibration log from a CSV file (``read_csv_log``).

The file starts with a header row; one data row per sample, all streams on the one ``t``
column (s), or each stream on its own clock. Columns, by header name (extra columns are
ignored, order is free):

* ``t``: time, s, strictly increasing; or, instead, ``t_wheels``, ``t_pose`` and (for the
  steering inputs, when they are not logged with the wheels) ``t_steering``: each stream's
  time, s, strictly increasing over the rows that have one. A row is a sample of the streams
  whose time cell it fills; its cells of the other streams stay empty (a motion-capture
  system and the wheel encoders sampled on their own clocks, their rows interleaved);
* per driven wheel, one of three forms, the same for every wheel: the model's speed input
  (``v_<wheel>``, tangential speed in m/s; ``phidot_<wheel>`` in rad/s for a model derived
  with angular wheel speeds, converted to m/s with the wheel's nominal radius), ``phi_<wheel>``
  (wheel angle, rad) or ``ticks_<wheel>`` (cumulative signed encoder counts, angle =
  2 pi ticks / counts_per_rev; only with ``counts_per_rev``). When a file has several complete
  forms, angles are preferred (``phi_``, then ``ticks_``, then speeds): they need no
  integration;
* the steering inputs by name (``steer``, ``steer_front_left``, ...; rad, counter-clockwise),
  when the robot has steering inputs;
* ``x``, ``y`` (m) and ``theta`` (rad) of the reference pose in the world frame; theta is
  unwrapped (``np.unwrap``), so it may be given wrapped to (-pi, pi].

Cells are plain decimal numbers (``1``, ``-0.25``, ``3.5e-3``); anything else (text, an empty
cell, ``nan``, ``inf``) is refused with the file's line number and the column.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from collections.abc import Iterable, Sequence
from operator import itemgetter

import numpy as np

from symkin.calibration.encoders import check_wheel_angles, unwrap_counts
from symkin.calibration.log import (
    MIN_SAMPLES,
    Log,
    PoseStream,
    SteeringStream,
    WheelStream,
    first_not_increasing,
)
from symkin.calibration.unknowns import nominal_radii
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError

__all__ = ["read_csv_log", "MAX_BYTES", "STREAM_CLOCKS"]

# a log may give each stream its own clock (the streams' rows interleaved, each row's cells
# of the other streams empty): the time columns by stream
STREAM_CLOCKS = {"wheels": "t_wheels", "pose": "t_pose", "steering": "t_steering"}

MAX_BYTES = 512 * 1024 * 1024  # a larger log is refused (read whole into memory)

_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*", re.ASCII)
# a column whose joined cells hold only these characters can only hold plain numbers (or
# malformed ones, which float() refuses): then float() runs over it without a regex per cell
_PLAIN = re.compile(r"[0-9eE+\-.\s]*", re.ASCII)
# a file whose data lines hold only these characters has only plain numbers (or malformed ones)
_PLAIN_TEXT = re.compile(r"[0-9eE+\-.,\s]*", re.ASCII)
# line boundaries of str.splitlines that are not csv's: a file with one is read line by line
_EXOTIC_BREAKS = "\v\f\x1c\x1d\x1e\x85\u2028\u2029"
_NOT_FINITE = {"nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity",
               "-infinity"}


def read_csv_log(path: str, model: KinematicModel, counts_per_rev: float | None = None,
                 counter_bits: int | None = None) -> Log:
    """The validated ``Log`` of the CSV file ``path`` for ``model``'s robot (see the module
    docstring for the columns). ``counts_per_rev``: encoder counts per wheel revolution, needed
    for ``ticks_<wheel>`` columns; ``counter_bits``: their counter's width, to unwrap it
    (``encoders``). Every stream shares the ``t`` column: wheels (N, n_driven)
    rad or m/s, steering (N, n_steer) rad, poses (N, 3) m, m, rad.

    Raises ``SymkinError`` with one line naming the file, the line and the column."""
    path = os.fspath(path)
    if counts_per_rev is not None and not (math.isfinite(counts_per_rev)
                                           and counts_per_rev > 0):
        raise SymkinError(f"{path}: counts per revolution {counts_per_rev!r}: expected a "
                          "positive number")
    header, lines, rows, plain = _read_table(path)
    index = _index(path, header)

    def need(name: str, what: str) -> int:
        if name not in index:
            raise SymkinError(f"{path}: no column {name} ({what}) (header: {_show(header)})")
        return index[name]

    clocks = [c for c in STREAM_CLOCKS.values() if c in index]
    if clocks and "t" in index:
        raise SymkinError(f"{path}: columns t and {clocks[0]}: give one time column t for "
                          f"every stream, or one per stream ({', '.join(STREAM_CLOCKS.values())})")
    streams = {}
    for stream, clock in STREAM_CLOCKS.items():
        if stream == "steering" and not model.steers:
            continue
        if not clocks:  # one clock for every stream
            clock = "t"
        elif stream == "steering" and clock not in index:  # logged with the wheels
            clock = STREAM_CLOCKS["wheels"]
        what = "time, s" if clock == "t" else f"the {stream} stream's time, s"
        streams[stream] = _stream(path, rows, plain, lines, need(clock, what), clock,
                                  bool(clocks))

    kind, names, scale = _wheel_columns(path, model, header, index, counts_per_rev)
    wheel_rows, wheel_lines, time = streams["wheels"]
    wheels = np.column_stack([_column(path, wheel_rows, plain, wheel_lines, index[n], n)
                              for n in names])
    ticks = names[0].startswith("ticks_")
    if counter_bits is not None:
        if not ticks:
            raise SymkinError(f"{path}: --counter-bits applies to encoder counts (ticks_<wheel> "
                              f"columns), and the wheels are given as {', '.join(names)}")
        wheels = unwrap_counts(wheels, counter_bits)
    if scale is not None:
        wheels = wheels * scale
    if kind == "angle":
        check_wheel_angles(path, time, wheels, names, counts_per_rev if ticks else None)
    steering = None
    if model.steers:
        steer_names = tuple(str(s) for s in model.steers)
        steer_rows, steer_lines, steer_time = streams["steering"]
        cols = [_column(path, steer_rows, plain, steer_lines, need(n, "steering input, rad"), n)
                for n in steer_names]
        steering = SteeringStream(steer_time, np.column_stack(cols), steer_names)
    pose_rows, pose_lines, pose_time = streams["pose"]
    pose = np.column_stack([
        _column(path, pose_rows, plain, pose_lines, need("x", "reference x, m"), "x"),
        _column(path, pose_rows, plain, pose_lines, need("y", "reference y, m"), "y"),
        np.unwrap(_column(path, pose_rows, plain, pose_lines,
                          need("theta", "reference heading, rad"), "theta")),
    ])
    return Log(path, WheelStream(time, wheels, kind, names), PoseStream(pose_time, pose),
               steering)


def _stream(path: str, rows: list[list[str]], plain: bool, lines: Sequence[int], j: int,
            clock: str, own: bool) -> tuple[list[list[str]], Sequence[int], np.ndarray]:
    """A stream's rows, their line numbers and its times (strictly increasing) from its
    time column ``j``; ``own``: the stream has a clock of its own, so that only the rows
    with a time in that column are its samples (the others leave its cells empty)."""
    if own:
        keep = [k for k, r in enumerate(rows) if r[j].strip()]
        if len(keep) < MIN_SAMPLES:
            raise SymkinError(f"{path}: column {clock}: {len(keep)} samples, at least "
                              f"{MIN_SAMPLES} are needed")
        rows, lines = [rows[k] for k in keep], [lines[k] for k in keep]
        plain = False  # the empty cells of the other streams are no plain numbers
    time = _column(path, rows, plain, lines, j, clock)
    k = first_not_increasing(time)
    if k is not None:
        raise SymkinError(f"{path}: line {lines[k + 1]}: {clock} {float(time[k + 1])!r} s "
                          f"does not increase (previous line {float(time[k])!r} s): times "
                          "must be strictly increasing")
    return rows, lines, time


def _read_table(path: str) -> tuple[list[str], Sequence[int], list[list[str]], bool]:
    """The header (stripped names), each data row's 1-based line number, the data rows
    (each as long as the header) and whether every line after the first holds only number
    characters, commas and white space."""
    try:
        size = os.stat(path).st_size
        if os.path.isdir(path):
            raise SymkinError(f"{path}: is a folder, not a CSV file")
        if size > MAX_BYTES:
            raise SymkinError(f"{path}: {size / 2**20:.0f} MB, larger than the "
                              f"{MAX_BYTES // 2**20} MB a log may have (split or resample it)")
        with open(path, encoding="utf-8-sig", newline="") as f:
            text = f.read()
    except FileNotFoundError:
        raise SymkinError(f"{path}: no such file") from None
    except UnicodeDecodeError as err:
        raise SymkinError(f"{path}: not UTF-8 text (byte {err.start}): not a CSV file") from None
    except OSError as err:
        raise SymkinError(f"{path}: cannot be read ({err.strerror})") from None
    if "\0" in text:
        raise SymkinError(f"{path}: holds NUL bytes: not a CSV file")
    reader = csv.reader(_lines(text))
    try:
        rows = list(reader)
    except csv.Error as err:
        raise SymkinError(f"{path}: line {reader.line_num}: {err}") from None
    lengths = set(map(len, rows))
    if len(lengths) == 1 and '"' not in text and 0 not in lengths and len(rows) > 1:
        # the common case: one row per line, no blank lines: the line numbers follow
        header, data = rows[0], rows[1:]
        lines: Sequence[int] = range(2, len(rows) + 1)
    else:
        header, data, lines = _with_lines(text)
    if header is None:
        raise SymkinError(f"{path}: empty file: expected a header row (t, the wheel columns, "
                          "x, y, theta) and data rows")
    header = [name.strip() for name in header]
    if not data:
        raise SymkinError(f"{path}: no data rows after the header")
    if len(data) < MIN_SAMPLES:
        raise SymkinError(f"{path}: {len(data)} data rows, at least {MIN_SAMPLES} are needed")
    width = len(header)
    if len(set(map(len, data))) != 1 or len(data[0]) != width:
        k = next(k for k, r in enumerate(data) if len(r) != width)
        raise SymkinError(f"{path}: line {lines[k]}: {len(data[k])} cells, the header has "
                          f"{width} columns")
    first = text.find("\n")
    plain = first >= 0 and _PLAIN_TEXT.fullmatch(text, first) is not None
    return header, lines, data, plain


def _lines(text: str) -> Iterable[str]:
    """The text's lines for csv.reader (a list of lines reads faster than a StringIO)."""
    if any(c in text for c in _EXOTIC_BREAKS):
        return io.StringIO(text, newline="")
    return text.splitlines(keepends=True)


def _with_lines(text: str) -> tuple[list[str] | None, list[list[str]], list[int]]:
    """The header, the data rows and their line numbers, blank lines skipped (the slow path:
    quoted cells may span lines)."""
    reader = csv.reader(_lines(text))
    header: list[str] | None = None
    data: list[list[str]] = []
    lines: list[int] = []
    for row in reader:
        if not row or (len(row) == 1 and not row[0].strip()):
            continue  # a blank line
        if header is None:
            header = row
        else:
            data.append(row)
            lines.append(reader.line_num)
    return header, data, lines


def _index(path: str, header: list[str]) -> dict[str, int]:
    index: dict[str, int] = {}
    for j, name in enumerate(header):
        if name in index:
            raise SymkinError(f"{path}: column {name} appears twice in the header "
                              f"(columns {index[name] + 1} and {j + 1})")
        index[name] = j
    return index


def _show(header: list[str]) -> str:
    shown = ", ".join(h or '""' for h in header[:12])
    return shown + (f", ... ({len(header)} columns)" if len(header) > 12 else "")


def _wheel_columns(path: str, model: KinematicModel, header: list[str], index: dict[str, int],
                   counts_per_rev: float | None
                   ) -> tuple[str, tuple[str, ...], np.ndarray | float | None]:
    """The wheel form the file uses: kind ("angle" | "speed"), the columns (robot.driven
    order) and the factor to rad or m/s (None: as read)."""
    driven = model.robot.driven
    forms = {
        "phi": tuple(f"phi_{w.name}" for w in driven),
        "ticks": tuple(f"ticks_{w.name}" for w in driven),
        "speed": tuple(str(s) for s in model.speeds),
    }
    complete = [f for f, names in forms.items() if all(n in index for n in names)]
    if "ticks" in complete and counts_per_rev is None and len(complete) == 1:
        raise SymkinError(f"{path}: the wheels are given as {', '.join(forms['ticks'])} "
                          "(encoder counts): give the counts per revolution to convert them")
    if counts_per_rev is None and "ticks" in complete:
        complete.remove("ticks")
    if complete:
        form = complete[0]
        names = forms[form]
        if form == "phi":
            return "angle", names, None
        if form == "ticks":
            return "angle", names, 2 * math.pi / counts_per_rev
        scale = None if model.wheel_speed == "tangential" else np.array(
            nominal_radii(model.robot))
        return "speed", names, scale
    given = {w.name: [forms[f][i] for f in forms if forms[f][i] in index]
             for i, w in enumerate(driven)}
    missing = [w for w in driven if not given[w.name]]
    if missing:
        w = missing[0]
        i = driven.index(w)
        expected = f"{forms['speed'][i]}, {forms['phi'][i]} or {forms['ticks'][i]}"
        more = (f" (and no column for wheels {', '.join(m.name for m in missing[1:])})"
                if len(missing) > 1 else "")
        raise SymkinError(f"{path}: no column for wheel {w.name}: expected {expected}{more} "
                          f"(header: {_show(header)})")
    shown = ", ".join(f"{name} has {' and '.join(cols)}" for name, cols in given.items())
    raise SymkinError(f"{path}: the wheels mix forms ({shown}): give every wheel the same "
                      "form (all v_, all phi_ or all ticks_)")


def _column(path: str, rows: list[list[str]], plain: bool, lines: Sequence[int], j: int,
            name: str) -> np.ndarray:
    """(N,) floats of column ``j``; a cell that is not a plain finite number is refused with
    its line. ``plain``: every data cell of the file is known to hold only number characters."""
    column = list(map(itemgetter(j), rows))
    if plain or _PLAIN.fullmatch("\n".join(column)):
        try:
            values = np.fromiter(map(float, column), dtype=float, count=len(column))
        except ValueError:
            values = None
        if values is not None:
            bad = ~np.isfinite(values)
            if not bad.any():
                return values
            k = int(np.argmax(bad))
            raise SymkinError(f"{path}: line {lines[k]}: column {name}: {column[k].strip()!r} "
                              "is out of range (not a finite number)")
    for k, cell in enumerate(column):
        if not _NUMBER.fullmatch(cell):
            text = cell.strip()
            if not text:
                problem = "is empty, expected a number"
            elif text.lower() in _NOT_FINITE:
                problem = f"{text!r} is not a finite number"
            else:
                problem = f"{text[:40]!r} is not a number"
            raise SymkinError(f"{path}: line {lines[k]}: column {name}: {problem}")
    raise AssertionError("unreachable: a column that float() refused has a bad cell")
