"""Castor-like bodies on ``fixed`` joints: balls, skids, pucks and wheels that cannot turn.

Every leaf link on a fixed joint whose collision (else visual) shape is a sphere, box or
cylinder gets a decision line. It is a castor (a support, no constraint in the model) when its
lowest point touches the wheels' ground plane (within ``touch``): a sphere of any size (a
ball castor), a box at most ``SKID`` across (a skid; a larger one is a bumper or a skirt), a
cylinder (a puck, or a castor wheel drawn without its swivel; a wheel-shaped one may be a
drive wheel declared ``fixed`` by mistake, which the line says). One that does not touch is
named with its height when its name says castor, caster, ball or skid.
"""

from __future__ import annotations

import re

import numpy as np

from symkin.urdf.found import FoundWheel
from symkin.urdf.tree import Joint, UrdfTree, shape_of
from symkin.wheels import WheelType

__all__ = ["fixed_castors", "fixed_wheel_bottoms", "SKID", "touch"]

SKID = 0.3  # m: a ground-touching box wider than this is a bumper, not a skid
_CASTOR_WORDS = re.compile(r"cast[eo]r|ball|skid|caster|support", re.IGNORECASE)


def touch(radius: float) -> float:
    """How far (m) above the ground plane a round part may end and still touch it: links are
    drawn to a few millimetres, and tyres flatten."""
    return max(0.01, 0.25 * radius)


def _bottom(rotation: np.ndarray, center: np.ndarray, shape) -> tuple[float, float, float]:
    """(lowest z, horizontal extent, height of the centre above the lowest point), m."""
    if shape.kind == "sphere":
        return float(center[2] - shape.radius), 2 * shape.radius, shape.radius
    if shape.kind == "box":
        half = np.array(shape.size) / 2
    else:  # a cylinder: its bounding box in its own frame
        half = np.array([shape.radius, shape.radius, shape.length / 2])
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-1, 1)]) * half
    points = (rotation @ shape.rotation @ corners.T).T + center
    if shape.kind == "cylinder":  # the lowest point of the round side, not of the box
        axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
        low = center[2] - shape.radius * float(np.sqrt(max(0.0, 1 - axis[2] ** 2))) \
            - shape.length / 2 * abs(float(axis[2]))
        points[:, 2] = np.maximum(points[:, 2], low)
    bottom = float(points[:, 2].min())
    extent = float(max(np.ptp(points[:, 0]), np.ptp(points[:, 1])))
    return bottom, extent, max(float(center[2]) - bottom, 1e-3)


def _fixed_leaves(tree: UrdfTree, joints: list[Joint]):
    """(joint, shape) of each leaf link on a fixed joint with a sphere, box or cylinder."""
    for joint in joints:
        if joint.type != "fixed" or tree.children.get(joint.child):
            continue
        shape, _ = shape_of(tree, joint.child, ("sphere", "box", "cylinder"))
        if shape is not None:
            yield joint, shape


def fixed_wheel_bottoms(tree: UrdfTree, joints: list[Joint], base: str) -> list[float]:
    """The lowest points (z, m) of wheel-shaped links on fixed joints (cylinders about a
    horizontal axis): a drive wheel declared fixed still stands on the ground."""
    out = []
    for joint, shape in _fixed_leaves(tree, joints):
        rotation, position = tree.pose(joint.child, base)
        axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
        if shape.kind == "cylinder" and abs(float(axis[2])) < 0.5:
            out.append(_bottom(rotation, position + rotation @ shape.xyz, shape)[0])
    return out


def fixed_castors(tree: UrdfTree, joints: list[Joint], base: str, ground: float,
                  notes: list[str]) -> list[FoundWheel]:
    """The castors on fixed joints (see the module docstring), with a note for every
    castor-like body."""
    out = []
    for joint, shape in _fixed_leaves(tree, joints):
        rotation, position = tree.pose(joint.child, base)
        center = position + rotation @ shape.xyz
        bottom, extent, radius = _bottom(rotation, center, shape)
        height = bottom - ground
        what = f"joint {joint.name}: link {joint.child}, a {shape.kind} on a fixed joint"
        if abs(height) > touch(radius):
            if _CASTOR_WORDS.search(joint.child) or _CASTOR_WORDS.search(joint.name):
                notes.append(f"{what}, {height:.3g} m above the ground the wheels touch: not "
                             "a castor")
            continue
        if shape.kind == "box" and extent > SKID:
            notes.append(f"{what}, touching the ground but {extent:.3g} m across (a bumper "
                         f"or skirt; skids are at most {SKID:g} m): not a castor")
            continue
        axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
        wheel_like = shape.kind == "cylinder" and abs(float(axis[2])) < 0.5
        hint = (" (a wheel on a fixed joint: if it is a drive wheel, make its joint "
                "continuous)") if wheel_like and not _CASTOR_WORDS.search(joint.child) else ""
        out.append(FoundWheel(joint.name, WheelType.CASTOR, None, center, float(radius), 0.0,
                              0.0, joint.index, why="a castor on a fixed joint"))
        notes.append(f"{what}, {extent:.3g} m across, touching the ground: a castor (a "
                     f"support, no constraint){hint}")
    return out
