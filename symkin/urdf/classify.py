"""Which URDF joints are wheels, steering joints and castors, and their planar geometry.

Rules (each decision is recorded as a note that the imported description carries):

* **wheel**: a ``continuous`` or ``revolute`` joint whose axis is horizontal in the base frame
  (within ``HORIZONTAL``) and whose child link has a cylinder coaxial with the axis, or a
  sphere, as collision (visual if it has no collision shape); its radius is that shape's.
* **wheel without a spin joint**: a vertical-axis joint whose child link is itself a
  cylinder about a horizontal axis (a car's front wheel in the ros2_control demos): a steered
  wheel (or a castor) that no joint spins, so it cannot be driven.
* **steering joint, castor swivel** (``steering``): a joint about the vertical axis (within
  ``HORIZONTAL`` of it) with a wheel below it; ``<mimic>`` couples steering joints.
* **castor on a fixed joint** (``castors``): a ball, skid or puck touching the ground.
  Castors add no constraint to the model.
* **virtual wheels** (``virtual``): wheels that touch nothing and that real wheels follow
  through ``<mimic>``; the model is the robot the file commands.
* **driven, rollers, order** (``inputs``); what the user is told (``account``).

Geometry at joint positions 0: a wheel's contact point lies below its centre; its rolling
direction psi (the way the centre moves for a positive joint speed) is the direction of
axis x z. psi is split into a nominal direction, the nearest body axis (within ``AXLE``) or else
the nearest multiple of 15 degrees, and the rest, which is the wheel's yaw misalignment delta
unless it is below ``ROUNDING``. Written rpy angles within ``ROUNDING`` of a multiple of 15
degrees were made exact when the tree was read (``1.57`` for pi/2). A tilt of the axis beyond
``ROUNDING`` (camber) is reported with its angle: the planar model leaves it out. The ground
plane is the wheels' lowest points; a round link on a horizontal joint above it is not a wheel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from symkin.errors import SymkinError
from symkin.urdf import account, inputs
from symkin.urdf.castors import fixed_castors, fixed_wheel_bottoms, touch
from symkin.urdf.found import Classified, FoundWheel, deg
from symkin.urdf.steering import (
    actuated_through_mimic,
    couple,
    mimic_line,
    place_offset_wheels,
    steer,
    vertical_above,
)
from symkin.urdf.tree import ROUNDING, STEP, Geometry, Joint, UrdfTree, shape_of
from symkin.urdf.virtual import split_virtual
from symkin.wheels import WheelType

__all__ = ["FoundWheel", "Classified", "classify", "HORIZONTAL", "AXLE"]

HORIZONTAL = math.radians(30)  # an axis this close to the ground plane is a wheel axis
AXLE = math.radians(10)  # a wheel rolling this close to a body axis is misaligned from it
COAXIAL = math.cos(math.radians(5))
MIN_SPINLESS_RADIUS = 0.01  # m: a wheel that is its steering joint's child is at least this


@dataclass
class _Candidate:
    """A joint that turns a round link about a horizontal axis: a wheel's spin joint, or the
    vertical joint of a wheel that has none (``spinless``)."""

    joint: Joint
    shape: Geometry
    where: str  # collision | visual
    tilt: float  # rad, of the spin axis from the ground plane
    axis: np.ndarray  # the spin axis in the base frame
    center: np.ndarray  # m, base frame
    spinless: bool = False


def _frame(tree: UrdfTree, joint: Joint, base: str) -> tuple[np.ndarray, np.ndarray]:
    """The joint's frame (= its child link's at position 0) in the base frame."""
    return tree.pose(joint.child, base)


def _nominal_direction(angle: float) -> tuple[float, float]:
    """(nominal direction, the rest): the nearest body axis (a multiple of 90 deg) if it is
    within AXLE (a toed wheel is misaligned from the axle), else the nearest multiple of STEP
    (omniwheels on a circle roll at 30, 60, ... deg)."""
    for step in (math.pi / 2, STEP):
        nominal = math.remainder(round(angle / step) * step, 2 * math.pi)
        rest = math.remainder(angle - nominal, 2 * math.pi)
        if abs(rest) <= AXLE:
            break
    return nominal, rest


def _ancestors(tree: UrdfTree, link: str, base: str) -> list[Joint]:
    """The joints from ``link`` up to ``base`` (or to the root, if ``base`` is not above it:
    the joints between the base and the root are those of the chassis)."""
    out = []
    while link not in (base, tree.root):
        joint = tree.parent_joint[link]
        out.append(joint)
        link = joint.parent
    return out


def _choose_base(tree: UrdfTree, base: str | None, notes: list[str]) -> str:
    if base is not None:
        if base not in tree.links:
            raise SymkinError(f"--base {base}: no such link (links: "
                              f"{account.listed(list(tree.links))})")
        notes.append(f"base frame: link {base} (--base; x forward, y left, z up)")
        return base
    link = tree.root
    # a world or odom link on a floating or planar joint is not the robot's body
    children = tree.children.get(link, [])
    if len(children) == 1 and children[0].type in ("floating", "planar"):
        notes.append(f"base frame: link {children[0].child} (the root {link} holds it by a "
                     f"{children[0].type} joint)")
        return children[0].child
    notes.append(f"base frame: the root link {link} (x forward, y left, z up)")
    return link


def _spin_candidates(tree: UrdfTree, joints: list[Joint], frames: dict, axes: dict,
                     skipped: list[str], notes: list[str]) -> list[_Candidate]:
    """Horizontal spin axes with a round child (a cylinder coaxial with the axis, or a
    sphere)."""
    out = []
    for joint in joints:
        if joint.type not in ("continuous", "revolute"):
            continue
        axis = axes[joint.name]
        tilt = math.asin(min(1.0, abs(float(axis[2]))))
        tilt = 0.0 if tilt < 1e-12 else tilt  # what composing exact rotations leaves
        if tilt > HORIZONTAL:
            continue
        shape, where = shape_of(tree, joint.child, ("cylinder", "sphere"))
        if shape is None:
            notes.append(f"joint {joint.name}: turns about a horizontal axis but link "
                         f"{joint.child} has no cylinder or sphere {where} shape: not a wheel")
            skipped.append(f"{joint.name} (link {joint.child} has no cylinder or sphere "
                           f"{where} shape: not a wheel)")
            continue
        rotation, position = frames[joint.name]
        if shape.kind == "cylinder":
            cylinder_axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
            if abs(float(cylinder_axis @ axis)) < COAXIAL:
                notes.append(f"joint {joint.name}: the cylinder of link {joint.child} is not "
                             "coaxial with the joint axis: not a wheel")
                skipped.append(f"{joint.name} (its cylinder is not coaxial with its axis)")
                continue
        # on the axis, at the shape's centre
        center = position + float((rotation @ shape.xyz) @ axis) * axis
        out.append(_Candidate(joint, shape, where, tilt, axis, center))
    return out


def _spinless_candidates(tree: UrdfTree, joints: list[Joint], frames: dict, axes: dict,
                         spun: set[str], base: str) -> list[_Candidate]:
    """Vertical-axis joints whose child link is a cylinder about a horizontal axis, with no
    spin joint below: a wheel steered (or swivelled) by the joint, spun by none."""
    out = []
    for joint in joints:
        if joint.type not in ("continuous", "revolute"):
            continue
        if math.acos(min(1.0, abs(float(axes[joint.name][2])))) > HORIZONTAL:
            continue
        if any(j.name in spun for j in tree.subtree(joint.child)):
            continue
        shape, where = shape_of(tree, joint.child, ("cylinder",))
        if shape is None or shape.radius < MIN_SPINLESS_RADIUS:
            continue  # a knuckle or hinge pin drawn as a cylinder is not the wheel
        rotation, position = tree.pose(joint.child, base)
        axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
        tilt = math.asin(min(1.0, abs(float(axis[2]))))
        tilt = 0.0 if tilt < 1e-12 else tilt
        if tilt > HORIZONTAL:
            continue  # a puck on a turntable, not a wheel
        # no joint spins it: orient the axis so that it rolls forward (or to the left)
        rolling = np.cross(axis, [0.0, 0.0, 1.0])
        if rolling[0] < -1e-9 or (abs(rolling[0]) <= 1e-9 and rolling[1] < 0):
            axis = -axis
        out.append(_Candidate(joint, shape, where, tilt, axis, position + rotation @ shape.xyz,
                              spinless=True))
    return out


def _wheel(tree: UrdfTree, c: _Candidate, rounded: dict[str, list[str]], notes: list[str],
           warnings: list[str]) -> FoundWheel:
    """The wheel of candidate ``c`` (rolling direction split into nominal and misalignment)."""
    name = c.joint.name
    horizontal = np.array([c.axis[0], c.axis[1], 0.0])
    horizontal /= np.linalg.norm(horizontal)
    rolling = np.cross(horizontal, [0.0, 0.0, 1.0])
    direction = math.atan2(float(rolling[1]), float(rolling[0]))
    psi, rest = _nominal_direction(direction)
    if abs(rest) <= ROUNDING:
        if abs(rest) > 1e-12:
            rounded.setdefault(f"rolling directions off by {deg(rest)}", []).append(name)
        rest = 0.0
    if c.tilt > ROUNDING:
        warnings.append(f"joint {name}: the wheel axis is tilted {deg(c.tilt)} from "
                        "the ground plane (camber): the planar model leaves it out")
    elif c.tilt:
        rounded.setdefault(f"axes tilted {deg(c.tilt)}", []).append(name)
    wheel = FoundWheel(name, WheelType.FIXED, None if c.spinless else name, c.center,
                       c.shape.radius, psi, rest, c.joint.index,
                       spin_velocity=None if c.spinless else c.joint.velocity)
    if rest:
        notes.append(f"joint {name}: rolls {deg(rest)} off {deg(psi)}: kept as "
                     f"the misalignment delta = {rest:.9g} rad")
    if c.spinless:
        notes.append(f"joint {name}: turns link {c.joint.child}, a wheel with no spin joint "
                     "(it cannot be driven)")
    return wheel


def _between(tree: UrdfTree, c: _Candidate, base: str, axes: dict, notes: list[str],
             warnings: list[str]) -> list[Joint]:
    """The vertical-axis joints that steer or swivel the wheel; the other moving joints
    between it and the base are taken at position 0 (a planar or floating one refused)."""
    above = _ancestors(tree, c.joint.parent, base)
    vertical, others = vertical_above(tree, above, axes, HORIZONTAL)
    if c.spinless:
        vertical = [c.joint] + vertical
    for other in others:
        if other.type in ("planar", "floating"):
            raise SymkinError(f"joint {other.name}: a {other.type} joint between the base and "
                              f"wheel {c.joint.name}: the wheel would move freely on the "
                              "chassis; symkin models wheels on rigid, revolute or prismatic "
                              "mounts (or give --base the link below it)")
        notes.append(f"joint {other.name} ({other.type}) between the base and wheel "
                     f"{c.joint.name}: taken at position 0")
        if other.mimic is not None:
            warnings.append(f"joint {other.name}: a mimic of {other.mimic.joint} between "
                            f"the base and wheel {c.joint.name}: taken at position 0")
    return vertical


def _stray_mimics(tree: UrdfTree, wheels: list[FoundWheel], left_out: set[str],
                  warnings: list[str]) -> None:
    """A <mimic> on a wheel's spin joint that follows no spin joint, or on a joint that is
    neither a wheel's nor between a wheel and the base, is named."""
    spin = {w.joint for w in wheels if w.joint} | left_out
    steering = {w.steer_joint for w in wheels if w.steer_joint} | left_out
    for joint in tree.joints.values():
        if joint.mimic is None or joint.name in left_out:
            continue
        head = mimic_line(tree, joint.name)[0]
        # (a steering joint that follows no steering joint: steering.couple names it)
        if joint.name in spin and head not in spin:
            warnings.append(f"joint {joint.name}: a wheel's spin joint that mimics "
                            f"{head}, which spins no wheel: its mimic is left out")
        elif joint.name not in spin | steering and head in spin | steering:
            warnings.append(f"joint {joint.name}: mimics wheel joint {head} but turns no "
                            "wheel: left out")


def classify(tree: UrdfTree, *, base: str | None = None,
             swedish: Mapping[str, str] | None = None, driven: Sequence[str] | None = None,
             order: Sequence[str] | None = None, steered: Sequence[str] = (),
             castors: Sequence[str] = ()) -> Classified:
    """Find the wheels of ``tree`` (see the module docstring); ``swedish``: joint (or "*" for
    the mecanum X pattern on every wheel) -> roller angle text; ``driven``: the driven wheel
    joints; ``order``: the wheels' joints in the order of u; ``steered``/``castors``: vertical
    joints the user says steer their wheel / swivel a castor."""
    notes: list[str] = []
    warnings: list[str] = []
    skipped: list[str] = []
    base = _choose_base(tree, base, notes)
    notes += tree.notes
    unmatched = account.unmatched_names(tree, warnings)
    joints = list(tree.joints.values())  # every joint: the base need not be the root
    frames = {joint.name: _frame(tree, joint, base) for joint in joints}
    axes = {name: rotation @ tree.joints[name].axis for name, (rotation, _) in frames.items()}

    candidates = _spin_candidates(tree, joints, frames, axes, skipped, notes)
    spun = {c.joint.name for c in candidates}
    candidates += _spinless_candidates(tree, joints, frames, axes, spun, base)
    if not candidates:
        hint = f" (skipped: {account.listed(skipped)}; a wheel drawn as a mesh needs a " \
            "collision cylinder)" if skipped else ""
        raise SymkinError(f"no wheel found: no continuous or revolute joint turns about a "
                          f"horizontal axis with a cylinder or sphere below it{hint}")
    # the ground plane: the wheels' lowest points; a round link on a horizontal joint above it
    # (an arm's shoulder, a spinning sensor) is not a wheel
    ground = min([c.center[2] - c.shape.radius for c in candidates]
                 + fixed_wheel_bottoms(tree, joints, base))
    touching = []
    for c in candidates:
        height = c.center[2] - c.shape.radius - ground
        if height > touch(c.shape.radius):
            notes.append(f"joint {c.joint.name}: turns about a horizontal axis with a "
                         f"{c.shape.kind}, but {height:.3g} m above the ground the wheels "
                         "touch: not a wheel")
            skipped.append(f"{c.joint.name} ({height:.3g} m above the ground)")
            warnings.append(f"joint {c.joint.name}: a round link on a horizontal axis "
                            f"{height:.3g} m above the ground, not taken as a wheel")
            continue
        touching.append(c)

    wheels: list[FoundWheel] = []
    rounded: dict[str, list[str]] = {}  # what rounding of the written rpy did, to which joints
    swivels: set[str] = set()  # the vertical-axis joints above wheels
    actuated = actuated_through_mimic(tree)
    # each wheel's decisions and warnings, kept if the wheel is in the model
    own: dict[str, tuple[list[str], list[str]]] = {}
    for c in sorted(touching, key=lambda c: c.joint.index):
        mine, warned = own.setdefault(c.joint.name, ([], []))
        wheel = _wheel(tree, c, rounded, mine, warned)
        vertical = _between(tree, c, base, axes, mine, warned)
        joint = steer(tree, wheel, vertical, base, axes, (steered, castors), actuated, mine,
                      warned)
        if joint is not None:
            swivels.add(joint)
        wheels.append(wheel)
    for option, names in (("--steered", steered), ("--castor", castors)):
        for name in names:
            if name not in swivels:
                raise SymkinError(f"{option} {name}: not a vertical-axis joint above a wheel "
                                  f"(those are: {account.listed(sorted(swivels)) or 'none'})")
    notes[1:1] = [f"rpy {what} (written rounded, as 1.57 for pi/2): {', '.join(where)}"
                  for what, where in tree.rounded.items()]
    notes[1:1] = [f"joints {', '.join(names)}: {what} (rounding of the written rpy), taken "
                  "as exact" for what, names in rounded.items()]
    placed: list[str] = []
    place_offset_wheels(wheels, placed)
    for w in wheels:  # each wheel's placement line goes with its own warnings
        own[w.name][1].extend(line for line in placed if line.startswith(
            f"joint {w.joint or w.name}: "))
    account.sides(wheels, warnings)
    with_collision = {c.joint.name for c in touching if c.where == "collision"}
    kept, virtual = split_virtual(tree, wheels, with_collision, notes)
    # the model's wheels' own decisions (a left-out wheel's would only confuse)
    notes += [n for w in kept for n in own[w.name][0]]
    warnings += [n for w in kept for n in own[w.name][1]]
    left_out = {j for w in wheels if w not in kept
                for j in (w.joint, w.steer_joint, w.swivel_joint) if j}
    wheels = kept
    inputs_ = couple(tree, wheels, virtual, notes, warnings)
    _stray_mimics(tree, wheels, left_out, warnings)
    wheels += fixed_castors(tree, joints, base, ground, notes)
    inputs.drive(tree, wheels, driven, notes)
    inputs.rollers(wheels, swedish or {}, notes)
    account.swedish_hint(tree, wheels, bool(swedish), warnings)
    account.require_determined(wheels, unmatched, skipped)
    wheels = inputs.order(wheels, order, notes)
    return Classified(base, wheels, notes, warnings, inputs_)
