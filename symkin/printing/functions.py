"""The function set every target emits, built once from the derived model.

    ik_local(twist)            u = J xi, or K^+ xi               (..., N)
    ik_global(pose, pose_dot)  u = J R(theta)^T q_dot, or K^+ ..  (..., N)
    fk_local(u)                xi = J# u                         (..., 3)
    fk_global(pose, u)         q_dot = f(q, u) = R(theta) J# u   (..., 3)
    jacobian_ik([steering])    J                                 (..., n_driven, 3)
    jacobian_fk([steering])    J#                                (..., 3, n_driven)
    (steering: only for robots with steered wheels)
    dfdq(pose, u)              df/dq                             (..., 3, 3)
    dfdu(pose, u)              df/du                             (..., 3, N)

Robots with steered wheels: the IK also returns the steering inputs (the last entries of u:
each independently steered wheel's angle, or a declared input that coupled wheels follow),
and the matrix functions also take them (``steering``, (..., n_steering)): in
NumPy as a required keyword after ``params``, in C as the argument after the parameters.
Robots with ``inverse = "contact"`` (derivation.contact_inverse): the IK is u = K^+ xi, the
Moore-Penrose inverse of the contact FK xi = K u; where K has rank < 3 the IK functions are
marked ``unachievable`` (the targets report a twist FK(IK(xi)) misses).
"""

from __future__ import annotations

import sympy as sp

from symkin.derivation.model import (
    POSE,
    POSE_DOT,
    POSE_UNITS,
    TWIST,
    TWIST_UNITS,
    KinematicModel,
    rotation,
)
from symkin.derivation.staged import Staged
from symkin.printing.spec import Argument, Block, FunctionSpec, MatVec, OutputSpec

__all__ = ["function_specs"]

_TWIST_NAMES = ("vx", "vy", "omega")
_POSE_DOT_UNITS = ("m/s", "m/s", "rad/s")


def function_specs(model: KinematicModel) -> list[FunctionSpec]:
    """The eight functions of the model, in the documented order."""
    n_in = len(model.inputs)
    n_drv = len(model.speeds)
    steered = bool(model.steers)
    input_names = tuple(s.name for s in model.inputs)

    twist = Argument("twist", TWIST, TWIST_UNITS, "body twist [vx, vy, omega]")
    pose = Argument("pose", POSE, POSE_UNITS, "world pose [x, y, theta]")
    pose_dot = Argument("pose_dot", POSE_DOT, _POSE_DOT_UNITS,
                        "world velocity [xdot, ydot, thetadot]")
    u = Argument("u", model.inputs, model.input_units,
                 "inputs: driven-wheel speeds" + (", then steering angles" if steered else ""))
    steering = Argument("steering", model.steers, ("rad",) * len(model.steers),
                        "steering inputs (angles of the steered wheels, or the inputs "
                        "coupled wheels follow)", keyword=True)
    u_out = OutputSpec("u", (n_in,), "inputs", input_names, model.input_units)
    twist_out = OutputSpec("twist", (3,), "body twist", _TWIST_NAMES, TWIST_UNITS)
    qdot_out = OutputSpec("pose_dot", (3,), "world velocity", ("xdot", "ydot", "thetadot"),
                          _POSE_DOT_UNITS)
    jsharp = Block(model.jsharp, matrix="Jsharp")
    to_twist = MatVec("Jsharp", model.speeds, TWIST)
    R = rotation(POSE[2])
    matrix_args = (steering,) if steered else ()
    specs: list[FunctionSpec] = []

    contact_ik = model.inverse.kind == "contact"
    if steered or contact_ik:
        ik_steps: tuple = (Block(model.ik),)
        ik_global_steps: tuple = (Block(model.ik_global),)
    else:
        J = Block(Staged.of(model.J), matrix="J")
        body = Block(Staged.of(R.T * sp.Matrix(POSE_DOT)), bind=TWIST)
        ik_steps = (J, MatVec("J", TWIST))
        ik_global_steps = (body, J, MatVec("J", TWIST))
    fail_ik = (
        "steering angle of a wheel whose contact point moves only along its axle is +-90 deg"
        if steered else ""
    )
    body_twist = r"\xi = R(\theta)^\top \dot q"
    if contact_ik:  # the formula without its side condition (K = S^T K_S, K = F C)
        ik_eq = model.inverse.latex.split(r",\quad")[0]
        ik_global_eq = ik_eq + r",\ " + body_twist
    elif steered:
        ik_eq = r"u = \begin{bmatrix} J(\beta_s) \xi \\ \beta_s(\xi) \end{bmatrix}"
        ik_global_eq = ik_eq + r",\ " + body_twist
    else:
        ik_eq, ik_global_eq = r"u = J \xi", r"u = J R(\theta)^\top \dot q"
    partial = model.inverse.partial
    specs.append(FunctionSpec(
        "ik_local", "Inverse kinematics in the body frame", ik_eq,
        (twist,), u_out, ik_steps, model.ik, fail_ik, unachievable=partial))
    specs.append(FunctionSpec(
        "ik_global", "Inverse kinematics from the world-frame velocity", ik_global_eq,
        (pose, pose_dot), u_out, ik_global_steps, model.ik_global, fail_ik,
        unachievable=partial))
    specs.append(FunctionSpec(
        "fk_local", "Forward kinematics in the body frame", r"\xi = J^{\#} u",
        (u,), twist_out, (jsharp, MatVec("Jsharp", model.speeds)), model.fk))
    specs.append(FunctionSpec(
        "fk_global", "Forward kinematics in the world frame",
        r"\dot q = f(q, u) = R(\theta) J^{\#} u", (pose, u), qdot_out,
        (jsharp, to_twist, Block(Staged.of(R * sp.Matrix(TWIST)))), model.fk_global))
    specs.append(FunctionSpec(
        "jacobian_ik", "IK Jacobian (wheel speeds per body twist)", r"J",
        matrix_args, OutputSpec("J", (n_drv, 3), "IK Jacobian"),
        (Block(Staged.of(model.J)),), Staged.of(model.J)))
    specs.append(FunctionSpec(
        "jacobian_fk", "FK matrix (body twist per wheel speed): " + model.forward.rule,
        model.forward.latex, matrix_args, OutputSpec("Jsharp", (3, n_drv), "FK matrix"),
        (Block(model.jsharp),), model.jsharp))
    dfdq = sp.Matrix(R * sp.Matrix(TWIST)).jacobian(sp.Matrix(POSE))
    specs.append(FunctionSpec(
        "dfdq", "State Jacobian of q_dot = f(q, u)", r"\partial f / \partial q",
        (pose, u), OutputSpec("A", (3, 3), "df/dq"),
        (jsharp, to_twist, Block(Staged.of(dfdq))), model.dfdq))
    specs.append(FunctionSpec(
        "dfdu", "Input Jacobian of q_dot = f(q, u)", r"\partial f / \partial u",
        (pose, u), OutputSpec("B", (3, n_in), "df/du"), (Block(model.dfdu),), model.dfdu))
    return specs
