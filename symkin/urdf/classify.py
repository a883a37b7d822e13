"""Which URDF joints are wheels, steering joints and castors, and their planar geometry.

Rules (each decision is recorded as a note that the imported description carries):

* **wheel**: a ``continuous`` or ``revolute`` joint whose axis is horizontal in the base frame
  (within ``HORIZONTAL``) and whose child link has a cylinder coaxial with the axis, or a
  sphere, as collision (visual if it has no collision shape); its radius is that shape's.
* **steering joint**: a joint about the vertical axis (within ``HORIZONTAL`` of it) with a
  wheel below it: a ``revolute`` one (its limits are the steering limit) or a ``continuous``
  one the file actuates (ros2_control command interface or transmission).
* **castor**: a wheel below an unactuated vertical-axis joint (a swivel; its offset is the
  horizontal distance from the swivel axis to the wheel), or a leaf link on a ``fixed`` joint
  whose sphere or box collision touches the wheels' ground plane (a ball or a skid). Castors
  add no constraint to the model.
* **driven**: the wheels whose joints the file actuates; every wheel if the file says
  nothing about actuation; ``--driven`` chooses.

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
from dataclasses import dataclass, field

import numpy as np

from symkin.errors import SymkinError
from symkin.urdf.tree import ROUNDING, STEP, Geometry, Joint, UrdfTree
from symkin.wheels import WheelKind, WheelType, kind_of

__all__ = ["FoundWheel", "Classified", "classify", "HORIZONTAL", "AXLE"]

HORIZONTAL = math.radians(30)  # an axis this close to the ground plane is a wheel axis
AXLE = math.radians(10)  # a wheel rolling this close to a body axis is misaligned from it
COAXIAL = math.cos(math.radians(5))
STEER_OFFSET = 1e-3  # m: a wheel farther than this from its steering axis is reported


@dataclass
class FoundWheel:
    """A wheel of the imported robot, in the base frame (m, rad)."""

    name: str  # the URDF joint: its spin joint, or a ball castor's fixed joint
    type: WheelType
    joint: str | None  # the spin joint (None: a castor on a fixed joint)
    center: np.ndarray
    radius: float
    psi: float  # nominal rolling direction, a multiple of STEP
    misalignment: float  # rolling direction - psi
    index: int  # document position of its joint
    driven: bool = False
    steer_joint: str | None = None
    steer_sign: int = 1  # +1: the steering joint turns about +z (counter-clockwise)
    steer_limit: float | None = None
    castor_offset: float = 0.0
    gamma: str | None = None  # roller angle (description grammar), Swedish wheels

    @property
    def kind(self) -> WheelKind:
        return kind_of(self.type)


@dataclass
class Classified:
    """The wheels found, in the order of u, and what the importer decided and warns about."""

    base: str
    wheels: list[FoundWheel]
    notes: list[str] = field(default_factory=list)  # every decision, for the description
    warnings: list[str] = field(default_factory=list)  # what the user must know


def _deg(angle: float) -> str:
    return f"{math.degrees(angle):.3g} deg"


def _frame(tree: UrdfTree, joint: Joint, base: str) -> tuple[np.ndarray, np.ndarray]:
    """The joint's frame (= its child link's at position 0) in the base frame."""
    return tree.pose(joint.child, base)


def _shape(tree: UrdfTree, link: str, kinds: tuple[str, ...]) -> tuple[Geometry | None, str]:
    found = tree.links[link]
    for where, shapes in (("collision", found.collisions), ("visual", found.visuals)):
        for g in shapes:
            if g.kind in kinds:
                return g, where
        if shapes:  # a collision shape of another kind decides: the visual is not asked
            return None, where
    return None, "none"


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
                              f"{', '.join(list(tree.links)[:8])}...)")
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
    base = _choose_base(tree, base, notes)
    joints = list(tree.joints.values())  # every joint: the base need not be the root
    frames = {joint.name: _frame(tree, joint, base) for joint in joints}
    axes = {name: rotation @ tree.joints[name].axis for name, (rotation, _) in frames.items()}

    # wheels: horizontal spin axes with a round child
    candidates: list[tuple[Joint, Geometry, float]] = []
    for joint in joints:
        if joint.type not in ("continuous", "revolute"):
            continue
        axis = axes[joint.name]
        tilt = math.asin(min(1.0, abs(float(axis[2]))))
        tilt = 0.0 if tilt < 1e-12 else tilt  # what composing exact rotations leaves
        if tilt > HORIZONTAL:
            continue
        shape, where = _shape(tree, joint.child, ("cylinder", "sphere"))
        if shape is None:
            notes.append(f"joint {joint.name}: turns about a horizontal axis but link "
                         f"{joint.child} has no cylinder or sphere {where} shape: not a wheel")
            continue
        rotation, _ = frames[joint.name]
        if shape.kind == "cylinder":
            cylinder_axis = rotation @ shape.rotation @ np.array([0.0, 0.0, 1.0])
            if abs(float(cylinder_axis @ axis)) < COAXIAL:
                notes.append(f"joint {joint.name}: the cylinder of link {joint.child} is not "
                             "coaxial with the joint axis: not a wheel")
                continue
        if where == "visual":
            notes.append(f"joint {joint.name}: link {joint.child} has no collision shape; "
                         f"radius from its visual {shape.kind}")
        candidates.append((joint, shape, tilt))
    if not candidates:
        near = [n for n in notes if "not a wheel" in n]
        hint = f" ({near[0]})" if near else ""
        raise SymkinError(f"no wheel found: no continuous or revolute joint turns about a "
                          f"horizontal axis with a cylinder or sphere below it{hint}")

    centers = {}
    for joint, shape, _ in candidates:
        rotation, position = frames[joint.name]
        axis = axes[joint.name]
        # on the axis, at the shape's centre
        centers[joint.name] = position + float((rotation @ shape.xyz) @ axis) * axis
    # the ground plane: the wheels' lowest points; a round link on a horizontal joint above it
    # (an arm's shoulder, a spinning sensor) is not a wheel
    ground = min(centers[j.name][2] - shape.radius for j, shape, _ in candidates)
    touching = []
    for joint, shape, tilt in candidates:
        height = centers[joint.name][2] - shape.radius - ground
        if height > _touch(shape.radius):
            notes.append(f"joint {joint.name}: turns about a horizontal axis with a "
                         f"{shape.kind}, but {height:.3g} m above the ground the wheels touch: "
                         "not a wheel")
            warnings.append(f"joint {joint.name}: a round link on a horizontal axis {height:.3g}"
                            " m above the ground, not taken as a wheel")
            continue
        touching.append((joint, shape, tilt))

    wheels: list[FoundWheel] = []
    rounded: dict[str, list[str]] = {}  # what rounding of the written rpy did, to which joints
    swivels: set[str] = set()  # the vertical-axis joints above wheels
    for joint, shape, tilt in touching:
        axis = axes[joint.name]
        center = centers[joint.name]
        horizontal = np.array([axis[0], axis[1], 0.0])
        horizontal /= np.linalg.norm(horizontal)
        rolling = np.cross(horizontal, [0.0, 0.0, 1.0])
        direction = math.atan2(float(rolling[1]), float(rolling[0]))
        psi, rest = _nominal_direction(direction)
        if abs(rest) <= ROUNDING:
            if abs(rest) > 1e-12:
                rounded.setdefault(f"rolling directions off by {_deg(rest)}", []).append(
                    joint.name)
            rest = 0.0
        if tilt > ROUNDING:
            warnings.append(f"joint {joint.name}: the wheel axis is tilted {_deg(tilt)} from "
                            "the ground plane (camber): the planar model leaves it out")
        elif tilt:
            rounded.setdefault(f"axes tilted {_deg(tilt)}", []).append(joint.name)
        wheel = FoundWheel(joint.name, WheelType.FIXED, joint.name, center, shape.radius, psi, rest,
                           joint.index)
        if rest:
            notes.append(f"joint {joint.name}: rolls {_deg(rest)} off {_deg(psi)}: kept as "
                         f"the misalignment delta = {rest:.9g} rad")
        vertical = _steering(tree, joint, wheel, base, axes, (steered, castors), notes,
                             warnings)
        if vertical is not None:
            swivels.add(vertical)
        wheels.append(wheel)
    for option, names in (("--steered", steered), ("--castor", castors)):
        for name in names:
            if name not in swivels:
                raise SymkinError(f"{option} {name}: not a vertical-axis joint above a wheel "
                                  f"(those are: {', '.join(sorted(swivels)) or 'none'})")
    notes[1:1] = [f"rpy {what} (written rounded, as 1.57 for pi/2): {', '.join(where)}"
                  for what, where in tree.rounded.items()]
    notes[1:1] = [f"joints {', '.join(names)}: {what} (rounding of the written rpy), taken "
                  "as exact" for what, names in rounded.items()]
    wheels += _fixed_castors(tree, joints, base, ground, notes)
    _drive(tree, wheels, driven, notes)
    _rollers(wheels, swedish or {}, notes)
    wheels = _order(wheels, order, notes)
    return Classified(base, wheels, notes, warnings)


def _touch(radius: float) -> float:
    """How far (m) above the ground plane a round part may end and still touch it: links are
    drawn to a few millimetres, and tyres flatten."""
    return max(0.01, 0.25 * radius)


def _steering(tree: UrdfTree, joint: Joint, wheel: FoundWheel, base: str,
              axes: dict[str, np.ndarray], chosen: tuple[Sequence[str], Sequence[str]],
              notes: list[str], warnings: list[str]) -> str | None:
    """A vertical-axis joint between the wheel and the base steers it, or swivels a castor
    (``chosen``: the joints --steered and --castor name); returns that joint's name."""
    above = _ancestors(tree, joint.parent, base)
    vertical = [j for j in above if j.type in ("continuous", "revolute")
                and math.acos(min(1.0, abs(float(axes[j.name][2])))) <= HORIZONTAL]
    others = [j for j in above if j.type != "fixed" and j not in vertical]
    for other in others:
        notes.append(f"joint {other.name} ({other.type}) between the base and wheel "
                     f"{joint.name}: taken at position 0")
    if not vertical:
        return None
    if len(vertical) > 1:
        raise SymkinError(f"joint {joint.name}: two vertical-axis joints above the wheel "
                          f"({vertical[0].name}, {vertical[1].name}); symkin models one "
                          "steering or swivel joint per wheel")
    steer = vertical[0]
    axis = axes[steer.name]
    _, pivot = tree.pose(steer.child, base)
    offset = float(np.hypot(*(wheel.center[:2] - pivot[:2])))
    lean = math.acos(min(1.0, abs(float(axis[2]))))
    actuated = tree.actuated
    steered, castors = chosen
    if steer.name in steered or steer.name in castors:
        passive = steer.name in castors
        why = "--castor" if passive else "--steered"
    elif steer.type == "continuous" and actuated is None and offset <= STEER_OFFSET:
        raise SymkinError(f"joint {steer.name}: a continuous vertical-axis joint right above "
                          f"wheel {joint.name} (no trail), and the file says nothing about "
                          f"actuation: a swerve module (give --steered {steer.name}) or a "
                          f"castor (give --castor {steer.name})?")
    else:
        passive = (steer.type == "continuous" and (actuated is None or steer.name not in
                                                   actuated)
                   or (actuated is not None and steer.name not in actuated))
        why = "not actuated" if passive else "actuated" if actuated is not None else \
            "a revolute joint"
    if passive:  # placed at its swivel axis, the wheel trailing by the offset
        wheel.type, wheel.castor_offset = WheelType.CASTOR, offset
        wheel.center = np.array([pivot[0], pivot[1], wheel.center[2]])
        notes.append(f"joint {joint.name}: a castor wheel (the {steer.type} vertical-axis "
                     f"joint {steer.name} above it: {why}), offset {offset:.6g} m")
        return steer.name
    wheel.type, wheel.steer_joint = WheelType.STEERED, steer.name
    wheel.steer_sign = 1 if axis[2] > 0 else -1
    if lean > ROUNDING:
        warnings.append(f"joint {steer.name}: the steering axis leans {_deg(lean)} from the "
                        "vertical (kingpin inclination): the planar model leaves it out")
    if offset > STEER_OFFSET:
        warnings.append(f"joint {joint.name}: the wheel is {offset:.3g} m from the axis of its "
                        f"steering joint {steer.name}: modelled as steered about its own "
                        "centre")
    if steer.type == "revolute" and steer.lower is not None:
        if not steer.lower < 0 < (steer.upper or 0.0):
            raise SymkinError(f"joint {steer.name}: steering limits [{steer.lower:g}, "
                              f"{steer.upper:g}] rad do not reach both sides of straight ahead "
                              "(0): not a steering joint symkin can model")
        limit = min(abs(steer.lower), abs(steer.upper or 0.0))
        wheel.steer_limit = min(limit, math.pi)
        note = f" (the smaller of {steer.lower:g}, {steer.upper:g})" \
            if abs(steer.lower) != abs(steer.upper or 0.0) else ""
        notes.append(f"joint {joint.name}: steered by joint {steer.name}, limit "
                     f"{limit:.6g} rad{note}")
    else:
        notes.append(f"joint {joint.name}: steered by joint {steer.name} (no limit, {why})")
    if wheel.steer_sign < 0:
        warnings.append(f"joint {steer.name} turns about -z: its position is minus the "
                        "steering angle (counter-clockwise positive, REP-103), and a ROS 2 "
                        "steering controller's positive command turns it clockwise")
    return steer.name


def _fixed_castors(tree: UrdfTree, joints: list[Joint], base: str, ground: float,
                   notes: list[str]) -> list[FoundWheel]:
    """Balls and skids: leaf links on fixed joints whose sphere or box touches the ground
    (small: at most 0.3 m across)."""
    out = []
    for joint in joints:
        if joint.type != "fixed" or tree.children.get(joint.child):
            continue
        shape, _ = _shape(tree, joint.child, ("sphere", "box"))
        if shape is None:
            continue
        rotation, position = tree.pose(joint.child, base)
        center = position + rotation @ shape.xyz
        if shape.kind == "sphere":
            bottom, extent, radius = center[2] - shape.radius, 2 * shape.radius, shape.radius
        else:
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                for sz in (-1, 1)]) * np.array(shape.size) / 2
            points = (rotation @ shape.rotation @ corners.T).T + center
            bottom = float(points[:, 2].min())
            extent = float(max(np.ptp(points[:, 0]), np.ptp(points[:, 1])))
            radius = max(center[2] - bottom, 1e-3)
        if abs(bottom - ground) > _touch(radius) or extent > 0.3:
            continue
        out.append(FoundWheel(joint.name, WheelType.CASTOR, None, center, float(radius), 0.0, 0.0,
                              joint.index))
        notes.append(f"joint {joint.name}: a castor (fixed, link {joint.child} is a "
                     f"{shape.kind} touching the ground), no constraint")
    return out


def _drive(tree: UrdfTree, wheels: list[FoundWheel], driven: Sequence[str] | None,
           notes: list[str]) -> None:
    joints = {w.joint for w in wheels if w.joint is not None}
    if driven is not None:
        for name in driven:
            if name not in joints:
                raise SymkinError(f"--driven {name}: not a wheel joint (wheel joints: "
                                  f"{', '.join(sorted(joints))})")
        chosen = set(driven)
        how = "--driven"
    elif tree.actuated is not None:
        chosen = {j for j in joints if j in tree.actuated}
        how = "the file's ros2_control/transmission joints"
    else:
        chosen = joints
        how = "the file says nothing about actuation: every wheel"
    for w in wheels:
        w.driven = w.joint in chosen and w.kind.not_driven is None
    names = [w.joint for w in wheels if w.driven]
    notes.append(f"driven: {', '.join(names) or 'none'} ({how})")
    if not names:
        raise SymkinError("no wheel is driven: " + (
            "the file's ros2_control/transmission actuates none of the wheel joints "
            f"({', '.join(sorted(joints))}); give --driven JOINT,..." if driven is None else
            "--driven names only castors"))


def _negated(text: str) -> str:
    """``-text`` in the description grammar (``-45deg`` -> ``45deg``)."""
    if text.startswith("-") and not any(c in text[1:] for c in "+-"):
        return text[1:]
    return f"-{text}" if not any(c in text for c in "+-") else f"-({text})"


def _rollers(wheels: list[FoundWheel], swedish: Mapping[str, str], notes: list[str]) -> None:
    if not swedish:
        return
    by_joint = {w.joint: w for w in wheels if w.joint is not None}
    pattern = swedish.get("*")
    for name in swedish:
        if name != "*" and name not in by_joint:
            raise SymkinError(f"--swedish {name}: not a wheel joint (wheel joints: "
                              f"{', '.join(sorted(by_joint))})")
    for w in wheels:
        text = swedish.get(w.joint or "", None)
        if text is None and pattern is not None and w.kind.constrains:
            x, y = float(w.center[0]), float(w.center[1])
            if abs(x) < 1e-9 or abs(y) < 1e-9:
                raise SymkinError(f"--swedish {pattern}: wheel {w.joint} is on an axis of the "
                                  "base frame, so the mecanum X pattern gives it no roller "
                                  f"direction: give --swedish {w.joint}=ANGLE")
            # the X pattern: front-left and rear-right rollers at -angle, the others +angle
            text = _negated(pattern) if x * y > 0 else pattern
        if text is None:
            continue
        if not w.kind.fixed_axle:
            raise SymkinError(f"--swedish {w.joint}: the wheel is {w.type}; only wheels fixed "
                              "to the chassis can be Swedish in this framework")
        w.type, w.gamma = WheelType.SWEDISH, text
        notes.append(f"joint {w.joint}: Swedish wheel, roller angle gamma = {text} (--swedish)")


def _order(wheels: list[FoundWheel], order: Sequence[str] | None, notes: list[str]
           ) -> list[FoundWheel]:
    by_index = sorted(wheels, key=lambda w: w.index)
    if order is None:
        notes.append("wheel order: the URDF's joint order")
        return by_index
    names = {w.name: w for w in wheels}
    unknown = [n for n in order if n not in names]
    if unknown:
        raise SymkinError(f"--wheel-order {unknown[0]}: not a wheel (wheels: "
                          f"{', '.join(names)})")
    if len(set(order)) != len(order):
        raise SymkinError("--wheel-order names a wheel twice")
    rest = [w for w in by_index if w.name not in order]
    notes.append("wheel order: " + ", ".join(order) + (" (--wheel-order), then the others in "
                                                       "the URDF's order" if rest else
                                                       " (--wheel-order)"))
    return [names[n] for n in order] + rest
