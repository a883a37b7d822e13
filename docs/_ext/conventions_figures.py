"""The pictures of the conventions page, drawn with matplotlib at build time (SVG).

Every drawing follows the conventions the code uses (``symkin/description/schema.py``): the
world frame and the body frame have x forward, y left, angles counter-clockwise (REP-103); a
wheel sits at polar position (alpha, l) in the body frame; beta turns the line from the body
origin to the wheel (extended beyond the wheel) into the wheel's axle, so the axle points at
psi = alpha + beta (+ steering + delta) and a positive wheel speed moves the contact point along
(sin psi, -cos psi); a Swedish wheel's bottom roller axis is the rolling direction turned by
gamma.
"""

from __future__ import annotations

import io
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Arc, FancyArrowPatch, Polygon  # noqa: E402

BODY = "#1f77b4"
BODY_FILL = "#eaf2fb"
WHEEL = "#444444"
ANGLE = "#d62728"
ROLL = "#2ca02c"
GREY = "#888888"


def _arrow(ax, start, end, color, width=1.6, label=None, offset=(0.0, 0.0), style="-|>",
           **text):
    ax.add_patch(FancyArrowPatch(start, end, arrowstyle=style, mutation_scale=14, color=color,
                                 linewidth=width, shrinkA=0, shrinkB=0))
    if label:
        ax.text(end[0] + offset[0], end[1] + offset[1], label, color=color, fontsize=13,
                ha="center", va="center", **text)


def _angle(ax, centre, radius, start, end, label, color=ANGLE, label_radius=None):
    """An arc from angle ``start`` to ``end`` (rad, counter-clockwise positive) with an arrow
    head at ``end`` and a label at the middle."""
    lo, hi = sorted((start, end))
    ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=math.degrees(lo),
                     theta2=math.degrees(hi), color=color, linewidth=1.3))
    tip = (centre[0] + radius * math.cos(end), centre[1] + radius * math.sin(end))
    back = end - math.copysign(0.12, end - start)
    tail = (centre[0] + radius * math.cos(back), centre[1] + radius * math.sin(back))
    _arrow(ax, tail, tip, color, width=1.3)
    mid = (start + end) / 2
    r = label_radius or radius * 1.25
    ax.text(centre[0] + r * math.cos(mid), centre[1] + r * math.sin(mid), label, color=color,
            fontsize=13, ha="center", va="center")


def _wheel(ax, centre, axle_angle, length=0.34, width=0.12, color=WHEEL, **kwargs):
    """A wheel seen from above: a rectangle whose long side is the rolling direction
    (perpendicular to the axle at ``axle_angle``)."""
    roll = np.array([math.sin(axle_angle), -math.cos(axle_angle)])
    axle = np.array([math.cos(axle_angle), math.sin(axle_angle)])
    c = np.asarray(centre, dtype=float)
    corners = [c + s * length / 2 * roll + t * width / 2 * axle
               for s, t in ((1, 1), (1, -1), (-1, -1), (-1, 1))]
    ax.add_patch(Polygon(corners, closed=True, facecolor="#dddddd", edgecolor=color,
                         linewidth=1.8, **kwargs))
    return roll, axle


def _figure(width=6.0, height=4.6):
    fig, ax = plt.subplots(figsize=(width, height))
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


def _svg(fig) -> bytes:
    """The figure as SVG, the same bytes on every build: no date, fixed ids."""
    buffer = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "symkin"}):
        fig.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    return buffer.getvalue()


def frames() -> bytes:
    """The world frame, the body frame and the pose q = [x, y, theta]."""
    fig, ax = _figure()
    x, y, theta = 2.2, 1.4, math.radians(30)
    _arrow(ax, (0, 0), (3.6, 0), "black", label=r"$X_I$", offset=(0.15, -0.18))
    _arrow(ax, (0, 0), (0, 2.9), "black", label=r"$Y_I$", offset=(-0.2, 0.1))
    ax.text(-0.15, -0.2, "world", fontsize=11, ha="center")
    ax.plot([x, x], [0, y], ":", color=GREY)
    ax.plot([0, x], [y, y], ":", color=GREY)
    ax.text(x, -0.2, r"$x$", fontsize=13, ha="center")
    ax.text(-0.2, y, r"$y$", fontsize=13, va="center")
    c, s = math.cos(theta), math.sin(theta)
    body = np.array([[0.55, 0.35], [-0.55, 0.35], [-0.55, -0.35], [0.55, -0.35]])
    rotated = body @ np.array([[c, s], [-s, c]]) + (x, y)
    ax.add_patch(Polygon(rotated, closed=True, facecolor=BODY_FILL, edgecolor=BODY,
                         linewidth=1.5))
    _arrow(ax, (x, y), (x + 1.1 * c, y + 1.1 * s), BODY, label=r"$x_m$ (forward)",
           offset=(0.35, 0.12))
    _arrow(ax, (x, y), (x - 0.9 * s, y + 0.9 * c), BODY, label=r"$y_m$ (left)",
           offset=(-0.1, 0.18))
    ax.plot([x, x + 1.3], [y, y], "--", color=GREY, linewidth=1)
    _angle(ax, (x, y), 0.75, 0.0, theta, r"$\theta$")
    ax.text(x + 0.05, y - 0.22, "$(x, y)$", fontsize=12, ha="left", va="top", color=BODY)
    ax.set_xlim(-0.5, 4.3)
    ax.set_ylim(-0.45, 3.1)
    return _svg(fig)


def wheel() -> bytes:
    """A wheel at polar position (alpha, l) with its axle angle beta and rolling direction."""
    fig, ax = _figure(6.4, 4.8)
    alpha, length, beta = math.radians(35), 2.0, math.radians(60)
    psi = alpha + beta
    _arrow(ax, (0, 0), (2.6, 0), BODY, label=r"$x_m$", offset=(0.15, -0.15))
    _arrow(ax, (0, 0), (0, 2.0), BODY, label=r"$y_m$", offset=(-0.18, 0.08))
    centre = (length * math.cos(alpha), length * math.sin(alpha))
    ax.plot([0, centre[0]], [0, centre[1]], color="black", linewidth=1.2)
    ax.text(centre[0] / 2 - 0.08, centre[1] / 2 + 0.12, r"$l$", fontsize=13, ha="right")
    extension = (centre[0] + 0.9 * math.cos(alpha), centre[1] + 0.9 * math.sin(alpha))
    ax.plot([centre[0], extension[0]], [centre[1], extension[1]], "--", color=GREY,
            linewidth=1)
    _angle(ax, (0, 0), 0.7, 0.0, alpha, r"$\alpha$")
    roll, axle = _wheel(ax, centre, psi, length=0.6, width=0.2)
    _arrow(ax, centre, (centre[0] + 0.85 * axle[0], centre[1] + 0.85 * axle[1]), WHEEL,
           width=1.2, label="axle", offset=(0.0, 0.15))
    _angle(ax, centre, 0.55, alpha, psi, r"$\beta$", label_radius=0.75)
    _arrow(ax, centre, (centre[0] + 0.75 * roll[0], centre[1] + 0.75 * roll[1]), ROLL,
           label=r"$u > 0$", offset=(0.3, -0.05))
    ax.text(0.1, -0.45, r"axle at $\psi = \alpha + \beta$; $u > 0$ rolls along "
            r"$(\sin\psi, -\cos\psi)$", fontsize=11, ha="left")
    ax.set_xlim(-0.4, 3.4)
    ax.set_ylim(-0.6, 2.5)
    return _svg(fig)


def swedish() -> bytes:
    """A Swedish wheel: its bottom roller's axis is the rolling direction turned by gamma."""
    fig, ax = _figure(4.6, 4.2)
    psi = math.radians(90)  # axle along y_m: the wheel rolls along x_m
    roll, axle = _wheel(ax, (0, 0), psi, length=1.6, width=0.5)
    gamma = math.radians(45)
    roller = np.array([math.cos(gamma), math.sin(gamma)])  # roll is +x here
    for k in np.linspace(-0.6, 0.6, 5):
        c = np.array([k, 0.0])
        ax.plot(*np.transpose([c - 0.16 * roller, c + 0.16 * roller]), color=WHEEL,
                linewidth=4, solid_capstyle="round", alpha=0.55)
    _arrow(ax, (0, 0), (1.3 * roll[0], 1.3 * roll[1]), ROLL, label="rolling direction",
           offset=(0.2, -0.45))
    _arrow(ax, (0, 0), (1.1 * roller[0], 1.1 * roller[1]), ANGLE, label="roller axis",
           offset=(0.1, 0.15))
    _angle(ax, (0, 0), 0.7, 0.0, gamma, r"$\gamma$")
    _arrow(ax, (0, 0), (0, 0.9), WHEEL, width=1.0, label="axle", offset=(0, 0.15))
    ax.text(-1.2, -0.75, r"$\gamma = 0$: omniwheel; $\pm\pi/4$: mecanum", fontsize=11)
    ax.set_xlim(-1.3, 1.8)
    ax.set_ylim(-0.9, 1.2)
    return _svg(fig)


def misalignment() -> bytes:
    """The misalignment delta and a steering angle both turn the axle counter-clockwise."""
    fig, ax = _figure(6.2, 3.4)
    for centre, extra, label in (((0, 0), math.radians(12), r"$\delta$"),
                                 ((2.6, 0), math.radians(30), r"$s$")):
        psi = math.radians(90)
        _wheel(ax, centre, psi, length=0.8, width=0.25, color=GREY, linestyle="--",
               fill=False)
        roll, axle = _wheel(ax, centre, psi + extra, length=0.8, width=0.25)
        ax.plot([centre[0], centre[0]], [centre[1], centre[1] + 0.9], "--", color=GREY,
                linewidth=1)
        _arrow(ax, centre, (centre[0] + 0.9 * axle[0], centre[1] + 0.9 * axle[1]), WHEEL,
               width=1.2)
        _angle(ax, centre, 0.65, psi, psi + extra, label, label_radius=0.95)
        _arrow(ax, centre, (centre[0] + 0.8 * roll[0], centre[1] + 0.8 * roll[1]), ROLL)
    ax.text(-0.6, -0.75, r"misaligned: $\beta \to \beta + \delta$", fontsize=11)
    ax.text(2.0, -0.75, r"steered by $s$: $\psi = \alpha + \beta + s + \delta$", fontsize=11)
    ax.set_xlim(-0.8, 4.6)
    ax.set_ylim(-0.9, 1.3)
    return _svg(fig)


FIGURES = {"frames.svg": frames, "wheel.svg": wheel, "swedish.svg": swedish,
           "misalignment.svg": misalignment}
