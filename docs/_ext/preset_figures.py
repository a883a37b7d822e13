"""The layout of a robot, drawn at build time at the top of its preset page (SVG).

The geometry is symkin's own: ``symkin.sim.footprints.robot_footprint``, the numeric layout
the MJCF model is built from, at the description's nominal values. The drawing is that of the
conventions' figures (``conventions_figures``): the body frame (x_m forward, y_m left), each
wheel a rectangle along its rolling direction with its axle (psi = alpha + beta + delta)
dashed and an arrow where a positive wheel speed moves its contact point, a Swedish wheel's
roller in contact at its roller angle gamma, a steered wheel's dotted circle, a castor's
swivel axis and offset, and every wheel's number (its place in the description, the order of
the driven wheels' speeds in u) and name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import conventions_figures as style
import numpy as np
from matplotlib.patches import Circle, Polygon

from symkin.description.schema import Robot
from symkin.sim.footprints import robot_footprint, roller_strokes


@dataclass(frozen=True)
class Layout:
    """A robot's drawing: the SVG, and each wheel's rectangle as drawn, name -> its corners
    (4, 2) in the body frame, m (a castor's around its contact point, ``offset`` m from its
    swivel axis at the description's position)."""

    svg: bytes
    wheels: dict[str, np.ndarray]


def _note(robot: Robot) -> str:
    """The legend under the drawing: what its marks mean, those the robot has."""
    kinds = {w.type.value for w in robot.wheels}
    parts = ["green: where a positive wheel speed moves the wheel", "dashed: its axle"]
    if "swedish" in kinds:
        parts.append(r"strokes: the roller in contact, at $\gamma$")
    if any(w.kind.steers for w in robot.wheels):
        parts.append("dotted circle: steered")
    if "castor" in kinds:
        parts.append("dot: a castor's swivel axis")
    lines = ["; ".join(parts[i:i + 2]) for i in range(0, len(parts), 2)]
    return ";\n".join(lines)


def layout(robot: Robot) -> Layout:
    """The robot seen from above, in its body frame, at its nominal values."""
    shape = robot_footprint(robot)
    fig, ax = style._figure(6.4, 5.2)
    size = shape.half_size
    ax.add_patch(Polygon(shape.body, closed=True, facecolor=style.BODY_FILL,
                         edgecolor=style.BODY, linewidth=1.2, zorder=0))
    drawn = {}
    for wheel in shape.wheels:
        psi = wheel.heading + math.pi / 2  # the axle, misalignment included, steering 0
        rolling = np.array([math.sin(psi), -math.cos(psi)])
        position = np.array([wheel.x, wheel.y])
        centre = position
        if wheel.kind == "castor":  # the wheel trails its swivel axis by the offset
            centre = position - wheel.offset * rolling
            ax.plot(*np.transpose([position, centre]), color=style.WHEEL, linewidth=1.4,
                    zorder=3)
            ax.plot(*position, "o", color=style.WHEEL, markersize=4, zorder=3)
        gid = f"wheel-{robot.name}-{wheel.name}"
        roll, axle = style._wheel(ax, centre, psi, length=wheel.diameter, width=wheel.width,
                                  gid=gid, zorder=2)
        patch = next(p for p in ax.patches if p.get_gid() == gid)
        drawn[wheel.name] = np.asarray(patch.get_xy())[:4]
        reach = 0.5 * wheel.diameter
        ax.plot(*np.transpose([centre - reach * axle, centre + reach * axle]), "--",
                color=style.GREY, linewidth=0.9, zorder=1)
        if wheel.kind != "castor":  # a castor has no rolling row
            style._arrow(ax, centre, centre + 0.9 * wheel.diameter * roll, style.ROLL,
                         width=1.4)
        if wheel.kind == "swedish":
            for stroke in roller_strokes(wheel, wheel.outline()):
                ax.plot(*stroke.T, color=style.WHEEL, linewidth=2.5, alpha=0.6,
                        solid_capstyle="round", zorder=3)
        text = f"{wheel.number} {wheel.name}"
        if wheel.steered is not None:
            ax.add_patch(Circle(centre, 0.65 * wheel.diameter, fill=False, linestyle=":",
                                edgecolor=style.ANGLE, linewidth=1.2, zorder=1))
            text += "\nsteered"
        if wheel.kind == "castor":
            text += f"\ncastor, offset {wheel.offset:g} m"
        elif not robot.wheels[wheel.number - 1].driven:
            text += "\npassive"
        at, ha = shape.label_point(wheel)
        ax.text(*at, text, fontsize=10, ha=ha, va="center", color=style.WHEEL)
    axis = shape.axis_length
    for tip, name, offset in (((axis, 0), r"$x_m$", (3, -12)), ((0, axis), r"$y_m$", (-20, -4))):
        style._arrow(ax, (0, 0), tip, style.BODY)
        ax.annotate(name, xy=tip, xytext=offset, textcoords="offset points", fontsize=13,
                    color=style.BODY)
    ax.plot(0, 0, "o", color=style.BODY, markersize=3)
    lo, hi = shape.body.min(axis=0), shape.body.max(axis=0)
    ax.text(lo[0], lo[1] - 0.75 * size, _note(robot), fontsize=9, color=style.GREY,
            ha="left", va="top")
    ax.set_xlim(shape.centre[0] - 1.6 * size, shape.centre[0] + 1.6 * size)
    ax.set_ylim(lo[1] - 0.9 * size, hi[1] + 0.6 * size)
    return Layout(style._svg(fig), drawn)
