"""The URDF's links and joints as a validated tree, and each frame's pose in the base frame.

A joint's frame is its parent link's frame moved by ``origin`` (translation ``xyz``, then
rotation ``rpy`` = Rz(yaw) Ry(pitch) Rx(roll), the URDF convention); the child link's frame is
the joint's frame at joint position 0. Composing the origins from the base link down gives
every frame in the base frame. Refused, one line each: duplicate names, a joint whose parent
or child is not a link, a link with two parents, cycles, several roots, non-finite or huge
numbers.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from symkin.errors import SymkinError

__all__ = ["Geometry", "Link", "Joint", "Mimic", "UrdfTree", "parse_tree", "rpy_matrix",
           "shape_of", "STEP", "ROUNDING", "UNLIMITED"]

STEP = math.pi / 12  # angles in URDFs are multiples of 15 degrees, written rounded or exact
ROUNDING = 0.002  # rad: an angle this close to a multiple of STEP is that multiple, rounded
MAX_LINKS = 2000
MAX_CHAIN = 100  # joints from the root to a link (real robots: under 20)
MAX_COORDINATE = 1e4  # m: no robot part is 10 km from its base
UNLIMITED = 1e4  # a joint limit this large (files write 1e16 or 1.79e308) means "no limit"
MAX_MIMIC = 1e3  # a mimic multiplier or offset beyond this is no mechanism
JOINT_TYPES = {"fixed", "continuous", "revolute", "prismatic", "floating", "planar"}


@dataclass(frozen=True)
class Geometry:
    """One collision (or visual) shape of a link: its kind, its frame in the link's frame
    (rotation R, translation xyz, m) and its size (m)."""

    kind: str  # cylinder | sphere | box | mesh
    xyz: np.ndarray
    rotation: np.ndarray
    radius: float = 0.0  # cylinder, sphere
    length: float = 0.0  # cylinder
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)  # box
    mesh: str = ""  # mesh: its filename as written


@dataclass(frozen=True)
class Link:
    """A link's shapes (in its own frame) and mass."""

    name: str
    collisions: tuple[Geometry, ...]
    visuals: tuple[Geometry, ...]
    mass: float | None = None  # kg, from <inertial><mass value>


@dataclass(frozen=True)
class Mimic:
    """``<mimic joint= multiplier= offset=>``: this joint's position is multiplier times the
    followed joint's plus offset (rad or m)."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: np.ndarray  # m, the origin's translation in the parent link's frame
    rotation: np.ndarray  # of the origin's rpy
    axis: np.ndarray  # unit vector in the joint's frame
    lower: float | None  # rad, revolute joints' limits (None: none written, or "unlimited")
    upper: float | None
    index: int  # position in the document
    mimic: Mimic | None = None
    velocity: float | None = None  # rad/s (m/s), <limit velocity=>, None: none or 0 (unset)


@dataclass
class UrdfTree:
    """The validated tree: links and joints by name, parent and child maps, and what the file
    says about actuation."""

    name: str
    links: dict[str, Link]
    joints: dict[str, Joint]  # in document order
    root: str
    actuated: set[str] | None  # joints with a command interface or transmission; None: unknown
    # ros2_control and transmission joint names as written (typos included)
    controlled: tuple[str, ...] = ()
    # transmission joint -> (mechanical reduction, actuator name): joint = actuator / reduction
    reductions: dict[str, tuple[float, str]] = field(default_factory=dict)
    # what the reader decided that the description's notes carry (a limit taken as none, ...)
    notes: list[str] = field(default_factory=list)
    # Gazebo's word on Swedish wheels: links whose friction is one-directional (a mu of 0: how
    # mecanum wheels are simulated), and plugins that move the body sideways
    # (planar move, force-based move, mecanum or omni drives)
    one_way_friction: set[str] = field(default_factory=set)
    holonomic_plugins: list[str] = field(default_factory=list)
    # rpy angles written rounded (1.57), taken as the multiple of 15 deg they round: what was
    # written and what it became -> where
    rounded: dict[str, list[str]] = field(default_factory=dict)
    children: dict[str, list[Joint]] = field(default_factory=dict)
    parent_joint: dict[str, Joint] = field(default_factory=dict)

    def pose(self, link: str, base: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, p) of ``link``'s frame in ``base``'s frame (any two links of the tree: a base
        link may sit below the root, as base_footprint under base_link in some robots)."""
        rotation, position = self._from_root(link)
        if base == self.root:
            return rotation, position
        base_rotation, base_position = self._from_root(base)
        return base_rotation.T @ rotation, base_rotation.T @ (position - base_position)

    def _from_root(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        chain = []
        while link != self.root:
            joint = self.parent_joint[link]
            chain.append(joint)
            link = joint.parent
        rotation, position = np.eye(3), np.zeros(3)
        for joint in reversed(chain):
            position = position + rotation @ joint.xyz
            rotation = rotation @ joint.rotation
        return rotation, position

    def subtree(self, link: str) -> list[Joint]:
        """Every joint below ``link``, depth first in document order."""
        out: list[Joint] = []
        for joint in self.children.get(link, []):
            out.append(joint)
            out += self.subtree(joint.child)
        return out


def shape_of(tree: UrdfTree, link: str, kinds: tuple[str, ...]
             ) -> tuple[Geometry | None, str]:
    """(the first of ``link``'s shapes of one of ``kinds``, "collision" | "visual" | "none"):
    its collision shapes, or its visual ones if it has no collision shape (a collision shape
    of another kind decides: the visual is not asked)."""
    found = tree.links[link]
    for where, shapes in (("collision", found.collisions), ("visual", found.visuals)):
        for g in shapes:
            if g.kind in kinds:
                return g, where
        if shapes:
            return None, where
    return None, "none"


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp_, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                               math.sin(pitch), math.cos(yaw), math.sin(yaw))
    return np.array([
        [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
        [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
        [-sp_, cp * sr, cp * cr],
    ])


class _Reader:
    def __init__(self, source: str):
        self.source = source
        self.rounded: dict[str, list[str]] = {}
        self.notes: list[str] = []

    def limits(self, limit, jtype: str, where: str
               ) -> tuple[float | None, float | None, float | None]:
        """(lower, upper, velocity) of a ``<limit>``: lower and upper for revolute joints only
        (a continuous joint has none); a bound beyond ``UNLIMITED`` is none, as files write
        +-1e16 for "no limit"; a velocity of 0 is "not set" (the URDF default)."""
        if limit is None:
            return None, None, None
        values = {}
        for key in ("lower", "upper", "velocity"):
            text = limit.get(key, "0")
            try:
                values[key] = float(text)
            except ValueError:
                raise self.fail(f"{where} limit {key}", f"{text!r} is not a number") from None
            if math.isnan(values[key]):
                raise self.fail(f"{where} limit {key}", f"{text!r} is not a number")
        velocity = abs(values["velocity"])
        velocity = velocity if 0 < velocity < UNLIMITED else None
        if jtype != "revolute":
            return None, None, velocity
        lower, upper = values["lower"], values["upper"]
        if lower > upper:
            raise self.fail(f"{where} limit", f"lower {lower:g} is above upper {upper:g}")
        if abs(lower) >= UNLIMITED or abs(upper) >= UNLIMITED:
            self.notes.append(f"{where}: limits [{lower:g}, {upper:g}] rad taken as no limit "
                              f"(beyond {UNLIMITED:g}: the way files write none)")
            return None, None, velocity
        return lower, upper, velocity

    def mimic(self, element, where: str) -> Mimic | None:
        if element is None:
            return None
        followed = element.get("joint")
        if not followed:
            raise self.fail(f"{where} mimic", "has no joint=...")
        values = []
        for key, default in (("multiplier", "1"), ("offset", "0")):
            (value,) = self.numbers(element, key, 1, f"{where} mimic", default)
            if abs(value) > MAX_MIMIC:
                raise self.fail(f"{where} mimic {key}", f"{value:g} is beyond {MAX_MIMIC:g}")
            values.append(value)
        return Mimic(followed, *values)

    def fail(self, where: str, message: str) -> SymkinError:
        return SymkinError(f"{self.source}: {where}: {message}")

    def numbers(self, element, attribute: str, count: int, where: str, default: str
                ) -> list[float]:
        text = element.get(attribute, default) if element is not None else default
        parts = text.split()
        if len(parts) != count:
            raise self.fail(f"{where} {attribute}", f"expected {count} numbers, got {text!r}")
        out = []
        for part in parts:
            try:
                value = float(part)
            except ValueError:
                raise self.fail(f"{where} {attribute}", f"{part!r} is not a number") from None
            if not math.isfinite(value):
                raise self.fail(f"{where} {attribute}", f"{part!r} is not finite")
            if abs(value) > MAX_COORDINATE:
                raise self.fail(f"{where} {attribute}", f"{part} is beyond "
                                f"{MAX_COORDINATE:g} (m or rad)")
            out.append(value)
        return out

    def origin(self, element, where: str) -> tuple[np.ndarray, np.ndarray]:
        origin = element.find("origin")
        xyz = self.numbers(origin, "xyz", 3, f"{where} origin", "0 0 0")
        rpy = [self.snapped(a, where) for a in
               self.numbers(origin, "rpy", 3, f"{where} origin", "0 0 0")]
        return np.array(xyz), rpy_matrix(*rpy)

    def snapped(self, angle: float, where: str) -> float:
        """``angle`` (rad), or the multiple of STEP it rounds (within ROUNDING: ``1.57`` is
        pi/2 written with two decimals), recorded for the description's notes."""
        k = round(angle / STEP)
        rest = angle - k * STEP
        if rest == 0 or abs(rest) > ROUNDING:
            return angle
        self.rounded.setdefault(f"{angle:.10g} taken as {math.degrees(k * STEP):g} deg",
                                []).append(where)
        return k * STEP

    def geometry(self, element, where: str) -> Geometry | None:
        shape = element.find("geometry")
        if shape is None or len(shape) == 0:
            return None
        xyz, rotation = self.origin(element, where)
        node = shape[0]
        kind = node.tag
        if kind == "cylinder":
            radius = self.length(node, "radius", f"{where} cylinder")
            length = self.length(node, "length", f"{where} cylinder")
            if not radius or not length:
                return self.empty(where, f"cylinder of radius {radius:g}, length {length:g}")
            return Geometry("cylinder", xyz, rotation, radius=radius, length=length)
        if kind == "sphere":
            radius = self.length(node, "radius", f"{where} sphere")
            if not radius:
                return self.empty(where, "sphere of radius 0")
            return Geometry("sphere", xyz, rotation, radius=radius)
        if kind == "box":
            size = self.numbers(node, "size", 3, f"{where} box", "")
            if min(size) < 0:
                raise self.fail(f"{where} box size", "must not be negative")
            if min(size) == 0:
                return self.empty(where, f"box of size {' '.join(f'{v:g}' for v in size)}")
            return Geometry("box", xyz, rotation, size=tuple(size))
        if kind == "mesh":
            return Geometry("mesh", xyz, rotation, mesh=node.get("filename", "")[:300])
        return Geometry(kind, xyz, rotation)

    def length(self, node, attribute: str, where: str) -> float:
        """A shape's size (m): 0 is allowed (a placeholder, as URDF parsers allow it)."""
        if node.get(attribute) is None:
            raise self.fail(f"{where} {attribute}", "missing")
        (value,) = self.numbers(node, attribute, 1, where, "")
        if not value >= 0:
            raise self.fail(f"{where} {attribute}", f"must not be negative, got {value:g}")
        return value

    def empty(self, where: str, what: str) -> None:
        """A shape of size zero: no shape (placeholders in Gazebo-era files), with a note."""
        self.notes.append(f"{where}: a {what}, taken as no shape")
        return None


def _actuated(root) -> set[str] | None:
    """Joints the file says are driven: a ros2_control joint with a command interface, or a
    transmission's joint; None when the file says nothing about actuation."""
    found: set[str] | None = None
    for control in root.iter("ros2_control"):
        found = found or set()
        for joint in control.iter("joint"):
            if joint.find("command_interface") is not None and joint.get("name"):
                found.add(joint.get("name"))
    for transmission in root.iter("transmission"):
        found = found or set()
        for joint in transmission.iter("joint"):
            if joint.get("name"):
                found.add(joint.get("name"))
    return found


def _check_mimics(joints: dict[str, Joint], source: str) -> None:
    """A mimic follows a joint of the file, not itself, and chains of mimics end."""
    for joint in joints.values():
        if joint.mimic is None:
            continue
        where = f"{source}: joint {joint.name!r} mimic"
        if joint.mimic.joint not in joints:
            raise SymkinError(f"{where}: joint {joint.mimic.joint!r} is not defined")
        seen, current = {joint.name}, joints[joint.mimic.joint]
        while current.mimic is not None:
            if current.name in seen:
                raise SymkinError(f"{where}: the mimic joints follow each other in a circle")
            seen.add(current.name)
            current = joints[current.mimic.joint]


_HOLONOMIC = re.compile(r"planar.?move|force.?based.?move|mecanum|omni|holonomic",
                        re.IGNORECASE)


def _gazebo_hints(root) -> tuple[set[str], list[str]]:
    """(links whose Gazebo friction is one-directional, the names of plugins that move the
    body sideways) from the file's ``<gazebo>`` blocks (Gazebo Classic and gz-sim alike)."""
    links: set[str] = set()
    plugins: list[str] = []
    for block in root.iter("gazebo"):
        reference = block.get("reference")
        mus = []
        for node in block.iter():
            if node.tag.split("}")[-1] in ("mu1", "mu2", "mu"):
                try:
                    mus.append(float((node.text or "").strip()))
                except ValueError:
                    continue
        # one direction without friction (fdir1 then says which): a roller's free direction
        # (all of them 0 is a frictionless castor, not a roller)
        if reference and mus and min(mus) <= 1e-3 and (len(mus) == 1 or max(mus) > 1e-3):
            links.add(reference)
        for plugin in block.iter("plugin"):
            text = f"{plugin.get('name', '')} {plugin.get('filename', '')}"
            if _HOLONOMIC.search(text):
                plugins.append(plugin.get("filename") or plugin.get("name", ""))
    return links, plugins


def _controlled(root, read: _Reader, source: str
                ) -> tuple[tuple[str, ...], dict[str, tuple[float, str]]]:
    """Every joint name a ros2_control or transmission block writes (in order, once each), and
    each transmission's mechanical reduction (ros2_control ``<transmission>`` with
    ``<joint><mechanical_reduction>``, or ROS 1 ``<actuator><mechanicalReduction>``)."""
    names: list[str] = []
    for control in root.iter("ros2_control"):
        names += [j.get("name") for j in control.iter("joint") if j.get("name")]
    reductions: dict[str, tuple[float, str]] = {}
    for transmission in root.iter("transmission"):
        joints = [j for j in transmission.iter("joint") if j.get("name")]
        names += [j.get("name") for j in joints]
        actuators = list(transmission.iter("actuator"))
        texts = [node.text for part in (*joints, *actuators) for node in part.iter()
                 if node.tag in ("mechanical_reduction", "mechanicalReduction") and node.text]
        if len(joints) != 1 or not texts:
            continue
        where = f"transmission of joint {joints[0].get('name')!r} mechanical reduction"
        try:
            value = float(texts[0])
        except ValueError:
            raise read.fail(where, f"{texts[0].strip()[:40]!r} is not a number") from None
        if not math.isfinite(value) or value == 0 or abs(value) > MAX_MIMIC:
            raise read.fail(where, f"{value:g}: must be a non-zero number within "
                            f"+-{MAX_MIMIC:g}")
        actuator = actuators[0].get("name", "") if actuators else ""
        reductions[joints[0].get("name")] = (value, actuator)
    return tuple(dict.fromkeys(names)), reductions


def parse_tree(xml: str, source: str) -> UrdfTree:
    """Validate the URDF's ``<robot>`` and build its tree (one line per problem)."""
    import defusedxml.ElementTree as safe_et

    read = _Reader(source)
    try:
        root = safe_et.fromstring(xml)
    except safe_et.ParseError as exc:
        raise SymkinError(f"{source}: not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise SymkinError(f"{source}: the root element is <{root.tag}>, not a URDF <robot>")
    links: dict[str, Link] = {}
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            raise read.fail("<link>", "has no name")
        if name in links:
            raise read.fail(f"link {name!r}", "defined twice")
        if len(links) >= MAX_LINKS:
            raise read.fail("<link>", f"more than {MAX_LINKS} links")
        where = f"link {name!r}"
        collisions = tuple(g for g in (read.geometry(c, f"{where} collision")
                                       for c in element.findall("collision")) if g)
        visuals = tuple(g for g in (read.geometry(v, f"{where} visual")
                                    for v in element.findall("visual")) if g)
        mass = element.find("inertial/mass")
        kg = read.numbers(mass, "value", 1, f"{where} inertial mass", "")[0] \
            if mass is not None else None
        if kg is not None and not kg >= 0:
            raise read.fail(f"{where} inertial mass", f"must not be negative, got {kg:g}")
        links[name] = Link(name, collisions, visuals, kg)
    if not links:
        raise SymkinError(f"{source}: the URDF has no <link>")
    joints: dict[str, Joint] = {}
    for index, element in enumerate(root.findall("joint")):
        name = element.get("name")
        if not name:
            raise read.fail("<joint>", "has no name")
        where = f"joint {name!r}"
        if name in joints:
            raise read.fail(where, "defined twice")
        jtype = element.get("type", "")
        if jtype not in JOINT_TYPES:
            raise read.fail(f"{where} type", f"{jtype!r} is not a URDF joint type")
        ends = {}
        for end in ("parent", "child"):
            node = element.find(end)
            link = node.get("link") if node is not None else None
            if not link:
                raise read.fail(where, f"has no <{end} link=...>")
            if link not in links:
                raise read.fail(f"{where} {end}", f"link {link!r} is not defined")
            ends[end] = link
        xyz, rotation = read.origin(element, where)
        axis = np.array(read.numbers(element.find("axis"), "xyz", 3, f"{where} axis",
                                     "1 0 0"))
        norm = float(np.linalg.norm(axis))
        if jtype not in ("fixed", "floating", "planar") and not norm > 1e-9:
            raise read.fail(f"{where} axis", "is the zero vector")
        lower, upper, velocity = read.limits(element.find("limit"), jtype, where)
        joints[name] = Joint(name, jtype, ends["parent"], ends["child"], xyz, rotation,
                             axis / norm if norm > 1e-9 else axis, lower, upper, index,
                             read.mimic(element.find("mimic"), where), velocity)
    _check_mimics(joints, source)
    controlled, reductions = _controlled(root, read, source)
    friction, plugins = _gazebo_hints(root)
    tree = UrdfTree(root.get("name", ""), links, joints, "", _actuated(root), rounded=read.rounded,
                    controlled=controlled, reductions=reductions, notes=read.notes,
                    one_way_friction=friction, holonomic_plugins=plugins)
    for joint in joints.values():
        if joint.child in tree.parent_joint:
            other = tree.parent_joint[joint.child]
            raise read.fail(f"joint {joint.name!r}", f"link {joint.child!r} already has a "
                            f"parent (joint {other.name!r}): a URDF is a tree")
        tree.parent_joint[joint.child] = joint
        tree.children.setdefault(joint.parent, []).append(joint)
    roots = [name for name in links if name not in tree.parent_joint]
    if not roots:
        raise SymkinError(f"{source}: the joints form a cycle (every link has a parent)")
    reachable: set[str] = set()
    stack = list(roots)
    while stack:
        link = stack.pop()
        reachable.add(link)
        stack += [j.child for j in tree.children.get(link, [])]
    cyclic = [name for name in links if name not in reachable]
    if cyclic:
        raise SymkinError(f"{source}: the joints form a cycle through link {cyclic[0]!r}")
    if len(roots) > 1:
        raise SymkinError(f"{source}: {len(roots)} links have no parent ({', '.join(roots[:4])}"
                          f"{', ...' if len(roots) > 4 else ''}): a URDF has one root link")
    tree.root = roots[0]
    depth = {tree.root: 0}
    stack = [tree.root]
    while stack:
        link = stack.pop()
        for joint in tree.children.get(link, []):
            depth[joint.child] = depth[link] + 1
            if depth[joint.child] > MAX_CHAIN:
                raise read.fail(f"joint {joint.name!r}", f"more than {MAX_CHAIN} joints below "
                                "the root link")
            stack.append(joint.child)
    return tree
