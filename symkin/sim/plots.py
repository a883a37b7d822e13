"""Figures of the study with matplotlib: paths in the plane (equal axes, units, legends, start
and end markers, arrows along the direction of travel, the robot with its wheels at a few
poses), the position error against the ideal path over time, the heading over time where the
path cannot show the motion (a rotation in place), and robot layouts.

Every plotting function takes a list of labelled curves (``Curve``: label, poses, times), any
number of them: the curve labelled ``REFERENCE`` ("ideal") is the path the others are measured
against and is drawn dashed on top of them; the others get distinct colours, widths, dash
patterns and markers, so that curves lying on one another stay visible. The robots drawn
along them are ``symkin.sim.footprints``'s.

Figures are rendered in memory and returned as bytes, in the format a file name's suffix names
(PNG, PDF or SVG; ``figure_format``), for the caller to write with the rest of its outputs as
one set. The bytes carry no date and no random identifiers: the same figure gives the same
bytes on every run (with the same matplotlib and fonts). In SVG, the axes and the wheels carry
ids (``path-<panel>``, ``error-<panel>``, ``heading-<panel>``, ``layout-<panel>``,
``wheel-<robot>-<wheel>``) for tests and post-processing.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from symkin.sim.figure_output import (
    DPI,
    FORMATS,
    figure_fonts,
    figure_format,
    new_figure,
    render_figure,
)
from symkin.sim.footprints import (
    WHEEL_WIDTH,
    Footprint,
    WheelShape,
    draw_layout,
    draw_robot,
    footprint,
    plot_layouts,
)
from symkin.sim.study import position_errors

__all__ = ["FORMATS", "REFERENCE", "WHEEL_WIDTH", "STILL", "Curve", "Panel", "WheelShape",
           "Footprint", "figure_format", "footprint", "turns_in_place", "curve_errors",
           "plot_paths", "plot_panels", "plot_layouts", "new_figure", "figure_fonts",
           "render_figure"]

REFERENCE = "ideal"  # the label of the reference curve
STILL = 1e-3  # m: a path shorter than this does not show the motion (a heading panel does)
# the curves that are not the reference, in order: first a wide translucent band, then
# narrower lines with their own dashes and hollow markers, so that coincident curves all show
_STYLES = (
    {"color": "C0", "linewidth": 3.2, "alpha": 0.5, "linestyle": "-"},
    {"color": "C1", "linewidth": 1.5, "linestyle": "-", "marker": "o"},
    {"color": "C2", "linewidth": 1.3, "linestyle": (0, (6, 2, 1, 2)), "marker": "^"},
    {"color": "C3", "linewidth": 1.2, "linestyle": (0, (1, 1.5)), "marker": "s"},
    {"color": "C4", "linewidth": 1.2, "linestyle": (0, (3, 1.5)), "marker": "D"},
)
_REFERENCE_STYLE = {"color": "black", "linewidth": 1.0, "linestyle": (0, (4, 3)), "zorder": 6}
_MARKERS = 10  # markers per styled curve


class Curve(NamedTuple):
    """A labelled run to draw. ``poses`` (K, 3): x [m], y [m], theta [rad]; ``times`` (K,) s
    (the error and heading panels need them); ``steer`` (K, n_inputs) rad: the steering
    inputs along the run (the last entries of u, ``robot.steer_inputs``), for the robot drawn
    on it (None: straight ahead)."""

    label: str
    poses: np.ndarray
    times: np.ndarray | None = None
    steer: np.ndarray | None = None


def _is_reference(curve: Curve) -> bool:
    return curve.label == REFERENCE


def _curves(curves: Sequence[Curve | tuple]) -> list[Curve]:
    """Curves from Curve or (label, poses[, times[, steer]]) tuples."""
    return [c if isinstance(c, Curve) else Curve(*c) for c in curves]


def turns_in_place(curve: Curve) -> bool:
    """True when the curve's path (x, y) is shorter than STILL but its heading changes: the
    path shows a point, a heading panel shows the motion."""
    poses = np.asarray(curve.poses)
    length = float(np.sum(np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)))
    return length < STILL and float(np.ptp(poses[:, 2])) > 1e-6


def curve_errors(curve: Curve, reference: Curve) -> np.ndarray:
    """Position error |p - p_ref| (K,) m of ``curve`` at its own times: the reference's x and
    y interpolated linearly at them when the two are sampled differently."""
    poses = np.asarray(curve.poses)
    ref = np.asarray(reference.poses)
    same = (curve.times is None or reference.times is None
            or (len(curve.times) == len(reference.times)
                and np.array_equal(curve.times, reference.times)))
    if same:
        return position_errors(poses, ref)
    at = np.column_stack([np.interp(curve.times, reference.times, ref[:, k]) for k in (0, 1)])
    return np.linalg.norm(poses[:, :2] - at, axis=-1)


class Panel(NamedTuple):
    """One panel of a figure: its ``title``, its ``curves`` (Curve or (label, poses) tuples),
    the ``robot`` drawn along the curve labelled ``robot_on`` (default: the first that is not
    the reference) at a few poses, and whether a ``layout`` close-up of that robot is drawn
    beside the path."""

    title: str
    curves: Sequence[Curve | tuple]
    robot: Footprint | None = None
    robot_on: str | None = None
    layout: bool = False

    def kinds(self) -> list[str]:
        """The axes of the panel: "path", then "error" (a reference and another curve with
        times), "heading" (a curve that turns in place) and "layout"."""
        curves = _curves(self.curves)
        others = [c for c in curves if not _is_reference(c) and c.times is not None]
        kinds = ["path"]
        if any(_is_reference(c) for c in curves) and others:
            kinds.append("error")
        if any(turns_in_place(c) for c in curves if c.times is not None):
            kinds.append("heading")
        if self.layout and self.robot is not None:
            kinds.append("layout")
        return kinds


def _style(index: int, samples: int) -> dict:
    """Line style of the index-th curve that is not the reference (``samples`` points)."""
    style = dict(_STYLES[index % len(_STYLES)])
    if "marker" in style:
        every = max(1, samples // _MARKERS)
        style.update(markevery=(every * index // len(_STYLES) + every // 2, every),
                     markersize=5, markerfacecolor="none", markeredgewidth=1.0)
    return style


def _styled(curves: list[Curve]) -> list[tuple[Curve, dict]]:
    """(curve, plot style) for every curve: the reference dashed on top, the others in turn."""
    out, index = [], 0
    for curve in curves:
        if _is_reference(curve):
            out.append((curve, dict(_REFERENCE_STYLE)))
        else:
            out.append((curve, _style(index, len(curve.poses))))
            index += 1
    return out


def _travel_arrows(ax, poses: np.ndarray, fractions: Sequence[float], color: str) -> None:
    """Arrowheads along the path at the given fractions of its samples, pointing the way the
    robot goes."""
    steps = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    if arc[-1] < STILL:
        return
    for fraction in fractions:
        k = int(round(fraction * (len(poses) - 1)))
        back = int(np.searchsorted(arc, arc[k] - 0.01 * arc[-1]))  # 1 % of the path behind
        back = min(back, k - 1) if k > 0 else 0
        if k <= back:
            continue
        ax.annotate("", xy=poses[k, :2], xytext=poses[back, :2], zorder=6,
                    arrowprops={"arrowstyle": "-|>", "facecolor": color,
                                "edgecolor": "white", "linewidth": 0.8,
                                "shrinkA": 0, "shrinkB": 0, "mutation_scale": 20})


def _footprint_samples(poses: np.ndarray, count: int, size: float) -> list[int]:
    """``count`` samples evenly spread over the run, without one whose pose repeats an
    earlier one (within a tenth of the robot's ``size`` m and 5 deg: a closed path's end)."""
    chosen: list[int] = []
    for k in np.linspace(0, len(poses) - 1, count).astype(int):
        if not any(np.linalg.norm(poses[k, :2] - poses[j, :2]) < 0.1 * size
                   and abs(math.remainder(poses[k, 2] - poses[j, 2], 2 * math.pi))
                   < math.radians(5) for j in chosen):
            chosen.append(int(k))
    return chosen


def _draw_paths(ax, panel: Panel, footprints: int, legend: bool = True) -> None:
    curves = _curves(panel.curves)
    styled = _styled(curves)
    for curve, style in styled:
        ax.plot(curve.poses[:, 0], curve.poses[:, 1], label=curve.label, **style)
    others = [(c, s) for c, s in styled if not _is_reference(c)]
    carrier = next(((c, s) for c, s in others if c.label == panel.robot_on),
                   others[0] if others else styled[0])
    if panel.robot is not None and footprints > 0:
        curve, style = carrier
        samples = _footprint_samples(curve.poses, footprints, panel.robot.front)
        timed = curve.times is not None and turns_in_place(curve)  # times on the headings
        for i, k in enumerate(samples):  # later poses darker
            steer = None if curve.steer is None else np.asarray(curve.steer)[k]
            draw_robot(ax, panel.robot, curve.poses[k], style["color"], steer,
                        alpha=0.4 + 0.5 * i / max(len(samples) - 1, 1),
                        label=f"{curve.times[k]:g} s" if timed else None)
    # the direction of travel, between the robots drawn (along the reference, if any)
    along = next(((c, s) for c, s in styled if _is_reference(c)), carrier)
    n = max(footprints, 2)
    _travel_arrows(ax, along[0].poses, [(i + 0.5) / (n - 1) for i in range(n - 1)],
                   along[1]["color"])
    first = curves[0].poses
    ax.plot(first[0, 0], first[0, 1], "o", color="green", markerfacecolor="none",
            markersize=8, markeredgewidth=1.2, label="start", zorder=3)
    for index, (curve, style) in enumerate(styled):
        ax.plot(curve.poses[-1, 0], curve.poses[-1, 1], "s", color=style["color"],
                markerfacecolor="none", markersize=6, markeredgewidth=1.0, zorder=3,
                label="end" if index == 0 else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, linewidth=0.3)
    _zoom_on_the_ends(ax, styled)
    if legend:
        ax.legend(loc="best")


INSET = 0.1  # the ends are zoomed when they lie within this share of the path's extent
_PLACES = ((0.62, 0.62), (0.02, 0.62), (0.62, 0.02), (0.02, 0.02), (0.32, 0.32))
_SIDE = 0.36  # of the panel, the inset's width and height


def _emptiest_corner(ax, points: np.ndarray) -> tuple[float, float, float, float]:
    """Where an inset covers the fewest of the panel's ``points`` (x, y) in m: a corner or
    the middle (the inside of a closed path), in axes coordinates."""
    ax.autoscale_view()
    ax.apply_aspect()
    inside = (ax.transData + ax.transAxes.inverted()).transform(points)
    counts = [int(np.sum((inside[:, 0] > x) & (inside[:, 0] < x + _SIDE)
                         & (inside[:, 1] > y) & (inside[:, 1] < y + _SIDE)))
              for x, y in _PLACES]
    x, y = _PLACES[counts.index(min(counts))]
    return (x, y, _SIDE, _SIDE)


def _zoom_on_the_ends(ax, styled: list[tuple[Curve, dict]]) -> None:
    """An inset that zooms on where the runs end, when their end points lie so close (within
    ``INSET`` of the paths' extent, but apart) that the curves overlap at the panel's
    scale."""
    ends = np.array([c.poses[-1, :2] for c, _ in styled])
    points = np.concatenate([c.poses[:, :2] for c, _ in styled])
    extent = float(np.max(np.ptp(points, axis=0)))
    spread = float(np.max(np.ptp(ends, axis=0)))
    if not (extent > 0 and 1e-4 * extent < spread < INSET * extent):
        return
    inset = ax.inset_axes(_emptiest_corner(ax, points))
    for curve, style in styled:
        inset.plot(curve.poses[:, 0], curve.poses[:, 1], **style)
        inset.plot(*curve.poses[-1, :2], "s", color=style["color"], markerfacecolor="none",
                   markersize=5)
    middle, half = ends.mean(axis=0), 0.75 * spread + 0.01 * extent
    inset.set_xlim(middle[0] - half, middle[0] + half)
    inset.set_ylim(middle[1] - half, middle[1] + half)
    inset.set_aspect("equal", adjustable="box")
    inset.tick_params(labelsize=6)
    inset.set_title("the ends, zoomed", fontsize=7)
    ax.indicate_inset_zoom(inset, edgecolor="0.4")


def _error_scale(panels: Sequence[Panel]) -> tuple[float, str]:
    """(factor, unit) for the error axes of a figure: mm when every error is below 0.5 m."""
    largest = 0.0
    for panel in panels:
        curves = _curves(panel.curves)
        reference = next((c for c in curves if _is_reference(c)), None)
        for curve in curves:
            if reference is not None and not _is_reference(curve) and curve.times is not None:
                largest = max(largest, float(np.max(curve_errors(curve, reference))))
    return (1000.0, "mm") if largest < 0.5 else (1.0, "m")


def _draw_errors(ax, panel: Panel, scale: tuple[float, str], legend: bool = True) -> None:
    curves = _curves(panel.curves)
    reference = next(c for c in curves if _is_reference(c))
    factor, unit = scale
    for curve, style in _styled(curves):
        if _is_reference(curve) or curve.times is None:
            continue
        ax.plot(curve.times, factor * curve_errors(curve, reference), label=curve.label,
                **style)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"|p - p_{REFERENCE}| [{unit}]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, linewidth=0.3)
    if legend and len(ax.get_lines()) > 1:
        ax.legend(loc="best")


def _draw_heading(ax, panel: Panel, legend: bool = True) -> None:
    for curve, style in _styled(_curves(panel.curves)):
        if curve.times is not None:
            ax.plot(curve.times, np.degrees(curve.poses[:, 2]), label=curve.label, **style)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("theta [deg]")
    ax.grid(True, linewidth=0.3)
    if legend and len(ax.get_lines()) > 1:
        ax.legend(loc="best")


_WIDTH = {"path": 1.3, "error": 1.0, "heading": 1.0, "layout": 1.0}  # side-by-side ratios
_HEIGHT = {"path": 3.0, "error": 1.1, "heading": 1.1, "layout": 2.0}  # stacked ratios
_INCH = 1.3  # inches per unit of _HEIGHT


def plot_panels(title: str, panels: Sequence[Panel | tuple], footprints: int = 4,
                fmt: str = "png") -> bytes:
    """A figure (bytes in ``fmt``) with one panel per ``Panel`` (or (title, curves, robot)
    tuple): the paths, with the robot drawn at ``footprints`` poses and arrows along the way;
    under them (beside them, for a single panel) the position error over time of every curve
    with times against the reference, when there is one, the heading over time when a curve
    turns in place, and the robot's layout if the panel asks for it."""
    panels = [p if isinstance(p, Panel) else Panel(*p) for p in panels]
    with figure_fonts():
        return _panels_figure(title, panels, footprints, fmt)


def _panels_figure(title: str, panels: list[Panel], footprints: int, fmt: str) -> bytes:
    kinds = [p.kinds() for p in panels]
    scale = _error_scale(panels)
    n = len(panels)
    single = n == 1
    cols = 1 if single else 2
    rows = (n + cols - 1) // cols
    if single:
        widths = [_WIDTH[k] for k in kinds[0]]
        fig = new_figure(figsize=(2.9 * sum(widths), 4.1), dpi=DPI, layout="constrained")
        grid = fig.add_gridspec(1, len(widths), width_ratios=widths)
        cells = [[grid[0, i] for i in range(len(widths))]]
    else:
        heights = [max(sum(_HEIGHT[k] for k in kinds[i]) for i in range(r * cols,
                                                                          min(n, r * cols + cols)))
                   for r in range(rows)]
        fig = new_figure(figsize=(8.4, _INCH * sum(heights) + 0.4), dpi=DPI,
                          layout="constrained")
        grid = fig.add_gridspec(rows, cols, height_ratios=heights)
        cells = []
        for i, panel_kinds in enumerate(kinds):
            sub = grid[i // cols, i % cols].subgridspec(
                len(panel_kinds), 1, height_ratios=[_HEIGHT[k] for k in panel_kinds])
            cells.append([sub[j, 0] for j in range(len(panel_kinds))])
    legend: dict[str, object] = {}  # label -> its first handle, over every panel
    for index, (panel, panel_kinds, specs) in enumerate(zip(panels, kinds, cells)):
        for kind, spec in zip(panel_kinds, specs):
            ax = fig.add_subplot(spec)
            ax.set_gid(f"{kind}-{index}")
            if kind == "path":  # one legend for all the panels, under the figure
                _draw_paths(ax, panel, footprints, legend=False)
                ax.set_title(panel.title)
                for handle, label in zip(*ax.get_legend_handles_labels()):
                    legend.setdefault(label, handle)
            elif kind == "error":
                _draw_errors(ax, panel, scale, legend=False)
                if single:
                    ax.set_title("position error against the ideal path")
            elif kind == "heading":
                _draw_heading(ax, panel, legend=not single)
                if single:
                    ax.set_title("heading")
            else:
                draw_layout(ax, panel.robot)
                ax.set_title("the simulated robot")
    # as many columns as the figure's width holds (about 12 characters per inch)
    width = max(len(label) for label in legend) + 6
    fig.legend(list(legend.values()), list(legend), loc="outside lower center",
               ncols=max(1, min(len(legend), int(12 * fig.get_figwidth()) // width)))
    # a title wider than the figure is wrapped (about 12 characters per inch at its size)
    fig.suptitle(textwrap.fill(title, max(30, int(12 * fig.get_figwidth()))))
    return render_figure(fig, fmt)


def plot_paths(title: str, curves: Sequence[Curve | tuple], robot: Footprint | None = None,
               footprints: int = 4, fmt: str = "png") -> bytes:
    """One panel of labelled curves (Curve or (label, poses (K, 3)) tuples), as bytes in
    ``fmt``; the robot is drawn along the first curve that is not the reference."""
    return plot_panels(title, [Panel("", curves, robot)], footprints, fmt)
