"""Read a calibration log from a ROS bag (``read_bag_log``), with the ``rosbags`` package.

A rosbag2 folder (``metadata.yaml`` and its ``.db3`` or ``.mcap`` files), a single ``.db3`` or
``.mcap`` file, or a ROS 1 ``.bag`` file. Two topics are read:

* the joint topic (default ``/joint_states``, ``sensor_msgs/msg/JointState``): each driven
  wheel is the joint named ``wheel.joint`` (the description's URDF spin joint) or, when the
  description names none, the wheel's name. Its ``position`` (rad) is used when every wheel
  sample has a finite position for every wheel; otherwise its ``velocity`` (rad/s), converted
  to tangential speed (m/s) with the wheel's nominal radius (the calibration then fits the
  radius as a factor on it). The steering inputs are the steered wheels' ``steer_joint``
  positions (rad; negated when ``steer_joint_reversed``: the joint turns about -z), or a
  joint named like the input when the wheel names no steering joint. A coupled input (a car's
  ``steer``, that several wheels follow through their geometry) has no joint of its own: it is
  read from a joint named like the input, else refused;
* the pose topic (default ``/ground_truth``): ``nav_msgs/msg/Odometry`` (``pose.pose``),
  ``geometry_msgs/msg/PoseWithCovarianceStamped`` (``pose.pose``) or
  ``geometry_msgs/msg/PoseStamped`` (``pose``): x, y (m) and the yaw of the orientation
  quaternion (rad, unwrapped). It must be an independent reference (motion capture, the
  simulator's ground truth), not the wheel odometry being calibrated.

Times are the messages' header stamps; a message stamped zero (a publisher that does not
stamp) takes the bag's receive time instead. They are given in s since the bag's first message
(its earliest receive time), computed in integer nanoseconds first: epoch seconds as float64
would round every stamp to 0.24 us, 2e-5 of a 10 ms step. Each stream is sorted by time.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from symkin.calibration.encoders import check_wheel_angles, unwrap_counts
from symkin.calibration.log import Log, PoseStream, SteeringStream, WheelStream
from symkin.calibration.unknowns import nominal_radii
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError

__all__ = ["read_bag_log", "DEFAULT_JOINT_TOPIC", "DEFAULT_POSE_TOPIC", "JOINT_STATE",
           "POSE_TYPES"]

DEFAULT_JOINT_TOPIC = "/joint_states"
DEFAULT_POSE_TOPIC = "/ground_truth"
JOINT_STATE = "sensor_msgs/msg/JointState"
# message type -> how to reach its geometry_msgs/Pose from the message
POSE_TYPES: dict[str, tuple[str, ...]] = {
    "nav_msgs/msg/Odometry": ("pose", "pose"),
    "geometry_msgs/msg/PoseWithCovarianceStamped": ("pose", "pose"),
    "geometry_msgs/msg/PoseStamped": ("pose",),
}


def read_bag_log(path: str, model: KinematicModel, joint_topic: str = DEFAULT_JOINT_TOPIC,
                 pose_topic: str = DEFAULT_POSE_TOPIC,
                 counts_per_rev: float | None = None, counter_bits: int | None = None) -> Log:
    """The validated ``Log`` of the bag at ``path`` for ``model``'s robot (see the module
    docstring for the topics and joints). ``counts_per_rev``: when given, the wheel joints'
    positions (velocities) are encoder counts (counts/s), angle = 2 pi counts /
    counts_per_rev; None: rad (rad/s). The steering joints are always in rad.

    Wheels (N, n_driven) rad or m/s at the joint messages' times; steering (K, n_steer) rad;
    poses (M, 3) m, m, rad. Raises ``SymkinError`` with one line naming the bag and the topic
    or joint."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    path = os.fspath(path)
    if counts_per_rev is not None and not (math.isfinite(counts_per_rev)
                                           and counts_per_rev > 0):
        raise SymkinError(f"{path}: counts per revolution {counts_per_rev!r}: expected a "
                          "positive number")
    if not os.path.exists(path):
        raise SymkinError(f"{path}: no such file or folder")
    wheel_joints, steer_joints, steer_signs = _joints(path, model, joint_topic)
    try:
        with AnyReader([Path(path)],
                       default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            topics = reader.topics
            origin = reader.start_time
            _check_topic(path, topics, joint_topic, (JOINT_STATE,), "joint")
            _check_topic(path, topics, pose_topic, tuple(POSE_TYPES), "pose")
            joints = _read_joints(path, reader, joint_topic, wheel_joints, steer_joints,
                                  model, bool(model.steers), origin)
            pose = _read_poses(reader, pose_topic, origin)
    except (AnyReaderError, FileNotFoundError) as err:
        raise SymkinError(f"{path}: not a readable ROS bag (a rosbag2 folder, .db3, .mcap or "
                          f"ROS 1 .bag file): {_one_line(err)}") from None
    wheel_time, positions, velocities, steer_time, steers = joints

    if counter_bits is not None and counts_per_rev is None:
        raise SymkinError(f"{path}: --counter-bits applies to encoder counts (give "
                          "--counts-per-rev: the joint positions are then counts)")
    if np.isfinite(positions).all():
        kind, values = "angle", positions
        if counter_bits is not None:
            values = unwrap_counts(values, counter_bits)
        if counts_per_rev is not None:
            values = values * (2 * math.pi / counts_per_rev)
        check_wheel_angles(path, wheel_time, values, tuple(wheel_joints), counts_per_rev)
    elif np.isfinite(velocities).all():
        kind, values = "speed", velocities * np.array(nominal_radii(model.robot))
        if counts_per_rev is not None:  # counts/s
            values = values * (2 * math.pi / counts_per_rev)
    else:
        neither = ~np.isfinite(positions) & ~np.isfinite(velocities)
        if neither.any():
            k, j = np.argwhere(neither)[0]
            problem = (f"the message at {wheel_time[k]:.9g} s has neither a position nor a "
                       f"velocity for joint {wheel_joints[j]}")
        else:
            problem = "some messages have only positions, others only velocities"
        raise SymkinError(f"{path}: {joint_topic}: {problem}: record positions (rad) or "
                          "velocities (rad/s) of every wheel joint in every message")
    steering = None
    if model.steers:
        steering = SteeringStream(steer_time, steers * np.asarray(steer_signs),
                                  tuple(steer_joints))
    return Log(path, WheelStream(wheel_time, values, kind, tuple(wheel_joints)), pose,
               steering)


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split()) or type(err).__name__


def _joints(path: str, model: KinematicModel, topic: str
            ) -> tuple[list[str], list[str], list[float]]:
    """The wheel joints (robot.driven order), the steering joints and their signs
    (model.steers order)."""
    robot = model.robot
    wheels = [w.joint or w.name for w in robot.driven]
    steer_joints: list[str] = []
    signs: list[float] = []
    for s in model.steers:
        own = [w for w in robot.steered if w.steer == s]
        if own:
            w = own[0]
            steer_joints.append(w.steer_joint or str(s))
            signs.append(-1.0 if w.steer_joint is not None and w.steer_joint_reversed else 1.0)
        else:  # a coupled input: only a joint named like it can hold it
            steer_joints.append(str(s))
            signs.append(1.0)
    return wheels, steer_joints, signs


def _check_topic(path: str, topics: dict[str, Any], topic: str, types: tuple[str, ...],
                 what: str) -> None:
    if topic not in topics:
        have = ", ".join(f"{name} ({info.msgtype})" for name, info in topics.items())
        raise SymkinError(f"{path}: no {what} topic {topic} in the bag (it has: "
                          f"{have or 'no topics'})")
    msgtype = topics[topic].msgtype
    if msgtype not in types:
        raise SymkinError(f"{path}: topic {topic} is {msgtype}, expected "
                          f"{' or '.join(types)}")


def _stamp(msg: Any, received: int, origin: int) -> float:
    """s since ``origin`` (ns): the header stamp, or the receive time (ns) when the stamp is
    zero."""
    stamp = msg.header.stamp
    if stamp.sec == 0 and stamp.nanosec == 0:
        return (received - origin) * 1e-9
    return (stamp.sec * 1_000_000_000 + stamp.nanosec - origin) * 1e-9


def _read_joints(path: str, reader: Any, topic: str, wheel_joints: list[str],
                 steer_joints: list[str], model: KinematicModel, steered: bool, origin: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Wheel times (N,) s, positions and velocities (N, n_driven) (NaN where a message has
    none), steering times (K,) s and positions (K, n_steer), each sorted by time. A sample is
    a message that names every wheel joint (every steering joint)."""
    connections = [c for c in reader.connections if c.topic == topic]
    wheel_rows: list[tuple[float, list[float], list[float]]] = []
    steer_rows: list[tuple[float, list[float]]] = []
    seen: dict[str, None] = {}
    cached: tuple[tuple[str, ...], list[int] | None, list[int] | None] | None = None
    for connection, received, raw in reader.messages(connections=connections):
        msg = reader.deserialize(raw, connection.msgtype)
        names = tuple(msg.name)
        if cached is None or cached[0] != names:
            index = {n: i for i, n in enumerate(names)}
            seen.update(dict.fromkeys(names))
            wi = [index[n] for n in wheel_joints] if all(n in index for n in wheel_joints) \
                else None
            si = [index[n] for n in steer_joints] if all(n in index for n in steer_joints) \
                else None
            cached = (names, wi, si)
        _, wi, si = cached
        if wi is None and si is None:
            continue
        t = _stamp(msg, received, origin)
        position, velocity = msg.position, msg.velocity
        if wi is not None:
            pos = [float(position[i]) for i in wi] if len(position) == len(names) \
                else [math.nan] * len(wi)
            vel = [float(velocity[i]) for i in wi] if len(velocity) == len(names) \
                else [math.nan] * len(wi)
            wheel_rows.append((t, pos, vel))
        if si is not None and steered:
            pos = [float(position[i]) for i in si] if len(position) == len(names) \
                else [math.nan] * len(si)
            steer_rows.append((t, pos))
    if not wheel_rows:
        _missing(path, topic, wheel_joints, seen, "wheel", model)
    if steered and not steer_rows:
        _missing(path, topic, steer_joints, seen, "steering", model)
    wheel_rows.sort(key=lambda r: r[0])
    steer_rows.sort(key=lambda r: r[0])
    n, k = len(wheel_joints), len(steer_joints)
    return (np.array([r[0] for r in wheel_rows], dtype=float),
            np.array([r[1] for r in wheel_rows], dtype=float).reshape(len(wheel_rows), n),
            np.array([r[2] for r in wheel_rows], dtype=float).reshape(len(wheel_rows), n),
            np.array([r[0] for r in steer_rows], dtype=float),
            np.array([r[1] for r in steer_rows], dtype=float).reshape(len(steer_rows), k))


def _missing(path: str, topic: str, joints: list[str], seen: dict[str, None], what: str,
             model: KinematicModel) -> None:
    """Refuse a joint topic without the wheel (steering) joints: name the first missing one
    and list the joints the topic has."""
    have = ", ".join(seen) or "no joints"
    absent = [j for j in joints if j not in seen]
    if not absent:
        raise SymkinError(f"{path}: {topic}: the {what} joints {', '.join(joints)} never appear "
                          f"together in one message: publish them in one JointState")
    name = absent[0]
    robot = model.robot
    symbol = next((s for s in model.steers if str(s) == name), None)
    coupled = [w.name for w in robot.steered if w.steer is None and w.coupling is not None
               and symbol is not None and w.coupling.has(symbol)]
    if what == "steering" and coupled:
        raise SymkinError(f"{path}: {topic}: no joint {name}: the steering input {name} drives "
                          f"the coupled wheels {', '.join(coupled)}, which have no joint of "
                          f"their own: record the input as a joint named {name} (rad) "
                          f"(the topic has: {have})")
    if what == "wheel":
        wheel = next(w for w in robot.driven if (w.joint or w.name) == name)
        origin = (f"the joint of wheel {wheel.name}" if wheel.joint
                  else f"wheel {wheel.name} names no joint in the description")
    else:
        wheel = next((w for w in robot.steered if w.steer_joint == name), None)
        origin = (f"the steering joint of wheel {wheel.name}" if wheel is not None
                  else "named like the steering input")
    raise SymkinError(f"{path}: {topic}: no joint {name} ({origin}) (the topic has: {have})")


def _read_poses(reader: Any, topic: str, origin: int) -> PoseStream:
    """Poses (M, 3) m, m, rad (yaw unwrapped) at times (M,) s since ``origin`` (ns)."""
    connections = [c for c in reader.connections if c.topic == topic]
    rows: list[tuple[float, float, float, float]] = []
    for connection, received, raw in reader.messages(connections=connections):
        msg = reader.deserialize(raw, connection.msgtype)
        pose = msg
        for attr in POSE_TYPES[connection.msgtype]:
            pose = getattr(pose, attr)
        q = pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        rows.append((_stamp(msg, received, origin), pose.position.x, pose.position.y, yaw))
    rows.sort(key=lambda r: r[0])
    data = np.array(rows, dtype=float).reshape(-1, 4)
    pose = np.column_stack([data[:, 1], data[:, 2], np.unwrap(data[:, 3])])
    return PoseStream(data[:, 0], pose)
