"""The passive rollers of a Swedish wheel as the MJCF model builds them, and the speed they
give away by their geometry.

A wheel of radius R carries ``n`` rollers whose axes lie at rho = R - (roller radius) from the
hub axis, each turned by the roller angle gamma out of the wheel's plane and covering
``ROLLER_OVERLAP`` times its share of the circumference; each roller is a chain of
``ROLLER_SPHERES`` spheres with a barrel profile, so that every sphere touches the cylinder of
radius R. Hub frame: x along the rolling direction d, y the spin axis, z up; roller 0 at the
bottom.

Where a contact lies off the middle of the bottom roller (the wheel turned between two
rollers), that roller's axis is tilted and turned away from gamma: the wheel rolls at a
slightly different effective radius along each direction. ``rolling_ratio`` averages that
over one roller pitch; a mecanum wheel (gamma = 45 deg) moving sideways gives away 1.7 % with
12 rollers, an omni wheel (gamma = 0) rolling along d 0.04 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ROLLER_SPHERES", "ROLLER_OVERLAP", "Roller", "roller_geometry", "rolling_ratio"]

ROLLER_SPHERES = 5  # spheres per roller
ROLLER_OVERLAP = 1.15  # each roller covers 15 % more than its share of the circumference
_PITCH_SAMPLES = 400  # wheel angles per roller pitch that rolling_ratio averages over


@dataclass(frozen=True)
class Roller:
    """One roller in the hub frame: its centre (3,) m, its unit axis (3,), and its spheres'
    offsets along the axis (ROLLER_SPHERES,) m and radii (ROLLER_SPHERES,) m."""

    centre: np.ndarray
    axis: np.ndarray
    offsets: np.ndarray
    radii: np.ndarray


def roller_geometry(radius: float, gamma: float, rollers: int, roller_radius: float
                    ) -> list[Roller]:
    """The ``rollers`` rollers of a Swedish wheel of ``radius`` (m) and roller angle ``gamma``
    (rad) whose rollers' largest radius is ``roller_radius`` (m), roller 0 at the bottom."""
    rho = radius - roller_radius  # roller axes' distance from the hub axis
    cos_g, sin_g = math.cos(gamma), math.sin(gamma)
    half = ROLLER_OVERLAP * rho * math.tan(math.pi / rollers) / max(abs(cos_g), 1e-3)
    # keep the end spheres real: their centres stay inside the wheel's radius
    half = min(half, 0.95 * math.sqrt(max(radius**2 - rho**2, 0.0)) / max(abs(cos_g), 1e-3))
    offsets = np.linspace(-half, half, ROLLER_SPHERES)
    radii = radius - np.sqrt(rho**2 + (offsets * cos_g) ** 2)
    out = []
    for k in range(rollers):
        phi = 2 * math.pi * k / rollers
        centre = -rho * np.array([math.sin(phi), 0.0, math.cos(phi)])
        tangent = np.array([math.cos(phi), 0.0, -math.sin(phi)])
        out.append(Roller(centre, cos_g * tangent + sin_g * np.array([0.0, 1.0, 0.0]),
                          offsets, radii))
    return out


def rolling_ratio(radius: float, gamma: float, rollers: list[Roller],
                  direction: tuple[float, float]) -> float:
    """The mean, over one roller pitch of the wheel's angle, of the hub's speed along
    ``direction`` (a unit vector (along d, along the spin axis)) per wheel rate, over the
    ideal wheel's R cos(gamma) / (direction . a0), a0 the bottom roller's axis: 1 for a wheel
    without roller geometry. The rollers turn freely, so the contact's velocity vanishes along
    the axis a of the roller that touches (the lowest sphere at that angle): the hub moving at
    v along m with the wheel at rate w has (v m + w y x c) . a = 0, c the contact from the
    hub. Not defined (ValueError) for a direction the rollers leave free (m . a0 = 0)."""
    m = np.array([direction[0], direction[1], 0.0])
    a0 = rollers[0].axis
    if abs(m @ a0) < 1e-9:
        raise ValueError("the rollers leave this direction free: the wheel cannot drive it")
    nominal = radius * math.cos(gamma) / float(m @ a0)
    centres = np.concatenate([r.centre + r.offsets[:, None] * r.axis for r in rollers])
    radii = np.concatenate([r.radii for r in rollers])
    axes = np.repeat(np.array([r.axis for r in rollers]), [len(r.radii) for r in rollers], 0)
    pitch = 2 * math.pi / len(rollers)
    ratios = np.empty(_PITCH_SAMPLES)
    for i, angle in enumerate(np.arange(_PITCH_SAMPLES) * pitch / _PITCH_SAMPLES):
        c, s = math.cos(angle), math.sin(angle)
        turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about y by the angle
        low = int(np.argmin(centres @ turn[2] - radii))
        contact = turn @ centres[low] - np.array([0.0, 0.0, radii[low]])
        axis = turn @ axes[low]
        ratios[i] = -float(np.cross([0.0, 1.0, 0.0], contact) @ axis) / float(m @ axis)
    return float(np.mean(ratios) / nominal)
