"""Robots as the figures draw them: a ``Footprint`` (body outline and wheel rectangles in the
body frame, from the robot's numeric layout, the geometry its MJCF model is built from), drawn
at a pose along a path (``draw_robot``) or large with its wheels numbered and named
(``draw_layout``, ``plot_layouts``). In SVG the wheels carry ids ``wheel-<robot>-<wheel>``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import Robot
from symkin.sim.figure_output import DPI, figure_fonts, new_figure, render_figure
from symkin.targets.mjcf.layout import Steering, robot_layout
from symkin.targets.mjcf.settings import WIDTH_OF_RADIUS

__all__ = ["WHEEL_WIDTH", "WheelShape", "Footprint", "footprint", "robot_footprint",
           "draw_robot", "draw_layout", "roller_strokes", "body_frame_axes", "plot_layouts"]

WHEEL_WIDTH = WIDTH_OF_RADIUS  # wheel width / radius when the description gives no physics.width


@dataclass(frozen=True)
class WheelShape:
    """A wheel as drawn: a rectangle ``diameter`` x ``width`` (m) centred on the contact point
    (x, y) (m, body frame), its long side along the rolling direction ``heading`` (rad, from
    body x: the axle direction alpha + beta + delta minus pi/2, misalignment ``delta`` included,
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
    offset: float = 0.0  # a castor's offset d from its swivel axis at (x, y), m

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

    @property
    def centre(self) -> np.ndarray:
        """The centre (2,) of the body outline's bounding box, m."""
        return (self.body.min(axis=0) + self.body.max(axis=0)) / 2

    @property
    def half_size(self) -> float:
        """Half the larger side of the body outline's bounding box, m."""
        return float(max(np.ptp(self.body, axis=0))) / 2

    @property
    def axis_length(self) -> float:
        """Length of the body axes x_m, y_m drawn from the origin: short of the nearest
        wheel, m."""
        nearest = min((math.hypot(w.x, w.y) for w in self.wheels if math.hypot(w.x, w.y) > 0),
                      default=self.half_size)
        return min(0.45 * self.half_size, 0.7 * nearest)

    def label_point(self, wheel: WheelShape) -> tuple[np.ndarray, str]:
        """Where a wheel's label goes, (2,) m, and its horizontal alignment: outwards from
        the body's centre, beyond the wheel."""
        size = self.half_size
        position = np.array([wheel.x, wheel.y])
        away = position - self.centre
        away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-9 * size else \
            np.array([0.0, -1.0])
        at = position + away * (0.5 * wheel.diameter + 0.2 * size)
        return at, "left" if away[0] > 0.5 else "right" if away[0] < -0.5 else "center"

    def wheel_outlines(self, steer: np.ndarray | None = None) -> list[np.ndarray]:
        """Every wheel's corners (4, 2), body frame, m, steered wheels at the steering
        inputs ``steer`` (robot.steer_inputs,) rad (None: 0): each at its own angle, a
        coupled wheel at its coupling's value."""
        angles = self.steer_angles(steer)
        return [w.outline(0.0 if angles is None or w.steered is None
                          else float(angles[w.steered])) for w in self.wheels]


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
    """The model's robot as drawn (``robot_footprint``)."""
    return robot_footprint(model.robot, params)


def robot_footprint(robot: Robot, params: dict | None = None) -> Footprint:
    """The robot as drawn, from its layout at its nominal parameter values (``params``, name
    -> value in SI units, override them, misalignments included; ``physics.layout``, the
    geometry the MJCF model is built from): each wheel a rectangle of its diameter by its
    width (``physics.width``, else WHEEL_WIDTH x its radius) at its contact point along its
    rolling direction; the body around the wheels (see ``_body``)."""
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
            gamma=shape.gamma, steered=steered.get(w.name),
            offset=float(sp.sympify(w.offset).xreplace(values))))
    steering = Steering(robot, values) if robot.steered else None
    return Footprint(robot.name, _body(wheels), tuple(wheels), steering)


def draw_robot(ax, robot: Footprint, pose: np.ndarray, color: str,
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


def roller_strokes(wheel: WheelShape, outline: np.ndarray) -> list[np.ndarray]:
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


def draw_layout(ax, robot: Footprint) -> None:
    """The robot large, in its body frame: body, wheels (numbered in the description's order
    and named; Swedish wheels with white strokes along the roller in contact; misaligned
    ones with their nominal mounting dashed and delta written), the body axes x_m, y_m."""
    from matplotlib.patches import Polygon

    ax.add_patch(Polygon(robot.body, closed=True, facecolor="0.93", edgecolor="0.3",
                         linewidth=1.0, zorder=1))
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
            for stroke in roller_strokes(wheel, outline):
                ax.plot(stroke[:, 0], stroke[:, 1], color="white", linewidth=0.8, zorder=2)
        text = f"{wheel.number} {wheel.name}"
        if wheel.steered is not None:
            text += " (steered)"
        if abs(wheel.delta) > 1e-12:
            text += f"\ndelta = {math.degrees(wheel.delta):+.3g} deg"
        at, ha = robot.label_point(wheel)
        ax.annotate(text, xy=(wheel.x, wheel.y), xytext=at, ha=ha, va="center", fontsize=7.5,
                    zorder=5, arrowprops={"arrowstyle": "-", "color": "0.5",
                                          "linewidth": 0.5, "shrinkB": 2})
    axis = robot.axis_length
    for vector, name, color, offset in (((axis, 0.0), "x_m", "tab:red", (2, -11)),
                                        ((0.0, axis), "y_m", "tab:green", (-22, -4))):
        ax.annotate("", xy=vector, xytext=(0.0, 0.0), zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 1.3,
                                "shrinkA": 0, "shrinkB": 0, "mutation_scale": 10})
        ax.annotate(name, xy=vector, xytext=offset, textcoords="offset points", color=color,
                    fontsize=8, zorder=6)
    ax.plot(0.0, 0.0, "o", color="black", markersize=3, zorder=6)
    body_frame_axes(ax, robot.centre, 1.8 * robot.half_size)


def body_frame_axes(ax, centre: np.ndarray, reach: float) -> None:
    """A square panel in the body frame: ``centre`` (2,) +- ``reach`` m, equal scales,
    labelled x_m, y_m, with a light grid."""
    ax.set_xlim(centre[0] - reach, centre[0] + reach)
    ax.set_ylim(centre[1] - reach, centre[1] + reach)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x_m [m]")
    ax.set_ylabel("y_m [m]")
    ax.grid(True, linewidth=0.3)


def plot_layouts(title: str, robots: Sequence[tuple[str, Footprint]], fmt: str = "png"
                 ) -> bytes:
    """Robot layouts side by side (two per row), each (subtitle, footprint): body, wheels
    numbered in the description's order and named, body axes; bytes in ``fmt``."""
    with figure_fonts():
        return _layouts_figure(title, robots, fmt)


def _layouts_figure(title: str, robots: Sequence[tuple[str, Footprint]], fmt: str) -> bytes:
    n = len(robots)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig = new_figure(figsize=(4.2 * cols, 4.0 * rows), dpi=DPI, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for index, (ax, (subtitle, robot)) in enumerate(zip(axes.flat, robots)):
        ax.set_gid(f"layout-{index}")
        draw_layout(ax, robot)
        ax.set_title(subtitle)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(title)
    return render_figure(fig, fmt)
