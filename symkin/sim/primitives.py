"""Motion primitives of the paper's Tables 1-4 (the published numbers were lost: these values
are symkin's, chosen to show each motion clearly). Constant open-loop inputs for 10 s.

Each primitive is given either as wheel inputs ``u`` (m/s, rad for steering angles) or as a
body twist ``twist`` (m/s, m/s, rad/s) that the robot's own IK turns into wheel speeds (the
paper obtains the omni3 triplets that way).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Primitive", "PRIMITIVES"]


@dataclass(frozen=True)
class Primitive:
    label: str  # the paper's case letter
    name: str
    description: str
    u: tuple[float, ...] | None = None
    twist: tuple[float, float, float] | None = None


def _deg(value: float) -> float:
    import math

    return math.radians(value)


PRIMITIVES: dict[str, list[Primitive]] = {
    "diffdrive": [  # Table 1: (v_L, v_R)
        Primitive("a", "forward", "forward translation", u=(0.5, 0.5)),
        Primitive("b", "backward", "backward translation", u=(-0.5, -0.5)),
        Primitive("c", "rotate_ccw", "in-place rotation, counter-clockwise", u=(-0.2, 0.2)),
        Primitive("d", "rotate_cw", "in-place rotation, clockwise", u=(0.2, -0.2)),
    ],
    "ackermann": [  # Table 2: equal rear speeds (v_L, v_R) and a steering angle
        Primitive("a", "straight", "straight line", u=(0.5, 0.5, 0.0)),
        Primitive("b", "left_10deg", "left arc, steering 10 deg", u=(0.5, 0.5, _deg(10))),
        Primitive("c", "left_20deg", "left arc, steering 20 deg", u=(0.5, 0.5, _deg(20))),
        Primitive("d", "left_30deg", "left arc, steering 30 deg", u=(0.5, 0.5, _deg(30))),
        Primitive("e", "right_10deg", "right arc, steering -10 deg", u=(0.5, 0.5, _deg(-10))),
        Primitive("f", "right_20deg", "right arc, steering -20 deg", u=(0.5, 0.5, _deg(-20))),
    ],
    "omni3": [  # Table 3: triplets from the IK
        Primitive("a", "rotate", "pure rotation", twist=(0.0, 0.0, 0.5)),
        Primitive("b", "plus_x", "translation along +X", twist=(0.3, 0.0, 0.0)),
        Primitive("c", "minus_x", "translation along -X", twist=(-0.3, 0.0, 0.0)),
        Primitive("d", "plus_y", "translation along +Y", twist=(0.0, 0.3, 0.0)),
        Primitive("e", "minus_y", "translation along -Y", twist=(0.0, -0.3, 0.0)),
        Primitive("f", "diagonal", "diagonal translation without drift", twist=(0.2, 0.2, 0.0)),
    ],
    "mecanum": [  # Table 4: (v_1, v_2, v_3, v_4) = (FL, FR, RL, RR)
        Primitive("a", "forward", "longitudinal, forward", u=(0.5, 0.5, 0.5, 0.5)),
        Primitive("b", "backward", "longitudinal, backward", u=(-0.5, -0.5, -0.5, -0.5)),
        Primitive("c", "left", "lateral, to the left", u=(-0.5, 0.5, 0.5, -0.5)),
        Primitive("d", "right", "lateral, to the right", u=(0.5, -0.5, -0.5, 0.5)),
        Primitive("e", "front_left", "diagonal, front-left", u=(0.0, 0.5, 0.5, 0.0)),
        Primitive("f", "front_right", "diagonal, front-right", u=(0.5, 0.0, 0.0, 0.5)),
        Primitive("g", "rear_left", "diagonal, rear-left", u=(-0.5, 0.0, 0.0, -0.5)),
        Primitive("h", "rear_right", "diagonal, rear-right", u=(0.0, -0.5, -0.5, 0.0)),
        Primitive("i", "rotate_ccw", "rotation, counter-clockwise", u=(-0.3, 0.3, -0.3, 0.3)),
        Primitive("j", "rotate_cw", "rotation, clockwise", u=(0.3, -0.3, 0.3, -0.3)),
    ],
}
