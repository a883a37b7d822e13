"""The MJCF target against the model: the wheels read back from the compiled MuJoCo model
must be the model's.

From MuJoCo's compiled model at its initial state (chassis level, every joint at 0) with the
steering hinges at the wheels' angles for steering inputs 0 (0 for an independently steered
wheel, its coupling at 0 for a coupled one): each wheel's contact point is its body's
position, projected on the ground; its spin axis n is its spin hinge's axis and its rolling
direction d = n x z (a positive spin rolls it along d); a Swedish wheel's constrained
direction is the axis of its bottom roller. The rows d . v_contact / cos(gamma) (rolling, one
per driven wheel) and n . v_contact (sliding, one per fixed or steered standard wheel),
written over the body twist, must equal the model's J and the wheels' sliding rows at the
nominal parameters, misalignments included. Beside the rows: every wheel's centre height and
contact geometry are its radius, every roller of a Swedish wheel is its bottom roller turned
about the hub axis, each steering hinge is vertical with the wheel's range (its input's
limit, or the reach of its coupling within its inputs' limits) on the hinge and its servo,
and each input's actuator drives its own joint with gear 1 (``mjcf_problems``).
"""

from __future__ import annotations

import math
from pathlib import Path
from types import ModuleType

import numpy as np
import sympy as sp

from symkin.derivation.evaluate import numeric_matrix
from symkin.derivation.model import KinematicModel
from symkin.derivation.wheels import sliding_row
from symkin.errors import SymkinError, optional_module
from symkin.targets.mjcf.layout import Steering, steer_range
from symkin.targets.mjcf.writer import drive_actuator, steer_actuator
from symkin.wheels import WheelBody

__all__ = ["mjcf_rows", "model_rows", "mjcf_problems", "mujoco_module"]

_Z = np.array([0.0, 0.0, 1.0])


def mujoco_module() -> ModuleType:
    """The ``mujoco`` bindings, or a SymkinError saying how to install them."""
    return optional_module("mujoco", "the physics engine needs MuJoCo: pip install "
                           "'symkin[physics]' (the mujoco-core bindings)")


def _row(direction: np.ndarray, point: np.ndarray) -> np.ndarray:
    """[e_x, e_y, e . (z x p)]: the contact velocity along e of the body twist, (3,)."""
    return np.array([direction[0], direction[1],
                     direction[1] * point[0] - direction[0] * point[1]])


class _Compiled:
    """The MJCF file compiled and at its initial state, with lookups that fail loudly."""

    def __init__(self, path: Path, model: KinematicModel):
        self.mujoco = mujoco = mujoco_module()
        self.path = path
        try:
            self.mj = mujoco.MjModel.from_xml_path(str(path))
        except ValueError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "error"
            raise SymkinError(f"{path}: MuJoCo cannot load it: {first}") from None
        self.data = mujoco.MjData(self.mj)
        robot = model.robot
        angles = _zero_input_angles(model)
        for w, angle in zip(robot.steered, angles):  # the wheels at steering inputs 0
            self.data.qpos[self.mj.jnt_qposadr[self.id("joint", f"steer_{w.name}")]] = angle
        mujoco.mj_forward(self.mj, self.data)
        self.base = self.data.xpos[self.id("body", "chassis")].copy()

    def id(self, kind: str, name: str) -> int:
        obj = {"body": self.mujoco.mjtObj.mjOBJ_BODY, "joint": self.mujoco.mjtObj.mjOBJ_JOINT,
               "geom": self.mujoco.mjtObj.mjOBJ_GEOM,
               "actuator": self.mujoco.mjtObj.mjOBJ_ACTUATOR}[kind]
        index = self.mujoco.mj_name2id(self.mj, obj, name)
        if index < 0:
            raise SymkinError(f"{self.path}: no {kind} named {name!r} (not symkin's MJCF "
                              "model of this robot?)")
        return index

    def axis(self, joint: str) -> np.ndarray:
        return self.data.xaxis[self.id("joint", joint)].copy()

    def centre(self, body: str) -> np.ndarray:
        return self.data.xpos[self.id("body", body)] - self.base

    def ideal(self, wheel: str) -> bool:
        """Whether the wheel is an ideal Swedish wheel (a capsule on its spin hinge)."""
        geom = self.mujoco.mj_name2id(self.mj, self.mujoco.mjtObj.mjOBJ_GEOM, f"wheel_{wheel}")
        return geom >= 0 and int(self.mj.geom_type[geom]) == self.mujoco.mjtGeom.mjGEOM_CAPSULE

    def gear(self, actuator: str) -> float:
        return float(self.mj.actuator_gear[self.id("actuator", actuator), 0])


def _nominal(model: KinematicModel) -> dict[sp.Symbol, float]:
    return {k: float(v) for k, v in model.robot.defaults().items()}


def _zero_input_angles(model: KinematicModel) -> np.ndarray:
    """The steered wheels' angles (rad) at steering inputs 0 and the nominal parameters."""
    return Steering(model.robot, _nominal(model)).angles(np.zeros(len(model.steers)))


def _rows(model: KinematicModel, c: _Compiled) -> np.ndarray:
    rolling, sliding = [], []
    for w in model.robot.wheels:
        if w.kind.body is WheelBody.BALL:
            continue
        n = c.axis(f"spin_{w.name}")
        d = np.cross(n, _Z)
        contact = c.centre(f"wheel_{w.name}")
        if w.kind.body is WheelBody.ROLLERS and c.ideal(w.name):
            # the hinge is the rollers' free direction, d their axis; the hinge turns at
            # cos(gamma) times the wheel's rate, the actuator's gear 1 / cos(gamma)
            if w.driven:
                rolling.append(_row(d, contact) * c.gear(drive_actuator(w.name)))
            continue
        if w.kind.body is WheelBody.ROLLERS:
            axis = c.axis(f"roller0_{w.name}")  # the bottom roller
            if w.driven:
                rolling.append(_row(axis, contact) / float(axis @ d))
            continue
        if w.driven:
            rolling.append(_row(d, contact))
        sliding.append(_row(n, contact))
    return np.array(rolling + sliding).reshape(-1, 3)


def mjcf_rows(model: KinematicModel, path: Path) -> np.ndarray:
    """Rolling rows of the driven wheels, then sliding rows of the fixed and steered wheels,
    read from the MJCF file at ``path`` (needs MuJoCo), shape (rows, 3)."""
    return _rows(model, _Compiled(path, model))


def _rotate(vector: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation of ``vector`` about the unit ``axis`` by ``angle`` (rad)."""
    return (vector * math.cos(angle) + np.cross(axis, vector) * math.sin(angle)
            + axis * (axis @ vector) * (1 - math.cos(angle)))


def mjcf_problems(model: KinematicModel, path: Path) -> list[str]:
    """What in the MJCF model is not the robot beyond its rows (empty when all is well)."""
    c = _Compiled(path, model)
    mujoco, mj = c.mujoco, c.mj
    values = _nominal(model)
    problems = []
    for w in model.robot.wheels:
        if w.kind.body is WheelBody.BALL:
            continue
        radius = float(w.radius.xreplace(values))
        centre = c.centre(f"wheel_{w.name}")
        if abs(centre[2] - radius) > 1e-8 * max(1.0, radius):
            problems.append(f"wheel {w.name}: centre {centre[2]:.9g} m above the ground, "
                            f"radius {radius:.9g} m")
        if w.kind.body is WheelBody.ROLLERS and c.ideal(w.name):
            problems += _ideal_problems(c, w.name, radius)
        elif w.kind.body is WheelBody.ROLLERS:
            n = c.axis(f"spin_{w.name}")
            bottom = c.axis(f"roller0_{w.name}")
            for k in range(1, 1000):
                try:
                    body = c.id("body", f"roller{k}_{w.name}")
                except SymkinError:
                    break
                offset = c.data.xpos[body] - c.base - centre
                # the angle that brings roller k to the bottom, about the hub axis
                down = -_Z - n * (n @ -_Z)
                along = offset - n * (n @ offset)
                angle = math.atan2(float(n @ np.cross(along, down)), float(along @ down))
                turned = _rotate(c.data.xaxis[mj.body_jntadr[body]], n, angle)
                if np.max(np.abs(turned - bottom)) > 1e-6:
                    problems.append(f"wheel {w.name}: roller {k} is not the bottom roller "
                                    "turned about the hub (handedness?)")
                    break
        else:
            size = mj.geom_size[c.id("geom", f"wheel_{w.name}")]
            if abs(size[0] - radius) > 1e-8 * max(1.0, radius) or abs(size[2] - radius) > \
                    1e-8 * max(1.0, radius):
                problems.append(f"wheel {w.name}: contact geometry of radius {size[0]:.9g} "
                                f"m, the wheel's is {radius:.9g} m")
        if w.kind.steers:
            if np.max(np.abs(c.axis(f"steer_{w.name}") - _Z)) > 1e-9:
                problems.append(f"wheel {w.name}: the steering hinge is not vertical (+z)")
            reach = steer_range(model.robot, w, values)
            reach = math.pi if reach is None else reach
            joint = c.id("joint", f"steer_{w.name}")
            servo = c.id("actuator", steer_actuator(w.name))
            for what, limited, lo_hi in (
                    ("hinge range", mj.jnt_limited[joint], mj.jnt_range[joint]),
                    ("servo ctrlrange", mj.actuator_ctrllimited[servo],
                     mj.actuator_ctrlrange[servo])):
                if not limited or max(abs(lo_hi[0] + reach), abs(lo_hi[1] - reach)) > \
                        1e-8 * max(1.0, reach):
                    problems.append(f"wheel {w.name}: steering {what} "
                                    f"[{lo_hi[0]:.9g}, {lo_hi[1]:.9g}] rad, the wheel's "
                                    f"is +-{reach:.9g} rad")
    inputs = [(drive_actuator(w.name), f"spin_{w.name}") for w in model.robot.driven]
    inputs += [(steer_actuator(w.name), f"steer_{w.name}") for w in model.robot.steered]
    gears = {drive_actuator(w.name): 1.0 / math.cos(float(w.gamma.xreplace(values)))
             for w in model.robot.driven
             if w.kind.body is WheelBody.ROLLERS and c.ideal(w.name)}
    for actuator, joint in inputs:
        a = c.id("actuator", actuator)
        gear = gears.get(actuator, 1.0)
        if (mj.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT
                or mj.actuator_trnid[a, 0] != c.id("joint", joint)
                or abs(mj.actuator_gear[a, 0] - gear) > 1e-8 * gear):
            problems.append(f"actuator {actuator} does not drive joint {joint} with gear "
                            f"{gear:.9g}")
    return problems


def _ideal_problems(c: _Compiled, wheel: str, radius: float) -> list[str]:
    """An ideal Swedish wheel: a capsule of the wheel's radius along its spin hinge, touching
    the floor only through one contact pair with friction across the capsule alone."""
    mj = c.mj
    geom = c.id("geom", f"wheel_{wheel}")
    problems = []
    if abs(mj.geom_size[geom][0] - radius) > 1e-8 * max(1.0, radius):
        problems.append(f"wheel {wheel}: capsule of radius {mj.geom_size[geom][0]:.9g} m, "
                        f"the wheel's is {radius:.9g} m")
    along = c.data.geom_xmat[geom].reshape(3, 3)[:, 2]  # a capsule's axis is its z
    if abs(abs(float(along @ c.axis(f"spin_{wheel}"))) - 1.0) > 1e-9:
        problems.append(f"wheel {wheel}: the capsule is not along its spin hinge")
    pairs = [i for i in range(mj.npair) if geom in (mj.pair_geom1[i], mj.pair_geom2[i])]
    if mj.geom_contype[geom] or mj.geom_conaffinity[geom] or len(pairs) != 1:
        problems.append(f"wheel {wheel}: not one explicit contact pair with the floor")
    elif not (mj.pair_friction[pairs[0]][0] <= 1e-4 < mj.pair_friction[pairs[0]][1]):
        problems.append(f"wheel {wheel}: its contact pair's friction "
                        f"{mj.pair_friction[pairs[0]][:2]} is not free along the capsule "
                        "and held across it")
    return problems


def model_rows(model: KinematicModel) -> np.ndarray:
    """The model's J (tangential speeds) and the wheels' sliding rows, both at the nominal
    parameters with the misalignments mounted and steering inputs 0, in the order of
    ``mjcf_rows``, shape (rows, 3). (The model's own C1 is the nominal one: Sigma comes from
    the nominal wheels; the MJCF model is the physical robot.)"""
    values: dict[sp.Symbol, float] = {**_nominal(model), **{s: 0.0 for s in model.steers}}
    j = numeric_matrix(model.J, values)
    if model.wheel_speed == "angular":  # rows of r phi_dot: undo the division by the radius
        radii = np.array([float(w.radius.xreplace(values)) for w in model.robot.driven])
        j = j * radii[:, None]
    # steered wheels at their angle for steering inputs 0 (a coupling's at 0; 0 otherwise)
    sliding = [numeric_matrix(sliding_row(w), values)
               for w in model.robot.wheels if w.kind.slides]
    return np.vstack([j, *sliding])
