"""The sensitivity figure: how far each physics setting moves each physics number (one bar per
setting from its smallest to its largest relative change), and how the error grows with the
size of a misalignment, measured and predicted."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from symkin.sim.figure_output import DPI, figure_fonts, new_figure, render_figure

__all__ = ["plot_sensitivity"]

_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
_MARKERS = ("o", "s", "^", "D")


def plot_sensitivity(title: str, cases: Sequence[tuple[str, Mapping[str, tuple[float, float]]]],
                     settings: Sequence[str],
                     growth: Mapping[str, Mapping[str, Sequence[float]]],
                     sizes: Sequence[float], fmt: str = "png") -> bytes:
    """Left: for every case (label, {setting: (lowest, highest) relative change of its
    RMSE, in %}), a bar per setting of ``settings`` it was varied in. Right: RMSE [m] against
    the misalignment size ``sizes`` [deg], one line per (kind, source) of ``growth`` (kind ->
    source -> RMSE per size), log-log."""
    from matplotlib.ticker import NullLocator

    with figure_fonts():
        rows = sum(len(changes) for _, changes in cases) + len(cases)
        fig = new_figure(figsize=(11.0, max(4.0, 0.18 * rows + 1.2)), dpi=DPI,
                         layout="constrained")
        left, right = fig.subplots(1, 2, width_ratios=(1.6, 1.0))
        y, ticks, labels = 0.0, [], []
        for label, changes in cases:
            for k, setting in enumerate(settings):
                if setting not in changes:
                    continue
                lo, hi = changes[setting]
                left.barh(y, max(hi - lo, 0.05), left=lo, height=0.8,
                          color=_COLOURS[k % len(_COLOURS)], label=setting)
                y -= 1.0
            ticks.append(y + 0.5 + len(changes) / 2)
            labels.append(label)
            y -= 1.0
        left.axvline(0.0, color="black", linewidth=0.8)
        left.set_yticks(ticks, labels)
        left.set_xlabel("change of the position RMSE [%]")
        left.set_title("one setting changed at a time")
        handles, names = left.get_legend_handles_labels()
        unique = dict(zip(names, handles))  # one entry per setting
        left.legend(unique.values(), unique.keys(), loc="upper left",
                    bbox_to_anchor=(1.0, 1.0), frameon=False)
        for i, (kind, sources) in enumerate(growth.items()):
            for j, (source, values) in enumerate(sources.items()):
                right.plot(sizes, values, color=_COLOURS[i], marker=_MARKERS[j % 4],
                           linestyle=("-", "--", ":")[j % 3], label=f"{kind}, {source}")
        right.set_xscale("log")
        right.set_yscale("log")
        right.set_xticks(list(sizes), [f"{v:g}" for v in sizes])
        right.xaxis.set_minor_locator(NullLocator())
        right.set_xlabel("misalignment [deg]")
        right.set_ylabel("position RMSE [m]")
        right.set_title("misalignment size")
        right.legend(loc="upper left", frameon=False)
        right.grid(True, which="both", alpha=0.3)
        fig.suptitle(title)
        return render_figure(fig, fmt)
