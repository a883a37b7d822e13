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
    wheel_angles(steering)     each steered wheel's angle        (..., n_steered)
    (only for robots with steered wheels)
    wheel_speeds(rates)        each driven wheel's r_i phidot_i  (..., n_driven)

Robots with steered wheels: the IK also returns the steering inputs (the last entries of u:
each independently steered wheel's angle, or a declared input that coupled wheels follow),
and the matrix functions also take them (``steering``, (..., n_steering)): in
NumPy as a required keyword after ``params``, in C as the argument after the parameters.
``wheel_angles`` takes them first (as ``ik_local`` takes the twist) and returns the steering
angle of every steered wheel, in the description's order: a coupled wheel's ``steer_angle``
(e.g. exact Ackermann), an independently steered wheel's own input. It is the angle its
steering joint is set to (the axle at beta + angle + delta from the line to the wheel: the
mounting misalignment delta is not commanded). Robots without steered wheels have no such
function.
Robots with ``inverse = "contact"`` (derivation.contact_inverse): the IK is u = K^+ xi, the
Moore-Penrose inverse of the contact FK xi = K u; where K has rank < 3 the IK functions are
marked ``unachievable`` (the targets report a twist FK(IK(xi)) misses). With steering inputs
the IK returns [u; sigma*], sigma* the steering of least residual (derivation.steered_inverse).
"""

from __future__ import annotations

from dataclasses import replace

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
from symkin.printing.order import product_steps, right_to_left
from symkin.printing.spec import Argument, Block, FunctionSpec, Loop, MatVec, OutputSpec

__all__ = ["function_specs"]

_TWIST_NAMES = ("vx", "vy", "omega")
_WHEEL_ANGLES_NOTE = (
    "A coupled wheel's angle is its steer_angle of the inputs (e.g. exact Ackermann), an "
    "independently steered wheel's its own input: the angle its steering joint is set to (the "
    "axle at beta + angle + delta from the line to the wheel, the misalignment delta not "
    "commanded). Only the inputs have limits (a wheel with a steer_angle declares none), so "
    "the inputs are tested against them, not the angles.")
_POSE_DOT_UNITS = ("m/s", "m/s", "rad/s")
_WHEEL_SPEEDS_NOTE = (
    "The one place encoder rates become wheel speeds: each rate times its wheel's radius "
    "(the calibrated radius_<wheel> where the description has one), so that a calibration "
    "reaches the odometry through fk_local(wheel_speeds(rates)).")


def function_specs(model: KinematicModel) -> list[FunctionSpec]:
    """The functions of the model, in the documented order (eight, and ``wheel_angles`` for
    a robot with steered wheels)."""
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
    # J# u: right to left where cheaper (printing.order), the prepared variants J# formed
    chained = right_to_left(model.jsharp, model.speeds)
    fk_steps, fk_prepared = product_steps(model.jsharp, "Jsharp", model.speeds,
                                          chained=chained)
    to_twist, to_twist_prepared = product_steps(model.jsharp, "Jsharp", model.speeds, TWIST,
                                                chained=chained)
    R = rotation(POSE[2])
    matrix_args = (steering,) if steered else ()
    specs: list[FunctionSpec] = []

    contact_ik = model.inverse.kind == "contact"
    body = Block(Staged.of(R.T * sp.Matrix(POSE_DOT)), bind=TWIST)
    iterated = model.ik_iterated
    if iterated is not None:  # the start, the loop, the result; in ik_global from R^T q_dot
        ik_steps: tuple = (Block(iterated.before, bind=iterated.state),
                           Loop(iterated.state, iterated.body, iterated.count, iterated.note),
                           Block(iterated.after))
        ik_global_steps: tuple = (body, *ik_steps)
    elif steered or contact_ik:
        ik_steps = (Block(model.ik),)
        ik_global_steps = (Block(model.ik_global),)
    else:
        J = Block(Staged.of(model.J), matrix="J")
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
        (u,), twist_out, fk_steps, model.fk, prepared_steps=fk_prepared))
    rotate = Block(Staged.of(R * sp.Matrix(TWIST)))
    specs.append(FunctionSpec(
        "fk_global", "Forward kinematics in the world frame",
        r"\dot q = f(q, u) = R(\theta) J^{\#} u", (pose, u), qdot_out,
        (*to_twist, rotate), model.fk_global, prepared_steps=(*to_twist_prepared, rotate)))
    specs.append(FunctionSpec(
        "jacobian_ik", "IK Jacobian (wheel speeds per body twist)", r"J",
        matrix_args, OutputSpec("J", (n_drv, 3), "IK Jacobian"),
        (Block(Staged.of(model.J)),), Staged.of(model.J)))
    specs.append(FunctionSpec(
        "jacobian_fk", "FK matrix (body twist per wheel speed): " + model.forward.rule,
        model.forward.latex, matrix_args, OutputSpec("Jsharp", (3, n_drv), "FK matrix"),
        (Block(model.jsharp),), model.jsharp))
    dfdq = sp.Matrix(R * sp.Matrix(TWIST)).jacobian(sp.Matrix(POSE))
    df = Block(Staged.of(dfdq))
    specs.append(FunctionSpec(
        "dfdq", "State Jacobian of q_dot = f(q, u)", r"\partial f / \partial q",
        (pose, u), OutputSpec("A", (3, 3), "df/dq"),
        (*to_twist, df), model.dfdq, prepared_steps=(*to_twist_prepared, df)))
    specs.append(FunctionSpec(
        "dfdu", "Input Jacobian of q_dot = f(q, u)", r"\partial f / \partial u",
        (pose, u), OutputSpec("B", (3, n_in), "df/du"), (Block(model.dfdu),), model.dfdu))
    if steered:
        specs.append(_wheel_angles(model, replace(steering, keyword=False)))
    specs.append(_wheel_speeds(model))
    return specs


def _wheel_speeds(model: KinematicModel) -> FunctionSpec:
    """Each driven wheel's tangential speed (m/s) from its angular rate (rad/s, an encoder's
    rate): the rate times the wheel's radius, a calibrated ``radius_<wheel>`` where the
    description has one. The one place encoder rates become the speeds the kinematics take
    (with tangential wheel speeds, the default, the radii appear nowhere else)."""
    wheels = model.robot.driven
    rates = tuple(sp.Symbol(f"phidot_{w.name}", real=True) for w in wheels)
    speeds = Staged.of(sp.Matrix([sp.sympify(w.radius) * rate
                                  for w, rate in zip(wheels, rates)]))
    return FunctionSpec(
        "wheel_speeds", "Tangential speed of each driven wheel from its angular rate",
        r"v_i = r_i \dot\varphi_i",
        (Argument("rates", rates, ("rad/s",) * len(wheels),
                  "driven wheels' angular rates (encoders)"),),
        OutputSpec("speeds", (len(wheels),), "tangential speeds of the driven wheels",
                   tuple(f"v_{w.name}" for w in wheels), ("m/s",) * len(wheels)),
        (Block(speeds),), speeds, note=_WHEEL_SPEEDS_NOTE)


def _wheel_angles(model: KinematicModel, steering: Argument) -> FunctionSpec:
    """Each steered wheel's steering angle from the steering inputs (``Wheel.steering``: a
    coupled wheel's expression, an independently steered wheel's input). The only limits the
    description declares are the inputs' (a wheel with a ``steer_angle`` has no
    ``steer_limit``: the loader refuses one), so the targets test the inputs, not the angles
    (the inner wheel of exact Ackermann legitimately turns further than the input)."""
    wheels = model.robot.steered
    angles = Staged.of(sp.Matrix([w.steering for w in wheels]))
    return FunctionSpec(
        "wheel_angles", "Steering angle of each steered wheel from the steering inputs",
        r"\beta_{s,i} = \beta_{s,i}(\sigma)", (steering,),
        OutputSpec("angles", (len(wheels),), "steering angles of the steered wheels",
                   tuple(w.name for w in wheels), ("rad",) * len(wheels)),
        (Block(angles),), angles, note=_WHEEL_ANGLES_NOTE)
