"""The robot as MuJoCo simulates it, seen from above: every geom of a compiled MJCF model
(the floor left out) projected onto the ground plane, in the chassis' frame, for drawing
(Figure 12 of ``symkin paper``).

Each geom's surface is sampled (sphere and ellipsoid: points on the unit sphere scaled by its
semi-axes; capsule: two spheres; cylinder: its two rims; box: its corners), placed with the
geom's world pose at the model's initial state (``mj_forward`` at ``qpos0``), projected and
wrapped in its convex hull: the outline of a convex geom's shadow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symkin.targets.mjcf.readback import mujoco_module

__all__ = ["Outline", "top_view", "KINDS"]

KINDS = ("chassis", "wheel", "roller", "support")  # what an outline is, for its colour
_SAMPLES = 24  # points round a circle of the sampled surfaces


@dataclass(frozen=True)
class Outline:
    """A geom's shadow: ``kind`` (one of KINDS), ``polygon`` (N, 2) m in the chassis frame
    (x forward, y left), counter-clockwise."""

    kind: str
    polygon: np.ndarray


def _sphere_points() -> np.ndarray:
    """Points on the unit sphere (a latitude-longitude grid), (M, 3)."""
    lat = np.linspace(-np.pi / 2, np.pi / 2, _SAMPLES // 2 + 1)
    lon = np.linspace(0.0, 2 * np.pi, _SAMPLES, endpoint=False)
    la, lo = np.meshgrid(lat, lon)
    return np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)],
                    axis=-1).reshape(-1, 3)


def _local_points(kind: int, size: np.ndarray) -> np.ndarray | None:
    """Surface points (M, 3) of a geom in its own frame, or None for a kind not drawn."""
    geom = mujoco_module().mjtGeom
    sphere = _sphere_points()
    if kind == geom.mjGEOM_SPHERE:
        return size[0] * sphere
    if kind == geom.mjGEOM_ELLIPSOID:
        return sphere * size[:3]
    if kind == geom.mjGEOM_CAPSULE:
        ends = np.array([[0.0, 0.0, -size[1]], [0.0, 0.0, size[1]]])
        return np.concatenate([size[0] * sphere + end for end in ends])
    if kind == geom.mjGEOM_CYLINDER:
        angle = np.linspace(0.0, 2 * np.pi, _SAMPLES, endpoint=False)
        rim = np.stack([size[0] * np.cos(angle), size[0] * np.sin(angle),
                        np.zeros_like(angle)], axis=-1)
        return np.concatenate([rim + [0.0, 0.0, -size[1]], rim + [0.0, 0.0, size[1]]])
    if kind == geom.mjGEOM_BOX:
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
        return signs * size[:3]
    return None


def _hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (K, 2) of points (M, 2), counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) < 3:
        return np.array(pts)

    def half(sequence):
        chain: list[tuple[float, float]] = []
        for p in sequence:
            while len(chain) >= 2 and ((chain[-1][0] - chain[-2][0]) * (p[1] - chain[-2][1])
                                       - (chain[-1][1] - chain[-2][1]) * (p[0] - chain[-2][0])
                                       ) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def _kind(mujoco, mj, geom: int, chassis: int) -> str:
    name = mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_GEOM, geom) or ""
    body = mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, int(mj.geom_bodyid[geom])) or ""
    if name == "chassis":
        return "chassis"
    if body.startswith("roller"):
        return "roller"
    if int(mj.geom_bodyid[geom]) == chassis:  # a ball of the chassis: support or castor
        return "support"
    return "wheel"


def top_view(xml: str) -> list[Outline]:
    """The outlines of every geom of the MJCF model ``xml`` but the floor, chassis first."""
    mujoco = mujoco_module()
    mj = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    chassis = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "chassis")
    origin = data.xpos[chassis, :2]
    frame = data.xmat[chassis].reshape(3, 3)[:2, :2]  # the chassis' yaw (level at qpos0)
    found = []
    for g in range(mj.ngeom):
        if int(mj.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        local = _local_points(int(mj.geom_type[g]), mj.geom_size[g])
        if local is None:
            continue
        world = local @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        body = (world[:, :2] - origin) @ frame  # into the chassis frame
        found.append(Outline(_kind(mujoco, mj, g, chassis), _hull(body)))
    return sorted(found, key=lambda o: KINDS.index(o.kind))
