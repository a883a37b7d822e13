"""Numbers as the report writes them: fixed digits, significant digits, poses, shares."""

from __future__ import annotations

import math

import numpy as np


def fixed(value: float) -> str:
    """A value to 4 decimals, without a negative zero."""
    text = f"{value:.4f}"
    return "0.0000" if text == "-0.0000" else text


def vector(values: np.ndarray) -> str:
    """Values (n,) as "(a, b, ...)", each in ``g`` format."""
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def short(value: float) -> str:
    """A value to 4 significant digits, without a negative zero."""
    text = f"{value:.4g}"
    return "0" if text == "-0" else text


def pose_text(q: np.ndarray) -> str:
    """(x, y, theta) as text: m, m, and theta in deg, to 1e-9 (rounding: 1e-16 is 0)."""
    x, y, theta = (round(float(v), 9) for v in (q[0], q[1], math.degrees(q[2])))
    return f"(x, y, theta) = ({short(x)} m, {short(y)} m, {short(theta)} deg)"


def metres(value: float) -> str:
    """A length to 4 significant digits, rounded to 1e-9 m (rounding noise is 0)."""
    return short(round(float(value), 9))


def share(value: float | None) -> str:
    """A share explained (1: all of it) to 2 decimals, "-" for none."""
    return "-" if value is None else f"{value:.2f}"
