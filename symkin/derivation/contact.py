"""The contact-consistent forward model (``robot.forward = "contact"``).

A robot whose wheel constraints cannot all hold at once (a skid-steer's parallel fixed
wheels, a misaligned axle, parallel-linkage steering) slips. The model takes the body twist
that minimises the weighted squared contact-point velocity residuals of every wheel, each in
m/s:

    r_roll,i  = a_i . xi - u_i        (driven wheel i: contact velocity along the wheel minus
                                       its commanded tangential speed r_i phi_dot_i)
    r_slide,j = b_j . xi              (fixed or steered wheel j: contact velocity across it)

    xi = argmin  sum r_roll,i^2 + w sum r_slide,j^2  =  (A^T A + w B^T B)^-1 A^T D u

with a_i, b_j the rolling and sliding rows at the actual angles (misalignment, steering and
coupled steering included), D = diag(r_i) for wheel speeds in rad/s (identity for m/s), and
w = ``lateral_weight``, the ratio of lateral to longitudinal contact stiffness. Where the
constraints are consistent the residuals vanish and the model is the ideal one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from symkin.derivation.inverse import entry_terms, gram, inverse
from symkin.derivation.staged import Staged, TermNamer
from symkin.description.schema import Robot

__all__ = ["ContactRows", "contact_jsharp", "effective_track"]


@dataclass(frozen=True)
class ContactRows:
    """The residual rows of the contact model: ``A`` (n_driven, 3) rolling rows (tangential,
    m/s per twist), ``scale`` (1, n_driven) the factor from an input to its tangential speed
    (1, or r_i for rad/s), ``B`` (n_sliding, 3) sliding rows, ``weight`` the symbol w."""

    A: sp.ImmutableMatrix
    scale: sp.ImmutableMatrix
    B: sp.ImmutableMatrix
    weight: sp.Symbol


def contact_jsharp(rows: ContactRows, namer: TermNamer) -> Staged:
    """J# = (A^T A + w B^T B)^-1 A^T D over named terms, shape (3, n_driven)."""
    n = rows.A.rows
    stacked = entry_terms(sp.Matrix.vstack(rows.A, rows.B), namer, "k", "K")
    weights = [sp.Integer(1)] * n + [rows.weight] * rows.B.rows
    inv = inverse(gram(stacked, namer, weights=weights), namer)
    a_t = stacked.value[:n, :].T * sp.diag(*rows.scale)
    return inv.product(inv.value, a_t)


def layout_centre(robot: Robot) -> tuple[sp.Expr, sp.Expr]:
    """The mean contact point (x, y) of ``robot``'s wheels (symbolic, m)."""
    n = len(robot.wheels)
    return (sp.expand(sum((w.x for w in robot.wheels), sp.Integer(0)) / n),
            sp.expand(sum((w.y for w in robot.wheels), sp.Integer(0)) / n))


def effective_track(robot: Robot, centred: bool = False) -> tuple[sp.Expr, sp.Expr] | None:
    """(geometric track T, multiplier chi) of a skid-steer robot under the contact model,
    at zero misalignment: omega = (v_right - v_left) / (chi T) when every wheel of a side turns
    at that side's speed. ``None`` unless every wheel is fixed and driven, rolls along the body
    x axis, the sides have as many wheels, and the layout is centred (sum x = sum y = 0).

    From the normal equations with rows [1, 0, -y_i] (rolling) and [0, 1, x_i] (sliding):
    omega = -sum y_i u_i / (sum y_i^2 + w sum x_i^2), so with Y = sum of the left wheels' y and
    n wheels a side, T = 2 Y / n and chi = n (sum y^2 + w sum x^2) / (2 Y^2): ROS 2's
    ``wheel_separation_multiplier``, the effective-track (ICR) coefficient of Mandow et al.
    (2007).

    ``centred``: the layout is taken about its mean contact point (``layout_centre``), so a
    layout that is off the origin (or slightly asymmetric, a 1 mm difference of front and rear
    axle) is not refused; the caller says how far the centre is from the origin.
    """
    w = robot.lateral_weight
    wheels = robot.wheels
    if w is None or not all(x.kind.fixed_axle and x.driven for x in wheels):
        return None
    nominal = {k: float(v) for k, v in robot.nominal().items()}
    for wheel in wheels:  # rolling forward along +x: rows [sin psi, -cos psi, ..] = [1, 0, ..]
        psi = float((wheel.alpha + wheel.beta).xreplace(nominal))
        if abs(math.cos(psi)) > 1e-12 or math.sin(psi) < 0:
            return None
    left = [x for x in wheels if float(x.y.xreplace(nominal)) > 0]
    right = [x for x in wheels if float(x.y.xreplace(nominal)) < 0]
    if len(left) != len(right) or len(left) + len(right) != len(wheels):
        return None
    cx, cy = layout_centre(robot)
    if not centred and (cx != 0 or cy != 0):
        return None
    cx, cy = (cx, cy) if centred else (sp.Integer(0), sp.Integer(0))
    n = len(left)
    y_left = sp.expand(sum((x.y - cy for x in left), sp.Integer(0)))
    squares = sp.expand(sum(((x.y - cy)**2 + w * (x.x - cx)**2 for x in wheels),
                            sp.Integer(0)))
    return sp.expand(2 * y_left / n), sp.expand(n * squares / (2 * y_left**2))
