"""Random URDFs built from a known planar geometry: wheels at random positions and rolling
directions, mounted directly or under a chain of fixed links with random rotations (which the
wheel's own origin undoes), with rounded or exact rpy, random radii, castors and junk links.

The oracle is the geometry the file was built from, not a second composition of transforms:
each driven wheel's rolling row of the imported description gives, for a random twist, the
speed (vx - omega y) cos psi + (vy + omega x) sin psi of its contact point along psi. Any file
is either imported that way or refused with one SymkinError line (never another exception).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from symkin import SymkinError
from symkin.derivation.wheels import rolling_row
from symkin.urdf import ImportOptions, import_description, load_urdf
from symkin.urdf.describe import SAME
from symkin.urdf.tree import ROUNDING, STEP, rpy_matrix
from tests.hypothesis_profiles import examples


def _rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = -math.asin(max(-1.0, min(1.0, rotation[2, 0])))
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return roll, pitch, yaw


def _f(values) -> str:
    return " ".join(repr(float(v)) for v in values)


@st.composite
def robots(draw):
    """(urdf text, wheels [(joint, x, y, psi, radius, driven)], swedish options)."""
    n = draw(st.integers(2, 5))
    angles = st.one_of(st.sampled_from([k * STEP for k in range(-11, 13)]),
                       st.floats(-math.pi, math.pi))
    parts = ['<robot name="fuzzbot">', '<link name="base_link"/>']
    wheels = []
    used: list[tuple[float, float]] = []
    for i in range(n):
        x = draw(st.floats(-1.0, 1.0))
        y = draw(st.floats(-1.0, 1.0))
        if any(math.hypot(x - a, y - b) < 0.05 for a, b in used) or math.hypot(x, y) < 1e-3:
            continue
        used.append((x, y))
        psi = draw(angles)
        rest = abs(math.remainder(psi, STEP))
        assume(abs(rest - ROUNDING) > 1e-6)  # not on the edge of what counts as rounding
        radius = draw(st.floats(0.01, 0.5))
        # the wheel's frame in the base: its axis along (-sin psi, cos psi, 0) so that it rolls
        # along psi; z axis of the joint = spin axis (axis 0 0 1 after roll -pi/2)
        want = rpy_matrix(0, 0, psi) @ rpy_matrix(-math.pi / 2, 0, 0)
        parent, parent_rotation, parent_position = "base_link", np.eye(3), np.zeros(3)
        for k in range(draw(st.integers(0, 2))):  # fixed mounts with random rotations
            # exact multiples of 15 deg, or angles clear of the band the importer reads as
            # rounding of one (a rounded mount angle is the exact one: its child's origin is
            # meant in the exact frame, which this construction cannot know)
            rpy = [draw(angles) for _ in range(3)]
            assume(all(abs(math.remainder(a, STEP)) < 1e-12 or
                       abs(math.remainder(a, STEP)) > ROUNDING + 1e-6 for a in rpy))
            xyz = [draw(st.floats(-0.5, 0.5)) for _ in range(3)]
            link = f"mount_{i}_{k}"
            parts.append(f'<joint name="{link}_joint" type="fixed"><parent link="{parent}"/>'
                         f'<child link="{link}"/><origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>'
                         f'</joint><link name="{link}"/>')
            parent_position = parent_position + parent_rotation @ np.array(xyz)
            parent_rotation = parent_rotation @ rpy_matrix(*rpy)
            parent = link
        center = np.array([x, y, radius])
        local = parent_rotation.T @ (center - parent_position)
        rpy = _rpy(parent_rotation.T @ want)
        # the computed origin may land within the band the importer reads as a rounded
        # multiple of 15 deg (and snaps): keep only examples clear of it
        assume(all(abs(math.remainder(a, STEP)) < 1e-12 or
                   abs(math.remainder(a, STEP)) > ROUNDING + 1e-6 for a in rpy))
        joint = f"wheel_{i}_joint"
        driven = draw(st.booleans()) or i == 0
        parts.append(f'<joint name="{joint}" type="continuous"><parent link="{parent}"/>'
                     f'<child link="wheel_{i}"/><origin xyz="{_f(local)}" rpy="{_f(rpy)}"/>'
                     f'<axis xyz="0 0 1"/></joint><link name="wheel_{i}"><collision><geometry>'
                     f'<cylinder radius="{radius!r}" length="0.02"/></geometry></collision>'
                     '</link>')
        wheels.append((joint, x, y, psi, radius, driven))
    if draw(st.booleans()):  # a ball castor and an unrelated sensor link
        parts.append('<joint name="ball_joint" type="fixed"><parent link="base_link"/>'
                     '<child link="ball"/><origin xyz="0 0 0.01"/></joint><link name="ball">'
                     '<collision><geometry><sphere radius="0.01"/></geometry></collision>'
                     '</link><joint name="lidar_joint" type="fixed"><parent link="base_link"/>'
                     '<child link="lidar"/><origin xyz="0 0 0.5"/></joint><link name="lidar">'
                     '<collision><geometry><sphere radius="0.03"/></geometry></collision>'
                     '</link>')
    parts.append('<ros2_control name="c" type="system">' + "".join(
        f'<joint name="{j}"><command_interface name="velocity"/></joint>'
        for j, *_, d in wheels if d) + "</ros2_control></robot>")
    return "\n".join(parts), wheels


def _expected_psi(psi: float) -> float:
    rest = math.remainder(psi - round(psi / STEP) * STEP, 2 * math.pi)
    return psi - rest if abs(rest) <= ROUNDING else psi


@settings(max_examples=examples("urdf"), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                 HealthCheck.function_scoped_fixture])
@given(robots(), st.tuples(*[st.floats(-2, 2)] * 3))
def test_random_urdfs_import_to_their_geometry(tmp_path, built, twist):
    text, wheels = built
    path = tmp_path / "fuzz.urdf"
    path.write_text(text)
    try:
        robot, imported = load_urdf(path, ImportOptions())
    except SymkinError as exc:
        event("refused")
        message = str(exc)
        assert "\n" not in message and message.startswith(f"{path}: "), message
        return
    event("imported")
    assert import_description(path).text == imported.text  # deterministic
    by_joint = {w.joint: w for w in robot.wheels if w.joint}
    assert [w.joint for w in robot.wheels if w.joint] == [j for j, *_ in wheels]
    values = {s: sp.Float(float(v), 30) for s, v in robot.nominal(misaligned=True).items()}
    vx, vy, omega = twist
    xi = sp.Matrix([vx, vy, omega])
    for joint, x, y, psi, radius, driven in wheels:
        w = by_joint[joint]
        assert w.driven == driven
        assert abs(float(w.radius.xreplace(values)) - radius) < 1e-9
        row = rolling_row(w)
        speed = float((row * xi)[0].xreplace(values).evalf(20))
        angle = _expected_psi(psi)
        expected = (vx - omega * y) * math.cos(angle) + (vy + omega * x) * math.sin(angle)
        # positions agreeing to 1e-9 m are one parameter (describe.SAME): |omega| 1e-9 m
        tolerance = 1e-9 * (1 + abs(expected)) + SAME * 2 * abs(omega)
        assert abs(speed - expected) < tolerance, (joint, speed, expected)
