"""The MJCF target against the model: the wheel constraints read back from the compiled
MuJoCo model must be the model's rows.

From MuJoCo's compiled model at its initial state (chassis level, every joint at 0, i.e. the
steering angles 0): each wheel's contact point is its body's position less its radius along
z, its rolling direction d the body's x axis, its spin axis the hinge's axis; a Swedish
wheel's constrained direction is the axis of its bottom roller. The rows
d . v_contact / cos(gamma) (rolling, one per driven wheel) and n . v_contact (sliding, one per
fixed or steered standard wheel), written over the body twist, must equal the model's J and
the wheels' sliding rows at the nominal parameters, misalignments included.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import sympy as sp

from symkin.derivation.evaluate import numeric_matrix
from symkin.derivation.model import KinematicModel
from symkin.derivation.wheels import sliding_row
from symkin.description.schema import WheelType
from symkin.verify.reference import relative_error

__all__ = ["mjcf_rows", "model_rows", "mjcf_geometry_error"]


def _row(direction: np.ndarray, point: np.ndarray) -> np.ndarray:
    """[e_x, e_y, e . (z x p)]: the contact velocity along e of the body twist, (3,)."""
    return np.array([direction[0], direction[1],
                     direction[1] * point[0] - direction[0] * point[1]])


def mjcf_rows(model: KinematicModel, path: Path) -> np.ndarray:
    """Rolling rows of the driven wheels, then sliding rows of the fixed and steered wheels,
    read from the MJCF file at ``path`` (needs MuJoCo), shape (rows, 3)."""
    from symkin.physics.engine import mujoco_module

    mujoco = mujoco_module()
    mj = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    base = data.xpos[mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "chassis")].copy()

    def body(name: str) -> int:
        return mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, name)

    rolling, sliding = [], []
    for w in model.robot.wheels:
        if w.type is WheelType.CASTOR:
            continue
        b = body(f"wheel_{w.name}")
        frame = data.xmat[b].reshape(3, 3)  # columns: the body's axes in the world
        contact = data.xpos[b] - base  # the wheel's centre, straight above its contact point
        if w.type is WheelType.SWEDISH:
            axis = data.xaxis[mj.body_jntadr[body(f"roller0_{w.name}")]]  # the bottom roller
            if w.driven:
                rolling.append(_row(axis, contact) / float(axis @ frame[:, 0]))
            continue
        if w.driven:
            rolling.append(_row(frame[:, 0], contact))
        sliding.append(_row(frame[:, 1], contact))
    return np.array(rolling + sliding).reshape(-1, 3)


def model_rows(model: KinematicModel) -> np.ndarray:
    """The model's J (tangential speeds) and the wheels' sliding rows, both at the nominal
    parameters with the misalignments mounted and steering angles 0, in the order of
    ``mjcf_rows``, shape (rows, 3). (The model's own C1 is the nominal one: Sigma comes from
    the nominal wheels; the MJCF model is the physical robot.)"""
    values = {k: float(v) for k, v in model.robot.nominal(misaligned=True).items()}
    values.update({s: 0.0 for s in model.steers})
    j = numeric_matrix(model.J, values)
    if model.wheel_speed == "angular":  # rows of r phi_dot: undo the division by the radius
        radii = np.array([float(w.radius.xreplace(values)) for w in model.robot.driven])
        j = j * radii[:, None]
    sliding = [numeric_matrix(sliding_row(w, steer=sp.Integer(0)), values)
               for w in model.robot.wheels if w.type in (WheelType.FIXED, WheelType.STEERED)]
    return np.vstack([j, *sliding])


def mjcf_geometry_error(model: KinematicModel, path: Path) -> float:
    """Relative error between the MJCF model's wheel rows and the model's."""
    return relative_error(mjcf_rows(model, path), model_rows(model))
