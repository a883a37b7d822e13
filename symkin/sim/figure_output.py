"""Figures as file contents: the formats (PNG, PDF, SVG, named by a file's suffix), the fonts
every figure is built and saved with, a matplotlib Figure outside pyplot (no global state),
and bytes that carry no date and no random identifiers: the same figure gives the same bytes
on every run (with the same matplotlib and fonts). Used by the study's plots and the
calibration's residual figure."""

from __future__ import annotations

import io
from pathlib import Path

from symkin import __version__
from symkin.errors import SymkinError

__all__ = ["FORMATS", "DPI", "figure_format", "new_figure", "figure_fonts", "render_figure"]

FORMATS = ("png", "pdf", "svg")
_CREATOR = f"symkin {__version__}"
_METADATA = {  # fixed creator, no creation date
    "png": {"Software": _CREATOR},
    "pdf": {"Creator": _CREATOR, "Producer": _CREATOR, "CreationDate": None},
    "svg": {"Creator": _CREATOR, "Date": None},
}
DPI = 120
_FONT = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "xtick.labelsize": 8,
         "ytick.labelsize": 8, "legend.fontsize": 7.5, "figure.titlesize": 11,
         "svg.hashsalt": "symkin"}  # fixed ids in SVG


def figure_format(path: str | Path, option: str = "--plot") -> str:
    """The figure format ("png", "pdf" or "svg") that the suffix of ``path`` names; any other
    suffix is refused (SymkinError naming ``option`` and the path)."""
    suffix = Path(path).suffix
    if suffix.lower().lstrip(".") not in FORMATS:
        raise SymkinError(f"{option} {path}: unsupported figure format {suffix!r} (use .png, "
                          ".pdf or .svg)")
    return suffix.lower().lstrip(".")


def new_figure(**kwargs):
    """A matplotlib Figure outside pyplot (no global state, nothing to close); call inside
    ``figure_fonts()``, which sets the sizes its texts are created with."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def figure_fonts():
    """The context the figures are built and saved in: font sizes, fixed SVG ids."""
    import matplotlib

    return matplotlib.rc_context(_FONT)


def render_figure(fig, fmt: str) -> bytes:
    """The figure's file contents in ``fmt`` (see FORMATS), reproducible byte for byte."""
    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {FORMATS}, got {fmt!r}")
    buffer = io.BytesIO()
    with figure_fonts():
        fig.savefig(buffer, format=fmt, metadata=_METADATA[fmt], dpi=DPI)
    return buffer.getvalue()
