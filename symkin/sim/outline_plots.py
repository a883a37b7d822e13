"""Robots drawn as the physics engine simulates them, from above: the outlines of their geoms
(chassis, wheels, rollers, supports; ``symkin.physics.outlines``) in the body frame, one panel
per robot, two per row."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from symkin.sim.figure_output import DPI, figure_fonts, new_figure, render_figure
from symkin.sim.footprints import body_frame_axes

__all__ = ["plot_outlines", "STYLE"]

# kind -> (face colour, edge colour, legend label)
STYLE = {"chassis": ("0.93", "0.3", "chassis (box)"),
         "wheel": ("0.35", "black", "wheel or hub"),
         "roller": ("#6baed6", "#08519c", "passive roller (its spheres)"),
         "support": ("#fdae6b", "#a63603", "frictionless support or castor ball")}

Outlines = Sequence[tuple[str, np.ndarray]]  # (kind of STYLE, polygon (N, 2) m)


def plot_outlines(title: str, robots: Sequence[tuple[str, Outlines]], fmt: str = "png"
                  ) -> bytes:
    """One panel per (subtitle, outlines): every polygon filled in its kind's colour, the
    body axes x_m, y_m at the origin, one legend for the kinds drawn; bytes in ``fmt``."""
    from matplotlib.patches import Patch, Polygon

    with figure_fonts():
        n = len(robots)
        cols = min(n, 2)
        rows = (n + cols - 1) // cols
        fig = new_figure(figsize=(4.2 * cols, 3.9 * rows + 0.4), dpi=DPI,
                         layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False)
        drawn: set[str] = set()
        for index, (ax, (subtitle, outlines)) in enumerate(zip(axes.flat, robots)):
            ax.set_gid(f"outline-{index}")
            for kind, polygon in outlines:
                face, edge, _ = STYLE[kind]
                ax.add_patch(Polygon(polygon, closed=True, facecolor=face, edgecolor=edge,
                                     linewidth=0.5, alpha=0.9 if kind != "chassis" else 1.0,
                                     zorder=1 + list(STYLE).index(kind)))
                drawn.add(kind)
            points = np.concatenate([p for _, p in outlines])
            lo, hi = points.min(axis=0), points.max(axis=0)
            centre, reach = (lo + hi) / 2, 0.6 * float(max(hi - lo))
            axis = 0.25 * float(max(hi - lo))
            for vector, name, colour in (((axis, 0.0), "x_m", "tab:red"),
                                         ((0.0, axis), "y_m", "tab:green")):
                ax.annotate("", xy=vector, xytext=(0.0, 0.0), zorder=8,
                            arrowprops={"arrowstyle": "-|>", "color": colour,
                                        "linewidth": 1.3, "shrinkA": 0, "shrinkB": 0})
                ax.annotate(name, xy=vector, xytext=(3, 3), textcoords="offset points",
                            color=colour, fontsize=8, zorder=8)
            body_frame_axes(ax, centre, reach)
            ax.set_title(subtitle)
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        fig.legend([Patch(facecolor=STYLE[k][0], edgecolor=STYLE[k][1]) for k in STYLE
                    if k in drawn], [STYLE[k][2] for k in STYLE if k in drawn],
                   loc="outside lower center", ncols=2)
        fig.suptitle(title)
        return render_figure(fig, fmt)
