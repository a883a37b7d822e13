"""Which unknowns a model and a log can separate, and why not the others.

Two tests, each admitting the unknowns in order of precedence (time offset, radii, lengths,
misalignments) and holding an unknown at its nominal value when its effect lies in the span
of those already admitted:

- structural (no log can separate them): the sensitivity of the body twist to the unknowns
  over rich random inputs, at the nominal values and at values moved by a few error scales.
  An unknown with no effect at either point does not enter the forward kinematics; one with
  no effect at the nominal values but an effect elsewhere whose sign does not matter (the
  model is even in it, e.g. a differential drive's misalignment, which enters through cos
  delta) carries no first-order information at its nominal 0;
- on the log: the same test on the Jacobian of the weighted window residuals, each column
  scaled by its unknown's error scale, with the reason read from the log (it never turns, it
  never moves sideways, its speeds never change).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symkin.calibration.unknowns import Unknown
from symkin.description.schema import ForwardRule

__all__ = ["Held", "identifiable", "structural", "on_log", "span_test"]

_RANK_TOL = 1e-7  # structural: relative size of an effect that is numerically nothing
_LOG_TOL = 1e-3  # on a log: an effect below this fraction of the largest is not separable


@dataclass(frozen=True)
class Held:
    """An unknown held at its nominal value: ``reason`` in words, ``partners`` the admitted
    unknowns whose effect it repeats (empty when it has none of its own)."""

    name: str
    reason: str
    partners: tuple[str, ...] = ()


def span_test(columns: np.ndarray, names: list[str], tol: float
              ) -> tuple[list[int], dict[int, tuple[str, ...]]]:
    """Greedy admission of the columns (m, n) in order: (admitted indices, {rejected index:
    the admitted names it depends on}). A column is rejected when its part orthogonal to the
    admitted ones is below ``tol`` times the largest column norm."""
    norms = np.linalg.norm(columns, axis=0)
    top = float(norms.max()) if norms.size else 0.0
    admitted: list[int] = []
    rejected: dict[int, tuple[str, ...]] = {}
    for k in range(columns.shape[1]):
        col = columns[:, k]
        if admitted:
            basis = columns[:, admitted]
            coef, *_ = np.linalg.lstsq(basis, col, rcond=None)
            perp = col - basis @ coef
        else:
            coef, perp = np.zeros(0), col
        if top == 0.0 or np.linalg.norm(perp) <= tol * top:
            weight = np.abs(coef) * np.linalg.norm(columns[:, admitted], axis=0) if admitted \
                else np.zeros(0)
            partners = tuple(names[admitted[i]] for i in np.flatnonzero(
                weight > 1e-3 * max(float(np.linalg.norm(col)), 1e-300)))
            rejected[k] = partners
        else:
            admitted.append(k)
    return admitted, rejected


def _sensitivity_function(model, module, unknowns: list[Unknown], defaults: dict[str, float],
                          radii: np.ndarray) -> ca.Function:
    """S(z, u) = d twist / d z (3, n_unknowns) for one input u, time offset excluded."""
    z = ca.SX.sym("z", len(unknowns))
    names = [u.name for u in unknowns]
    params = ca.vertcat(*[z[names.index(n)] if n in names else defaults[n]
                          for n in module.PARAM_NAMES])
    u = ca.SX.sym("u", len(model.inputs))
    scale = [z[names.index(f"radius_{w.name}")] / radii[i] if f"radius_{w.name}" in names
             else 1.0 for i, w in enumerate(model.robot.driven)]
    n = len(model.speeds)
    actual = ca.vertcat(*[u[i] * scale[i] for i in range(n)], u[n:])
    twist = module.functions("SX")["fk_local"](actual, params)
    return ca.Function("sensitivity", [z, u], [twist, ca.jacobian(twist, z)])


def structural(model, module, unknowns: list[Unknown], defaults: dict[str, float],
               radii: np.ndarray, steer_limits: list[float], seed: int = 7
               ) -> tuple[list[Unknown], list[Held]]:
    """(the unknowns any log could separate, those held with the reason)."""
    # the time offset and the tracked body are not the model's: the log decides them
    outside = ("time_offset", "extrinsic")
    rest = [u for u in unknowns if u.kind not in outside]
    if not rest:
        return list(unknowns), []
    fn = _sensitivity_function(model, module, rest, defaults, radii)
    rng = np.random.default_rng(seed)
    n_speed, n_steer = len(model.speeds), len(model.steers)
    samples = []
    for _ in range(4 * (len(rest) + 3)):
        speeds = rng.uniform(-1.0, 1.0, n_speed)
        steer = [rng.uniform(-0.9, 0.9) * (lim if math.isfinite(lim) else 1.2)
                 for lim in steer_limits]
        samples.append(np.concatenate([speeds, steer]) if n_steer else speeds)
    nominal = np.array([u.nominal for u in rest])
    moved = nominal + 3.0 * np.array([u.scale for u in rest]) * rng.choice([-1.0, 1.0],
                                                                         len(rest))
    scales = np.array([u.scale for u in rest])

    def stacked(point: np.ndarray) -> np.ndarray:
        blocks = [np.array(fn(point, s)[1]) for s in samples]
        return np.vstack(blocks) * scales[None, :]

    at_nominal, at_moved = stacked(nominal), stacked(moved)
    names = [u.name for u in rest]
    top = max(float(np.linalg.norm(at_moved, axis=0).max()), 1e-300)
    absent = {k for k in range(len(rest)) if np.linalg.norm(at_moved[:, k]) <= _RANK_TOL * top}
    # even in it and without effect at nominal: no first-order information, whatever it
    # shares with others at values far from nominal
    even = {k for k in range(len(rest)) if k not in absent and _even(fn, rest, moved, k, samples)
            and np.linalg.norm(at_nominal[:, k]) <= _RANK_TOL * top}
    order = [k for k in range(len(rest)) if k not in absent and k not in even]
    reasons: dict[int, Held] = {}
    admitted_m, rejected_m = span_test(at_moved[:, order], [names[k] for k in order], _RANK_TOL)
    for i, partners in rejected_m.items():
        reasons[order[i]] = Held(names[order[i]], f"its effect on the odometry is the same as "
                                 f"changing {_join(partners)}, for every motion: no log can "
                                 "separate them", partners)
    admitted = [order[i] for i in admitted_m]
    kept_n, rejected_n = span_test(at_nominal[:, admitted], [names[k] for k in admitted],
                                   _RANK_TOL)
    for i, partners in rejected_n.items():
        reasons[admitted[i]] = Held(
            names[admitted[i]], f"at the nominal values its effect on the odometry is the same "
            f"as changing {_join(partners)}, for every motion (they enter the model together, "
            "e.g. as a sum): no log can separate them", partners)
    admitted = [admitted[i] for i in kept_n]
    for k in absent:
        reasons[k] = Held(names[k], "it does not enter the forward kinematics (with tangential "
                          "wheel speeds): no log can show it")
    sign = "the model depends on it only through an even function: the sign of it has no " \
           "effect at all"
    for k in even:
        basis = at_moved[:, admitted]
        partners: tuple[str, ...] = ()
        if admitted:
            coef, *_ = np.linalg.lstsq(basis, at_moved[:, k], rcond=None)
            perp = at_moved[:, k] - basis @ coef
            if np.linalg.norm(perp) <= 1e-6 * np.linalg.norm(at_moved[:, k]):
                weight = np.abs(coef) * np.linalg.norm(basis, axis=0)
                partners = tuple(names[admitted[i]] for i in np.flatnonzero(
                    weight > 1e-3 * np.linalg.norm(at_moved[:, k])))
        if partners:
            reasons[k] = Held(names[k], f"its effect on the odometry is the same as changing "
                              f"{_join(partners)}, for every motion: no log can separate them; "
                              + sign, partners)
        else:
            reasons[k] = Held(names[k], sign + ", so at its nominal value 0 a log carries no "
                              "first-order information about it")
    if model.robot.forward is not ForwardRule.CONTACT:
        hint = ("; the contact model (--model contact), in which a misaligned wheel makes the "
                "robot drift sideways, can identify it")
        for k, h in reasons.items():
            if rest[k].kind == "misalignment" and k not in absent:
                reasons[k] = Held(h.name, h.reason + hint, h.partners)
    held = [reasons[k] for k in sorted(reasons)]
    keep = [u for u in unknowns if u.kind in outside] + [rest[k] for k in admitted]
    return sorted(keep, key=lambda u: u.precedence), held


def identifiable(model, module, unknowns: list[Unknown]) -> tuple[list[Unknown], list[Held]]:
    """``structural`` at the model's defaults, radii and steering limits (what any log of
    ``model``'s robot could separate)."""
    from symkin.calibration.unknowns import nominal_radii

    robot = model.robot
    limits = [float(lim) if lim is not None else math.inf
              for lim in (robot.steer_limits[s] for s in robot.steer_inputs)]
    defaults = {name: float(value) for name, value in module.DEFAULT_PARAMS.items()}
    return structural(model, module, unknowns, defaults, np.array(nominal_radii(robot)),
                      limits)


def _even(fn: ca.Function, rest: list[Unknown], point: np.ndarray, k: int,
          samples: list[np.ndarray]) -> bool:
    """Whether flipping unknown k's deviation from nominal leaves every twist unchanged."""
    if rest[k].kind != "misalignment" or rest[k].nominal != 0.0:
        return False
    flipped = point.copy()
    flipped[k] = -point[k]
    for s in samples:
        a, b = np.array(fn(point, s)[0]), np.array(fn(flipped, s)[0])
        if not np.allclose(a, b, rtol=1e-10, atol=1e-12):
            return False
    return True


def on_log(jacobian: np.ndarray, weights: np.ndarray, unknowns: list[Unknown],
           facts: dict[str, float]) -> tuple[list[Unknown], list[Held]]:
    """The unknowns this log separates: ``jacobian`` (m, n) of the residuals, ``weights`` (m,)
    the rows' weights; ``facts`` what the log holds (``turning`` total |heading change|,
    rad; ``sideways`` body-frame lateral travel, m; ``travel`` path length, m; ``speed_change``
    the largest change of wheel speed, m/s)."""
    scaled = jacobian * np.sqrt(weights)[:, None] * np.array([u.scale for u in unknowns])
    names = [u.name for u in unknowns]
    admitted, rejected = span_test(scaled, names, _LOG_TOL)
    held = [Held(unknowns[k].name, _log_reason(unknowns[k], partners, unknowns, facts),
                 partners) for k, partners in rejected.items()]
    return [unknowns[k] for k in admitted], held


def _log_reason(u: Unknown, partners: tuple[str, ...], unknowns: list[Unknown],
                facts: dict[str, float]) -> str:
    kinds = {v.name: v.kind for v in unknowns}
    turning = math.degrees(facts.get("turning", 0.0))
    if u.kind == "time_offset":
        return ("the log's speeds barely change (the largest change of a wheel speed is "
                f"{facts.get('speed_change', 0.0):.3g} m/s), so a time offset has no effect: "
                "give --time-offset SECONDS")
    if facts.get("travel", 0.0) < 1e-3 and abs(turning) < 1.0:
        return "the robot does not move in the log"
    if u.kind == "extrinsic":
        if partners:
            return (f"on this log its effect is the same as changing {_join(partners)}: a "
                    "tracked body off the base frame would show in them (give --params "
                    "without them to estimate the body's pose instead)")
        if u.name == "body_yaw":
            return ("the log barely drives: a yawed tracked body shows as the base moving "
                    "off its heading; drive straight runs")
        return (f"the log barely turns ({turning:.3g} deg of heading change in all): the "
                "tracked body's offset from the base shows only as the base turns; drive "
                "turns")
    if turning < 10.0 and (u.kind in ("parameter", "radius") or any(
            kinds.get(p) in ("parameter", "radius") for p in partners)):
        return (f"the log barely turns ({turning:.3g} deg of heading change in all): a "
                "straight-line-only log cannot separate the radii from the track (the track "
                "and half-lengths act only through turning); drive turns both ways (symkin "
                "calibrate --plan)")
    if facts.get("sideways", 0.0) < 0.05 and facts.get("holonomic", 0.0):
        return (f"the log never moves sideways ({facts.get('sideways', 0.0):.3g} m in all): "
                "drive lateral and diagonal moves (symkin calibrate --plan)")
    if partners:
        return (f"on this log its effect is the same as changing {_join(partners)}: drive "
                "the excitation run of symkin calibrate --plan")
    return "it has no effect on this log: drive the excitation run of symkin calibrate --plan"


def _join(names: tuple[str, ...]) -> str:
    if not names:
        return "nothing"
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
