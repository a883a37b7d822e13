"""Figures of the study with matplotlib: paths in the plane (equal axes, units, legends, start
and end markers, arrows along the direction of travel, the robot with its wheels at a few
poses), the position error against the ideal path over time, the heading over time where the
path cannot show the motion (a rotation in place), and robot layouts.

Every plotting function takes a list of labelled curves (``Curve``: label, poses, times), any
number of them: the curve labelled ``REFERENCE`` ("ideal") is the path the others are measured
against and is drawn dashed on top of them; the others get distinct colours, widths, dash
patterns and markers, so that curves lying on one another stay visible.

Figures are rendered in memory and returned as bytes, in the format a file name's suffix names
(PNG, PDF or SVG; ``figure_format``), for the caller to write with the rest of its outputs as
one set. The bytes carry no date and no random identifiers: the same figure gives the same
bytes on every run (with the same matplotlib and fonts). In SVG, the axes and the wheels carry
ids (``path-<panel>``, ``error-<panel>``, ``heading-<panel>``, ``layout-<panel>``,
``wheel-<robot>-<wheel>``) for tests and post-processing.
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import sympy as sp

from symkin import __version__
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim.study import position_errors
from symkin.targets.mjcf.layout import Steering, robot_layout
from symkin.targets.mjcf.settings import WIDTH_OF_RADIUS

__all__ = ["FORMATS", "REFERENCE", "WHEEL_WIDTH", "STILL", "Curve", "Panel", "WheelShape",
           "Footprint", "figure_format", "footprint", "turns_in_place", "curve_errors",
           "plot_paths", "plot_panels", "plot_layouts"]

FORMATS = ("png", "pdf", "svg")
REFERENCE = "ideal"  # the label of the reference curve
WHEEL_WIDTH = WIDTH_OF_RADIUS  # wheel width / radius when the description gives no physics.width
STILL = 1e-3  # m: a path shorter than this does not show the motion (a heading panel does)
_CREATOR = f"symkin {__version__}"
_METADATA = {  # fixed creator, no creation date
    "png": {"Software": _CREATOR},
    "pdf": {"Creator": _CREATOR, "Producer": _CREATOR, "CreationDate": None},
    "svg": {"Creator": _CREATOR, "Date": None},
}
_DPI = 120
_FONT = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "xtick.labelsize": 8,
         "ytick.labelsize": 8, "legend.fontsize": 7.5, "figure.titlesize": 11,
         "svg.hashsalt": "symkin"}  # fixed ids in SVG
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


@dataclass(frozen=True)
class WheelShape:
    """A wheel as drawn: a rectangle ``diameter`` x ``width`` (m) centred on the contact point
    (x, y) (m, body frame), its long side along the rolling direction ``heading`` (rad, from
    body x: the plane angle alpha + beta + delta - pi/2, misalignment ``delta`` included,
    steering angle 0)."""

    name: str
    number: int  # 1-based, the description's order
    kind: str  # the wheel type
    x: float
    y: float
    heading: float
    delta: float
    diameter: float
    width: float
    gamma: float = 0.0  # roller angle of a Swedish wheel, rad
    steered: int | None = None  # index among the steered wheels (robot.steered)

    def outline(self, steer: float = 0.0, misaligned: bool = True) -> np.ndarray:
        """Corners (4, 2) of the rectangle in the body frame, m, at steering angle ``steer``
        (rad), with the misalignment or (``misaligned=False``) at the nominal mounting."""
        angle = self.heading + steer - (0.0 if misaligned else self.delta)
        along = np.array([math.cos(angle), math.sin(angle)]) * self.diameter / 2
        across = np.array([-math.sin(angle), math.cos(angle)]) * self.width / 2
        centre = np.array([self.x, self.y])
        return np.array([centre - along - across, centre + along - across,
                         centre + along + across, centre - along + across])


@dataclass(frozen=True)
class Footprint:
    """A robot as drawn in its body frame: the body outline (M, 2) m, closed implicitly, and
    its wheels; ``steering`` maps the steering inputs to the steered wheels' angles (each
    wheel's ``w.steering`` evaluated numerically: its own input, or its coupling; None: the
    inputs are the steered wheels' angles, one each)."""

    robot: str
    body: np.ndarray
    wheels: tuple[WheelShape, ...]
    steering: Steering | None = None

    @property
    def front(self) -> float:
        """Length of the heading tick: from the body origin to the body's front, m."""
        return float(max(self.body[:, 0].max(), 0.5 * np.abs(self.body).max()))

    def steer_angles(self, steer: np.ndarray | None) -> np.ndarray | None:
        """The steered wheels' angles (n_steered,) rad at the steering inputs ``steer``."""
        if steer is None or self.steering is None:
            return steer
        return self.steering.angles(steer)

    def wheel_outlines(self, steer: np.ndarray | None = None) -> list[np.ndarray]:
        """Every wheel's corners (4, 2), body frame, m, steered wheels at the steering
        inputs ``steer`` (robot.steer_inputs,) rad (None: 0): each at its own angle, a
        coupled wheel at its coupling's value."""
        angles = self.steer_angles(steer)
        return [w.outline(0.0 if angles is None or w.steered is None
                          else float(angles[w.steered])) for w in self.wheels]


def figure_format(path: str | Path, option: str = "--plot") -> str:
    """The figure format ("png", "pdf" or "svg") that the suffix of ``path`` names; any other
    suffix is refused (SymkinError naming ``option`` and the path)."""
    suffix = Path(path).suffix
    if suffix.lower().lstrip(".") not in FORMATS:
        raise SymkinError(f"{option} {path}: unsupported figure format {suffix!r} (use .png, "
                          ".pdf or .svg)")
    return suffix.lower().lstrip(".")


def _body(wheels: Sequence[WheelShape]) -> np.ndarray:
    """The body outline around the wheels at their nominal mounting (steering 0), with a
    margin of a tenth of the largest diameter: a circle about the origin when the wheels are
    all as far from it and centred on it, not at the corners of a rectangle (a differential
    drive, an omnidirectional robot), else the bounding rectangle (a car, a mecanum
    platform)."""
    corners = np.vstack([w.outline(misaligned=False) for w in wheels])
    margin = 0.1 * max(w.diameter for w in wheels)
    xy = np.array([[w.x, w.y] for w in wheels])
    distance = np.hypot(xy[:, 0], xy[:, 1])
    scale = max(float(distance.max()), 1e-9)
    equidistant = len(wheels) >= 2 and np.ptp(distance) < 1e-9 * scale
    centred = np.linalg.norm(xy.mean(axis=0)) < 1e-9 * scale
    corners_of_a_rectangle = (np.ptp(np.abs(xy[:, 0])) < 1e-9 * scale
                              and np.ptp(np.abs(xy[:, 1])) < 1e-9 * scale
                              and np.abs(xy).min() > 1e-9 * scale)
    if equidistant and centred and not corners_of_a_rectangle:
        radius = float(np.hypot(corners[:, 0], corners[:, 1]).max()) + margin
        angles = np.linspace(0.0, 2 * np.pi, 73)[:-1]
        return radius * np.column_stack([np.cos(angles), np.sin(angles)])
    lo, hi = corners.min(axis=0) - margin, corners.max(axis=0) + margin
    return np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])


def footprint(model: KinematicModel, params: dict | None = None) -> Footprint:
    """The robot as drawn, from its layout at its nominal parameter values (``params``, name
    -> value in SI units, override them, misalignments included; ``physics.layout``, the
    geometry the MJCF model is built from): each wheel a rectangle of its diameter by its
    width (``physics.width``, else WHEEL_WIDTH x its radius) at its contact point and plane
    angle; the body around the wheels (see ``_body``)."""
    robot = model.robot
    defaults = robot.defaults()
    values = {p.symbol: float((params or {}).get(p.name, defaults[p.symbol]))
              for p in robot.parameters}
    layout = robot_layout(robot, values)
    steered = {w.name: i for i, w in enumerate(robot.steered)}
    wheels = []
    for number, (w, shape) in enumerate(zip(robot.wheels, layout.wheels), start=1):
        width = (float(sp.sympify(w.physics["width"]).xreplace(values)) if "width" in w.physics
                 else WHEEL_WIDTH * shape.radius)
        wheels.append(WheelShape(
            name=w.name, number=number, kind=str(w.type), x=shape.position[0],
            y=shape.position[1], heading=shape.psi - math.pi / 2,
            delta=values[w.delta], diameter=2 * shape.radius, width=width,
            gamma=shape.gamma, steered=steered.get(w.name)))
    steering = Steering(robot, values) if robot.steered else None
    return Footprint(robot.name, _body(wheels), tuple(wheels), steering)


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


def _new_figure(**kwargs):
    """A matplotlib Figure outside pyplot (no global state, nothing to close); call inside
    ``_fonts()``, which sets the sizes its texts are created with."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def _fonts():
    """The context the figures are built and saved in: font sizes, fixed SVG ids."""
    import matplotlib

    return matplotlib.rc_context(_FONT)


def _render(fig, fmt: str) -> bytes:
    """The figure's file contents in ``fmt`` (see FORMATS), reproducible byte for byte."""
    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {FORMATS}, got {fmt!r}")
    buffer = io.BytesIO()
    with _fonts():
        fig.savefig(buffer, format=fmt, metadata=_METADATA[fmt], dpi=_DPI)
    return buffer.getvalue()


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


def _draw_robot(ax, robot: Footprint, pose: np.ndarray, color: str,
                steer: np.ndarray | None = None, alpha: float = 0.85,
                label: str | None = None) -> None:
    """The robot at ``pose`` (3,): body outline, wheels filled, heading arrow to its front
    (with ``label`` at its tip, if given)."""
    from matplotlib.patches import Polygon

    c, s = math.cos(pose[2]), math.sin(pose[2])
    to_world = np.array([[c, s], [-s, c]])  # row vectors: p_world = p_body R^T + p
    ax.add_patch(Polygon(robot.body @ to_world + pose[:2], closed=True, facecolor="none",
                         edgecolor=color, linewidth=0.9, alpha=alpha, zorder=4))
    for outline in robot.wheel_outlines(steer):
        ax.add_patch(Polygon(outline @ to_world + pose[:2], closed=True, facecolor="0.25",
                             edgecolor="none", alpha=alpha, zorder=4))
    nose = pose[:2] + robot.front * np.array([c, s])
    ax.annotate("", xy=nose, xytext=pose[:2], zorder=7,
                arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 1.0,
                            "shrinkA": 0, "shrinkB": 0, "mutation_scale": 8})
    if label is not None:
        ax.annotate(label, xy=nose, xytext=(4 * c, 4 * s), textcoords="offset points",
                    ha="left" if c > 0.3 else "right" if c < -0.3 else "center",
                    va="bottom" if s > 0.3 else "top" if s < -0.3 else "center",
                    fontsize=7.5, color=color, zorder=7)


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
                    arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 0,
                                "shrinkA": 0, "shrinkB": 0, "mutation_scale": 13})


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
            _draw_robot(ax, panel.robot, curve.poses[k], style["color"], steer,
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
    if legend:
        ax.legend(loc="best")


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


def _roller_strokes(wheel: WheelShape, outline: np.ndarray) -> list[np.ndarray]:
    """Three short segments (2, 2) inside a Swedish wheel's rectangle along the axis of the
    roller in contact, at gamma from the rolling direction (m, body frame)."""
    centre = outline.mean(axis=0)
    heading = math.atan2(*(outline[1] - outline[0])[::-1])
    along = np.array([math.cos(heading), math.sin(heading)])
    angle = heading + wheel.gamma
    axis = np.array([math.cos(angle), math.sin(angle)])
    half = 0.45 * min(wheel.diameter / 3, wheel.width / max(abs(math.sin(wheel.gamma)), 1e-9))
    return [np.array([c - half * axis, c + half * axis])
            for c in (centre + k * wheel.diameter / 3 * along for k in (-1, 0, 1))]


def _draw_layout(ax, robot: Footprint) -> None:
    """The robot large, in its body frame: body, wheels (numbered in the description's order
    and named; Swedish wheels with white strokes along the roller in contact; misaligned
    ones with their nominal mounting dashed and delta written), the body axes x_m, y_m."""
    from matplotlib.patches import Polygon

    ax.add_patch(Polygon(robot.body, closed=True, facecolor="0.93", edgecolor="0.3",
                         linewidth=1.0, zorder=1))
    lo, hi = robot.body.min(axis=0), robot.body.max(axis=0)
    size = float(max(hi - lo)) / 2
    for wheel, outline in zip(robot.wheels, robot.wheel_outlines()):
        if abs(wheel.delta) > 1e-12:
            ax.add_patch(Polygon(wheel.outline(misaligned=False), closed=True,
                                 facecolor="none", edgecolor="tab:red", linewidth=0.9,
                                 linestyle=(0, (3, 2)), zorder=3))
        patch = Polygon(outline, closed=True, facecolor="0.35", edgecolor="black",
                        linewidth=0.6, alpha=0.9, zorder=2)
        patch.set_gid(f"wheel-{robot.robot}-{wheel.name}")
        ax.add_patch(patch)
        if wheel.kind == "swedish":
            for stroke in _roller_strokes(wheel, outline):
                ax.plot(stroke[:, 0], stroke[:, 1], color="white", linewidth=0.8, zorder=2)
        text = f"{wheel.number} {wheel.name}"
        if wheel.steered is not None:
            text += " (steered)"
        if abs(wheel.delta) > 1e-12:
            text += f"\ndelta = {math.degrees(wheel.delta):+.3g} deg"
        position = np.array([wheel.x, wheel.y])
        away = position - (lo + hi) / 2
        away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-9 * size else \
            np.array([0.0, -1.0])
        at = position + away * (0.5 * wheel.diameter + 0.2 * size)
        ha = "left" if away[0] > 0.5 else "right" if away[0] < -0.5 else "center"
        ax.annotate(text, xy=position, xytext=at, ha=ha, va="center", fontsize=7.5,
                    zorder=5, arrowprops={"arrowstyle": "-", "color": "0.5",
                                          "linewidth": 0.5, "shrinkB": 2})
    nearest = min((math.hypot(w.x, w.y) for w in robot.wheels if math.hypot(w.x, w.y) > 0),
                  default=size)
    axis = min(0.45 * size, 0.7 * nearest)  # short of the nearest wheel
    for vector, name, color, offset in (((axis, 0.0), "x_m", "tab:red", (2, -11)),
                                        ((0.0, axis), "y_m", "tab:green", (-22, -4))):
        ax.annotate("", xy=vector, xytext=(0.0, 0.0), zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 1.3,
                                "shrinkA": 0, "shrinkB": 0, "mutation_scale": 10})
        ax.annotate(name, xy=vector, xytext=offset, textcoords="offset points", color=color,
                    fontsize=8, zorder=6)
    ax.plot(0.0, 0.0, "o", color="black", markersize=3, zorder=6)
    centre, reach = (lo + hi) / 2, 1.8 * size
    ax.set_xlim(centre[0] - reach, centre[0] + reach)
    ax.set_ylim(centre[1] - reach, centre[1] + reach)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x_m [m]")
    ax.set_ylabel("y_m [m]")
    ax.grid(True, linewidth=0.3)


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
    with _fonts():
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
        fig = _new_figure(figsize=(2.9 * sum(widths), 4.1), dpi=_DPI, layout="constrained")
        grid = fig.add_gridspec(1, len(widths), width_ratios=widths)
        cells = [[grid[0, i] for i in range(len(widths))]]
    else:
        heights = [max(sum(_HEIGHT[k] for k in kinds[i]) for i in range(r * cols,
                                                                          min(n, r * cols + cols)))
                   for r in range(rows)]
        fig = _new_figure(figsize=(8.4, _INCH * sum(heights) + 0.4), dpi=_DPI,
                          layout="constrained")
        grid = fig.add_gridspec(rows, cols, height_ratios=heights)
        cells = []
        for i, panel_kinds in enumerate(kinds):
            sub = grid[i // cols, i % cols].subgridspec(
                len(panel_kinds), 1, height_ratios=[_HEIGHT[k] for k in panel_kinds])
            cells.append([sub[j, 0] for j in range(len(panel_kinds))])
    for index, (panel, panel_kinds, specs) in enumerate(zip(panels, kinds, cells)):
        for kind, spec in zip(panel_kinds, specs):
            ax = fig.add_subplot(spec)
            ax.set_gid(f"{kind}-{index}")
            if kind == "path":  # a single panel: one legend for all, under the figure
                _draw_paths(ax, panel, footprints, legend=not single)
                ax.set_title(panel.title)
                if single:
                    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center",
                               ncols=min(4, len(ax.get_lines())))
            elif kind == "error":
                _draw_errors(ax, panel, scale, legend=not single)
                if single:
                    ax.set_title("position error against the ideal path")
            elif kind == "heading":
                _draw_heading(ax, panel, legend=not single)
                if single:
                    ax.set_title("heading")
            else:
                _draw_layout(ax, panel.robot)
                ax.set_title("the simulated robot")
    # a title wider than the figure is wrapped (about 12 characters per inch at its size)
    fig.suptitle(textwrap.fill(title, max(30, int(12 * fig.get_figwidth()))))
    return _render(fig, fmt)


def plot_paths(title: str, curves: Sequence[Curve | tuple], robot: Footprint | None = None,
               footprints: int = 4, fmt: str = "png") -> bytes:
    """One panel of labelled curves (Curve or (label, poses (K, 3)) tuples), as bytes in
    ``fmt``; the robot is drawn along the first curve that is not the reference."""
    return plot_panels(title, [Panel("", curves, robot)], footprints, fmt)


def plot_layouts(title: str, robots: Sequence[tuple[str, Footprint]], fmt: str = "png"
                 ) -> bytes:
    """Robot layouts side by side (two per row), each (subtitle, footprint): body, wheels
    numbered in the description's order and named, body axes; bytes in ``fmt``."""
    with _fonts():
        return _layouts_figure(title, robots, fmt)


def _layouts_figure(title: str, robots: Sequence[tuple[str, Footprint]], fmt: str) -> bytes:
    n = len(robots)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig = _new_figure(figsize=(4.2 * cols, 4.0 * rows), dpi=_DPI, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for index, (ax, (subtitle, robot)) in enumerate(zip(axes.flat, robots)):
        ax.set_gid(f"layout-{index}")
        _draw_layout(ax, robot)
        ax.set_title(subtitle)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(title)
    return _render(fig, fmt)


# for other figures of the package (the calibration's residuals): the same fonts, Figure
# outside pyplot and reproducible bytes
new_figure, figure_fonts, render_figure = _new_figure, _fonts, _render
