r"""Motion primitives: constant open-loop inputs, run for 10 s by ``symkin simulate``.

The paper's Tables 1-4 give the primitives of its four presets (diffdrive, ackermann, omni3,
mecanum; the published numbers were lost: these values are symkin's, chosen to show each motion
clearly). Each is given either as wheel inputs ``u`` (m/s, rad for steering angles) or as a
body twist ``twist`` (m/s, m/s, rad/s) that the robot's own IK turns into inputs (the paper
obtains the omni3 triplets that way).

Any other robot (the other presets, a user's description) gets primitives derived from its
model (``derived_primitives``), as body twists for its IK:

* the admissible twists are the null space of the fixed wheels' no-slip rows :math:`C_{1f}`
  at the nominal parameters (:math:`3 - \operatorname{rank} C_{1f} = \delta_m + \delta_s`
  dimensions, steering being free);
* translations (:math:`\omega = 0`) at 0.5 m/s: ``forward``/``backward`` along :math:`\pm x`
  and ``left``/``right`` along :math:`\pm y` when both are admissible (a holonomic robot, a
  swerve drive); a robot with one admissible direction of translation (a (2,0) or a steered
  robot) gets ``forward``/``backward`` along it (``left``/``right`` if it is y);
* rotation at 0.5 rad/s, ``rotate_ccw``/``rotate_cw``: about the admissible centre nearest to
  the body origin (the origin itself for a holonomic robot, the axle's midpoint for a (2,0)
  robot whose origin is off the axle);
* a robot with steering inputs also gets arcs ``left_<A>deg``/``right_<A>deg``: forward at
  0.5 m/s and turning until the steering input that changes most from straight ahead changes
  by :math:`A = \min(30°, \text{half the smallest steering limit})`; a steering input is an
  independently steered wheel's own or a declared input that coupled wheels follow
  (``robot.steer_inputs``, limits ``robot.steer_limits``);
* a candidate is kept only if the IK's inputs respect every steering limit and the FK maps
  them back to the twist (the driven wheels realise it): a car's rotation in place (steering
  90 deg) is dropped, a (2,0) robot never gets ``left``.

A robot under the contact model (``forward = "contact"``) without steering inputs moves by
slipping where its constraints conflict (a skid-steer turns): its admissible twists are the
range of its FK :math:`J^{\#}` at the nominal parameters instead, and a candidate the IK's
inputs do not realise (with ``inverse = "rolling"`` the IK is every wheel rolling without
slip, :math:`u = J\xi`) takes the least-norm inputs the FK maps to it,
:math:`u = (J^{\#})^{+}\xi`: a skid-steer's rotation in place turns its wheels :math:`\chi`
times faster than the rolling IK would (what its default IK, the contact inverse, gives
itself).

Letters a, b, ... label the derived primitives in this order.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from types import ModuleType

import numpy as np
import sympy as sp

from symkin.derivation.evaluate import numeric_matrix
from symkin.derivation.model import KinematicModel
from symkin.derivation.wheels import sliding_row
from symkin.description.schema import ForwardRule

__all__ = ["Primitive", "PRIMITIVES", "SPEED", "TURN_RATE", "ARC_STEER", "primitives_for",
           "derived_primitives", "steering_limits", "fixed_rows", "admissible_translations",
           "admissible_rotation", "arc_curvature"]

SPEED = 0.5  # m/s, translations and arcs of derived primitives
TURN_RATE = 0.5  # rad/s, rotations of derived primitives
ARC_STEER = math.radians(30.0)  # rad, steering change of derived arcs (at most half the limit)


@dataclass(frozen=True)
class Primitive:
    label: str  # the paper's case letter
    name: str
    description: str
    u: tuple[float, ...] | None = None
    twist: tuple[float, float, float] | None = None


def _deg(value: float) -> float:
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


def primitives_for(model: KinematicModel, module: ModuleType) -> list[Primitive]:
    """The paper's table for its four presets, primitives derived from the model otherwise."""
    robot = model.robot
    if robot.source == f"preset {robot.name}" and robot.name in PRIMITIVES:
        return PRIMITIVES[robot.name]
    return derived_primitives(model, module)


def steering_limits(model: KinematicModel) -> dict[str, float]:
    """Steering input name -> its limit (rad) at the nominal parameters, for the limited
    inputs (``robot.steer_limits``: an independently steered wheel's ``steer_limit``, a
    declared input's ``limit``)."""
    values = model.robot.nominal()
    return {s.name: float(sp.sympify(limit).xreplace(values))
            for s, limit in model.robot.steer_limits.items() if limit is not None}


def fixed_rows(model: KinematicModel) -> np.ndarray:
    r""":math:`C_{1f}` (n_fixed, 3): the fixed wheels' no-slip rows at the nominal parameters
    (nominal mounting: misalignments left out), in the description's order; (0, 3) without
    fixed wheels. The admissible body twists :math:`\xi = (v_x, v_y, \omega)` are those with
    :math:`C_{1f}\,\xi = 0`."""
    values = model.robot.nominal()
    rows = [numeric_matrix(sliding_row(w, misaligned=False), values)
            for w in model.robot.wheels if w.kind.fixed_axle]
    return np.vstack(rows) if rows else np.zeros((0, 3))


def _slipping(model: KinematicModel) -> bool:
    """The contact model of a robot without steering inputs: its motions are its FK's range."""
    return model.robot.forward is ForwardRule.CONTACT and not model.robot.steer_inputs


def _fk_matrix(module: ModuleType) -> np.ndarray:
    """J# (3, n_driven) at the module's default parameters (a robot without steering)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.asarray(module.jacobian_fk(), dtype=float)


def _range_rows(module: ModuleType) -> np.ndarray:
    """Rows (3 - rank J#, 3) spanning the complement of J#'s range: the twists the FK can
    produce are those they annihilate (C1f's role for a robot that slips)."""
    u, singular, _ = np.linalg.svd(_fk_matrix(module))
    rank = int(np.sum(singular > 1e-9 * max(singular[0], 1e-300))) if singular.size else 0
    rows = u[:, rank:].T
    return np.where(np.abs(rows) < 1e-12, 0.0, rows)


def admissible_translations(c1f: np.ndarray) -> np.ndarray:
    r"""Unit directions (k, 2) of admissible translations in the body plane: the null space of
    the (x, y) columns of :math:`C_{1f}`; +x and +y when it is the whole plane. Each points
    forward (or left, if it has no x component)."""
    if len(c1f) == 0:
        return np.eye(2)
    _, singular, vt = np.linalg.svd(c1f[:, :2])
    null = vt[int(np.sum(singular > 1e-9 * singular[0])):]
    null = np.where(np.abs(np.abs(null) - 1.0) < 1e-12, np.sign(null), null)  # exact +-1
    directions = np.where(np.abs(null) < 1e-12, 0.0, null)
    return np.array([d if d[0] > 0 or (d[0] == 0 and d[1] > 0) else -d for d in directions]
                    ).reshape(-1, 2)


def admissible_rotation(c1f: np.ndarray) -> np.ndarray | None:
    r"""The admissible twist (3,) with :math:`\omega = 1` whose centre is nearest the body
    origin (:math:`C_{1f}\,[p;\,1] = 0` with :math:`\lVert p \rVert` minimal), or None if the
    robot cannot turn."""
    if len(c1f) == 0:
        return np.array([0.0, 0.0, 1.0])
    p = -np.linalg.pinv(c1f[:, :2]) @ c1f[:, 2]
    twist = np.append(np.where(np.abs(p) < 1e-12, 0.0, p), 1.0)
    return twist if np.abs(c1f @ twist).max() <= 1e-9 else None


def _translation_names(direction: np.ndarray) -> tuple[tuple[str, str], tuple[str, str]]:
    """(name, description) of the motion along +direction and along -direction (body x, y)."""
    if abs(direction[1]) < 1e-9:
        return ("forward", "translation along +x"), ("backward", "translation along -x")
    if abs(direction[0]) < 1e-9:
        return ("left", "translation along +y"), ("right", "translation along -y")
    text = f"({direction[0]:.3g}, {direction[1]:.3g})"
    return (("forward", f"translation along +{text}"),
            ("backward", f"translation along -{text}"))


def _ik(module: ModuleType, twist: np.ndarray) -> np.ndarray:
    """The IK's inputs (N,) for a candidate twist; the module's warnings (a steering limit, a
    singular configuration) are not shown: the candidate is judged by ``_inputs``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.asarray(module.ik_local(twist), dtype=float)


def _realises(module: ModuleType, u: np.ndarray, twist: np.ndarray) -> bool:
    """The FK maps the inputs u to the twist."""
    if not np.all(np.isfinite(u)):
        return False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        back = np.asarray(module.fk_local(u), dtype=float)
    return bool(np.all(np.abs(back - twist) <= 1e-9 * (1.0 + np.abs(twist).max())))


def _inputs(model: KinematicModel, module: ModuleType, twist: np.ndarray
            ) -> tuple[np.ndarray | None, bool]:
    """(u, from the IK) for a candidate twist: the IK's inputs when they stay within every
    steering limit and the FK gives the twist back; else, for a robot that slips
    (``_slipping``), the least-norm inputs the FK maps to the twist; (None, False) if
    neither."""
    u = _ik(module, twist)
    limits = steering_limits(model)
    n = len(model.speeds)
    within = all(abs(u[n + i]) <= limits[s.name] + 1e-12
                 for i, s in enumerate(model.robot.steer_inputs) if s.name in limits)
    if within and _realises(module, u, twist):
        return u, True
    if _slipping(model):
        u = np.linalg.pinv(_fk_matrix(module)) @ twist
        u = np.where(np.abs(u) < 1e-15, 0.0, u)
        if _realises(module, u, twist):
            return u, False
    return None, False


def _steering(model: KinematicModel, module: ModuleType, twist: np.ndarray) -> np.ndarray:
    """Steering inputs (robot.steer_inputs,) rad that the IK gives for the twist."""
    return _ik(module, twist)[len(model.speeds):]


def arc_curvature(model: KinematicModel, module: ModuleType, forward: np.ndarray,
                   rotation: np.ndarray, angle: float) -> float | None:
    r"""The curvature :math:`\kappa > 0` (1/m for a unit ``forward`` translation (2,) and
    :math:`\omega = 0`, i.e. twists (3,) in m/s and rad/s) with
    :math:`\max_i \lvert s_i(\text{forward} + \kappa\,\text{rotation}) -
    s_i(\text{forward}) \rvert` = ``angle`` (rad; :math:`s_i` the steering inputs the IK of
    ``module`` gives for a twist's direction), by bisection; None if no :math:`\kappa` up to
    1e6 turns the wheels that far."""
    straight = _steering(model, module, forward)

    def change(kappa: float) -> float:
        turned = _steering(model, module, forward + kappa * rotation)
        return float(np.max(np.abs(np.angle(np.exp(1j * (turned - straight))))))

    low, high = 0.0, 1e-3
    while change(high) < angle:
        low, high = high, 2.0 * high
        if high > 1e6:
            return None
    for _ in range(100):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if change(middle) < angle else (low, middle)
    return 0.5 * (low + high)


def derived_primitives(model: KinematicModel, module: ModuleType) -> list[Primitive]:
    """Unit motions along each admissible direction of the model, as body twists (see the
    module docstring); ``module`` is the robot's generated NumPy module (its IK and FK)."""
    c1f = _range_rows(module) if _slipping(model) else fixed_rows(model)
    candidates: list[tuple[str, str, np.ndarray]] = []
    translations = admissible_translations(c1f)
    for direction in translations:
        (plus, plus_text), (minus, minus_text) = _translation_names(direction)
        twist = SPEED * np.append(direction, 0.0)
        candidates += [(plus, plus_text, twist), (minus, minus_text, -twist)]
    rotation = admissible_rotation(c1f)
    if rotation is not None:
        about = "" if not rotation[:2].any() else \
            f" about ({-rotation[1]:.3g}, {rotation[0]:.3g}) m"
        candidates += [("rotate_ccw", f"rotation, counter-clockwise{about}",
                        TURN_RATE * rotation),
                       ("rotate_cw", f"rotation, clockwise{about}", -TURN_RATE * rotation)]
    if model.robot.steer_inputs and rotation is not None and len(translations):
        limits = steering_limits(model).values()
        angle = min(ARC_STEER, min(limits, default=math.inf) / 2)
        forward = np.append(translations[0], 0.0)
        kappa = arc_curvature(model, module, forward, rotation, angle)
        if kappa is not None:
            degrees = f"{math.degrees(angle):.3g}"
            for side, sign in (("left", 1.0), ("right", -1.0)):
                twist = SPEED * (forward + sign * kappa * rotation)
                radius = float(np.linalg.norm(twist[:2]) / abs(twist[2]))
                candidates.append((f"{side}_{degrees}deg",
                                   f"{side} arc, steering {sign * math.degrees(angle):+.3g} "
                                   f"deg, radius {radius:.3g} m", twist))
    kept = []
    for name, description, twist in candidates:
        u, by_ik = _inputs(model, module, twist)
        if u is None:
            continue
        if not by_ik:  # the wheels slip: the inputs are the contact model's, not the IK's
            description += " (slipping: inputs from the contact FK)"
        kept.append((name, description, twist, None if by_ik else u))
    return [Primitive(chr(ord("a") + i), name, description,
                      u=None if u is None else tuple(float(v) + 0.0 for v in u),
                      twist=tuple(float(v) + 0.0 for v in twist))
            for i, (name, description, twist, u) in enumerate(kept)]
