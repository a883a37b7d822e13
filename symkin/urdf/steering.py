"""Vertical-axis joints above a wheel: a steering joint, a castor's swivel, or (for a wheel
whose link is the child of a vertical joint, with no spin joint of its own) both the wheel's
joint and its steering; and the wheels that follow another's steering through ``<mimic>``.

A steering joint is ``revolute`` (its limits are the steering limit), or ``continuous`` and
actuated (ros2_control command interface or transmission) or named by ``--steered``; an
unactuated one, or one named by ``--castor``, swivels a castor whose offset is the horizontal
distance from the swivel axis to the wheel. A steering joint the file does not command but
that mimics another (``position = multiplier * followed + offset``) is coupled to the
followed joint's input: the wheel's ``steer_angle`` is that line applied to the input.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from symkin.errors import SymkinError
from symkin.urdf.found import STEER_OFFSET, FoundWheel, SteeringInput, deg
from symkin.urdf.tree import ROUNDING, Joint, UrdfTree
from symkin.wheels import WheelType

__all__ = ["steer", "vertical_above", "couple", "mimic_line", "place_offset_wheels",
           "actuated_through_mimic"]


def vertical_above(tree: UrdfTree, above: list[Joint], axes: dict[str, np.ndarray],
                   vertical_within: float) -> tuple[list[Joint], list[Joint]]:
    """(vertical-axis revolute/continuous joints, other moving joints) among ``above``."""
    vertical = [j for j in above if j.type in ("continuous", "revolute")
                and math.acos(min(1.0, abs(float(axes[j.name][2])))) <= vertical_within]
    others = [j for j in above if j.type != "fixed" and j not in vertical]
    return vertical, others


def steer(tree: UrdfTree, wheel: FoundWheel, vertical: list[Joint], base: str,
          axes: dict[str, np.ndarray], chosen: tuple[Sequence[str], Sequence[str]],
          actuated: set[str] | None, notes: list[str], warnings: list[str]) -> str | None:
    """Make ``wheel`` steered or a castor by the vertical-axis joint above it (``chosen``: the
    joints --steered and --castor name; ``actuated``: the file's commanded joints and those
    that follow one through ``<mimic>``, None when the file says nothing); returns that
    joint's name."""
    if not vertical:
        return None
    label = wheel.joint or wheel.name
    if len(vertical) > 1:
        raise SymkinError(f"joint {label}: two vertical-axis joints above the wheel "
                          f"({vertical[0].name}, {vertical[1].name}); symkin models one "
                          "steering or swivel joint per wheel")
    joint = vertical[0]
    axis = axes[joint.name]
    _, pivot = tree.pose(joint.child, base)
    offset = float(np.hypot(*(wheel.center[:2] - pivot[:2])))
    lean = math.acos(min(1.0, abs(float(axis[2]))))
    steered, castors = chosen
    if joint.name in steered or joint.name in castors:
        passive = joint.name in castors
        why = "--castor" if passive else "--steered"
    elif joint.type == "continuous" and actuated is None and offset <= STEER_OFFSET:
        raise SymkinError(f"joint {joint.name}: a continuous vertical-axis joint right above "
                          f"wheel {label} (no trail), and the file says nothing about "
                          f"actuation: a swerve module (give --steered {joint.name}) or a "
                          f"castor (give --castor {joint.name})?")
    else:
        passive = (joint.type == "continuous" and (actuated is None or joint.name not in
                                                   actuated)
                   or (actuated is not None and joint.name not in actuated))
        why = "not actuated" if passive else "actuated" if actuated is not None else \
            "a revolute joint"
    if passive:  # placed at its swivel axis, the wheel trailing by the offset
        wheel.type, wheel.castor_offset = WheelType.CASTOR, offset
        wheel.swivel_joint = joint.name
        wheel.center = np.array([pivot[0], pivot[1], wheel.center[2]])
        wheel.why = f"a castor: {why}"
        notes.append(f"joint {label}: a castor wheel (the {joint.type} vertical-axis "
                     f"joint {joint.name} above it: {why}), offset {offset:.6g} m")
        return joint.name
    wheel.type, wheel.steer_joint = WheelType.STEERED, joint.name
    by = "its own joint (the wheel link is its child)" if joint.name == label else \
        f"joint {joint.name}"
    wheel.steer_sign = 1 if axis[2] > 0 else -1
    wheel.steer_velocity = joint.velocity
    if lean > ROUNDING:
        warnings.append(f"joint {joint.name}: the steering axis leans {deg(lean)} from the "
                        "vertical (kingpin inclination): the planar model leaves it out")
    if joint.type == "revolute" and joint.lower is not None:
        if not joint.lower < 0 < (joint.upper or 0.0):
            raise SymkinError(f"joint {joint.name}: steering limits [{joint.lower:g}, "
                              f"{joint.upper:g}] rad do not reach both sides of straight ahead "
                              "(0): not a steering joint symkin can model")
        limit = min(abs(joint.lower), abs(joint.upper or 0.0))
        wheel.steer_limit = min(limit, math.pi)
        note = f" (the smaller of {joint.lower:g}, {joint.upper:g})" \
            if abs(joint.lower) != abs(joint.upper or 0.0) else ""
        notes.append(f"joint {label}: steered by {by}, limit {limit:.6g} rad{note}")
    else:
        notes.append(f"joint {label}: steered by {by} (no limit, {why})")
    _place(wheel, pivot)
    if wheel.steer_sign < 0:
        warnings.append(f"joint {joint.name} turns about -z: its position is minus the "
                        "steering angle (counter-clockwise positive, REP-103), and a ROS 2 "
                        "steering controller's positive command turns it clockwise")
    return joint.name


# the steering range's half-width (rad) beyond which the pivot is, on average over the range,
# nearer an off-centred wheel's contact than its position straight ahead: the mean of
# 2 d |sin(b/2)| over [-L, L] is d at L = 2.22 rad
PIVOT_RANGE = 2.22


def _place(wheel: FoundWheel, pivot: np.ndarray) -> None:
    """Record where an off-centred steered wheel's steering axis is (``place_offset_wheels``
    decides where the wheel is modelled, once every wheel is known)."""
    if float(np.hypot(*(wheel.center[:2] - pivot[:2]))) > STEER_OFFSET:
        wheel.pivot = np.array([pivot[0], pivot[1], wheel.center[2]])


def place_offset_wheels(wheels: list[FoundWheel], warnings: list[str]) -> None:
    """Where each off-centred steered wheel is modelled: its centre straight ahead when its
    steering range is limited (within PIVOT_RANGE: a car's kingpin offset), else at the
    steering axis (a module that turns round: its contact circles the pivot). Two wheels
    mirrored about the x axis (an axle) are placed alike, by the more limited of them: a
    file that writes one knuckle continuous and the other limited describes one axle."""
    offset = [w for w in wheels if w.pivot is not None and w.steer_joint is not None]

    def turns_round(w: FoundWheel) -> bool:
        return w.steer_limit is None or w.steer_limit > PIVOT_RANGE

    for w in offset:
        mirror = next((m for m in offset if m is not w
                       and np.allclose(m.pivot[:2], [w.pivot[0], -w.pivot[1]], atol=1e-6)),
                      None)
        at_pivot = turns_round(w) and (mirror is None or turns_round(mirror))
        distance = float(np.hypot(*(w.center[:2] - w.pivot[:2])))
        label = w.joint or w.name
        if at_pivot:
            w.center = w.pivot.copy()
            warnings.append(f"joint {label}: the wheel is {distance:.3g} m from the axis of its "
                            f"steering joint {w.steer_joint}, which turns it round: modelled as "
                            "steered about that axis, the offset left out")
        else:
            warnings.append(f"joint {label}: the wheel is {distance:.3g} m from the axis of its "
                            f"steering joint {w.steer_joint}: modelled as steered about its own "
                            "centre (its place straight ahead)")


def mimic_line(tree: UrdfTree, name: str) -> tuple[str, float, float]:
    """(the joint at the head of ``name``'s mimic chain, multiplier, offset): ``name``'s
    position is multiplier * head + offset (a chain composes its lines)."""
    multiplier, offset = 1.0, 0.0
    joint = tree.joints[name]
    while joint.mimic is not None:
        # this = m * next + o, and so far name = M * this + O
        multiplier, offset = (multiplier * joint.mimic.multiplier,
                              multiplier * joint.mimic.offset + offset)
        joint = tree.joints[joint.mimic.joint]
    return joint.name, multiplier, offset


def actuated_through_mimic(tree: UrdfTree) -> set[str] | None:
    """The joints the file commands, and those that follow one through mimic (None: the file
    says nothing about actuation)."""
    if tree.actuated is None:
        return None
    return set(tree.actuated) | {j.name for j in tree.joints.values()
                                 if j.mimic and mimic_line(tree, j.name)[0] in tree.actuated}


def couple(tree: UrdfTree, wheels: list[FoundWheel], virtual: dict[str, FoundWheel],
           notes: list[str], warnings: list[str]) -> list[SteeringInput]:
    """Steered wheels whose steering joint follows another through ``<mimic>`` (and that the
    file does not command) are coupled to the followed joint's input; ``virtual``: the
    virtual wheels left out of the model, by their steering joint. Returns the inputs."""
    commanded = tree.actuated or set()
    by_steer = {w.steer_joint: w for w in wheels if w.steer_joint is not None}
    inputs: dict[str, SteeringInput] = {}
    for w in wheels:
        if w.steer_joint is None or tree.joints[w.steer_joint].mimic is None:
            continue
        if w.steer_joint in commanded:
            warnings.append(f"joint {w.steer_joint}: commanded by the file's ros2_control and "
                            f"also a mimic of {tree.joints[w.steer_joint].mimic.joint}: "
                            "taken as commanded (a steering input of its own)")
            continue
        head, multiplier, offset = mimic_line(tree, w.steer_joint)
        leader = by_steer.get(head) or virtual.get(head)
        if leader is None:
            warnings.append(f"joint {w.steer_joint}: a mimic of {head}, which steers no "
                            "wheel: the wheel is steered by an input of its own")
            continue
        if head not in inputs:
            inputs[head] = SteeringInput(head, leader.name if head in by_steer else None,
                                         leader.center, leader.steer_limit)
            if head in by_steer:
                leader.coupling = (head, 1.0, 0.0)
        # in steering angles (counter-clockwise): a joint about -z has position = -angle
        sign = w.steer_sign * leader.steer_sign
        w.coupling = (head, sign * multiplier, w.steer_sign * offset)
        w.steer_limit = None  # the input's limit bounds it
        notes.append(f"joint {w.steer_joint}: follows {head} through mimic (multiplier "
                     f"{multiplier:g}, offset {offset:g} rad): steered by {head}'s input")
    return list(inputs.values())
