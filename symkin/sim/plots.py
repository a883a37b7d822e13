"""Figures of the study with matplotlib: paths in the plane, equal axes, units, legends, start
and end markers, and the robot's footprint at a few poses.

Figures are rendered in memory and returned as bytes, in the format a file name's suffix names
(PNG, PDF or SVG; ``figure_format``), for the caller to write with the rest of its outputs as
one set. The bytes carry no date and no random identifiers: the same figure gives the same
bytes on every run (with the same matplotlib and fonts).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from symkin import __version__
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError

__all__ = ["FORMATS", "figure_format", "footprint", "plot_paths", "plot_panels",
           "plot_errors"]

FORMATS = ("png", "pdf", "svg")
_CREATOR = f"symkin {__version__}"
_METADATA = {  # fixed creator, no creation date
    "png": {"Software": _CREATOR},
    "pdf": {"Creator": _CREATOR, "Producer": _CREATOR, "CreationDate": None},
    "svg": {"Creator": _CREATOR, "Date": None},
}


def figure_format(path: str | Path, option: str = "--plot") -> str:
    """The figure format ("png", "pdf" or "svg") that the suffix of ``path`` names; any other
    suffix is refused (SymkinError naming ``option`` and the path)."""
    suffix = Path(path).suffix
    if suffix.lower().lstrip(".") not in FORMATS:
        raise SymkinError(f"{option} {path}: unsupported figure format {suffix!r} (use .png, "
                          ".pdf or .svg)")
    return suffix.lower().lstrip(".")


def footprint(model: KinematicModel, params: dict | None = None) -> np.ndarray:
    """Corners (4, 2) of the rectangle around the wheel contact points, body frame, m."""
    values = {p.symbol: float((params or {}).get(p.name, p.value)) for p in model.robot.parameters}
    points = np.array([[float(w.x.xreplace(values)), float(w.y.xreplace(values))]
                       for w in model.robot.wheels])
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.05 + 0.1 * max(hi - lo)  # a body around the wheels
    lo, hi = lo - pad, hi + pad
    return np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])


def _draw_footprint(ax, corners: np.ndarray, pose: np.ndarray, color: str) -> None:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    world = corners @ np.array([[c, s], [-s, c]]) + pose[:2]
    ax.fill(world[:, 0], world[:, 1], facecolor="none", edgecolor=color, linewidth=0.8,
            alpha=0.7)
    nose = pose[:2] + 0.6 * (corners[1, 0] - corners[0, 0]) / 2 * np.array([c, s])
    ax.plot([pose[0], nose[0]], [pose[1], nose[1]], color=color, linewidth=0.8)


def _new_figure(**kwargs):
    """A matplotlib Figure outside pyplot (no global state, nothing to close)."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def _render(fig, fmt: str) -> bytes:
    """The figure's file contents in ``fmt`` (see FORMATS), reproducible byte for byte."""
    import matplotlib

    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {FORMATS}, got {fmt!r}")
    buffer = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "symkin"}):  # fixed ids in SVG
        fig.savefig(buffer, format=fmt, metadata=_METADATA[fmt])
    return buffer.getvalue()


def _draw(ax, curves: list[tuple[str, np.ndarray]], corners: np.ndarray | None,
          footprints: int) -> None:
    drawn = False
    for index, (label, poses) in enumerate(curves):
        style = {"linestyle": "--", "color": "black", "linewidth": 1.2} if "ideal" in label \
            else {"linewidth": 1.6, "color": f"C{index}"}
        ax.plot(poses[:, 0], poses[:, 1], label=label, **style)
        if corners is not None and not drawn and "ideal" not in label:
            for k in np.linspace(0, len(poses) - 1, footprints).astype(int):
                _draw_footprint(ax, corners, poses[k], style["color"])
            drawn = True
    first = curves[0][1]
    ax.plot(first[0, 0], first[0, 1], "o", color="green", label="start")
    ends = np.array([c[1][-1] for c in curves])
    ax.plot(ends[:, 0], ends[:, 1], "s", color="red", markersize=4, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=7)


def plot_panels(title: str,
                panels: list[tuple[str, list[tuple[str, np.ndarray]], np.ndarray | None]],
                footprints: int = 4, fmt: str = "png") -> bytes:
    """A figure (bytes in ``fmt``) with one panel per (subtitle, curves, footprint corners);
    curves are labelled pose sequences (K, 3) in m, m, rad; a label containing 'ideal' is
    drawn as the dashed reference."""
    n = len(panels)
    cols = 1 if n == 1 else 2
    rows = (n + cols - 1) // cols
    fig = _new_figure(figsize=(5.5 * cols, 4.6 * rows), dpi=110, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, (subtitle, curves, corners) in zip(axes.flat, panels):
        _draw(ax, curves, corners, footprints)
        ax.set_title(subtitle, fontsize=10)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(title)
    return _render(fig, fmt)


def plot_paths(title: str, curves: list[tuple[str, np.ndarray]],
               corners: np.ndarray | None = None, footprints: int = 4, fmt: str = "png"
               ) -> bytes:
    """One panel of labelled pose sequences (K, 3), as bytes in ``fmt``."""
    return plot_panels(title, [("", curves, corners)], footprints, fmt)


def plot_errors(title: str, series: list[tuple[str, np.ndarray, np.ndarray]],
                first_color: int = 1, fmt: str = "png") -> bytes:
    """Position error [m] over time [s] of labelled runs (label, times (K,), errors (K,)), as
    bytes in ``fmt``; colours C<first_color>, ... match the runs' paths in a plot whose first
    curve is the ideal."""
    fig = _new_figure(figsize=(6.0, 3.2), dpi=110)
    ax = fig.subplots()
    for index, (label, times, errors) in enumerate(series):
        ax.plot(times, errors, label=label, color=f"C{index + first_color}", linewidth=1.4,
                linestyle=(0, (4, 2)) if index == 0 else "-")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [m]")
    ax.set_title(title)
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    return _render(fig, fmt)
