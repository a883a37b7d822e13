"""``symkin check``'s tests of the contact inverse (``robot.inverse = "contact"``), in every
target and in each function's ``_prepared`` variant: FK(IK(xi)) = xi for the achievable twists
xi = FK(u), and a twist whose FK(IK(xi)) misses it is reported (C ``ERR_UNACHIEVABLE``, the
Python modules' ``TwistNotAchievableWarning``).

Where the IK is the structural factorisation (rank K < min(3, n): a skid-steer), it is the
exact Moore-Penrose inverse with the misalignments at 0, so the achievable twists are taken
there; the other forms are exact at every sample.
"""

from __future__ import annotations

import math

from symkin.derivation.model import KinematicModel
from symkin.printing.functions import function_specs
from symkin.verify.reference import relative_error

__all__ = ["achievability_rows", "UNACHIEVABLE_AT"]

UNACHIEVABLE_AT = 1e-3  # a sample twist this far (relative) off the achievable set is reported


def _parameters(model: KinematicModel, params: dict[str, float]) -> dict[str, float]:
    """The sample's parameters, misalignments at 0 where the IK is exact only there."""
    if model.inverse.rank >= min(3, len(model.speeds)):
        return params
    return {**params, **{p.name: 0.0 for p in model.robot.parameters
                         if p.misalignment_of is not None}}


def achievability_rows(model: KinematicModel, runners: list, draws: list, kappas: list[float],
                       tolerance: float) -> list[tuple[str, str, float, float]]:
    """(check, target, error, tolerance) rows; none unless the IK is the contact inverse."""
    if model.inverse.kind != "contact":
        return []
    specs = {spec.name: spec for spec in function_specs(model)}
    ik, fk = specs["ik_local"], specs["fk_local"]
    rows = []
    for runner in runners:
        if not getattr(runner, "functions", False):
            continue
        for prepared in (False, True):
            suffix = "_prepared" if prepared else ""
            worst, missed = (0.0, tolerance), 0
            for s, kappa in zip(draws, kappas):
                p = _parameters(model, s.params)
                status, xi = runner.call(fk, [s.arrays["u"]], p, prepared=prepared)
                status_ik, u = runner.call(ik, [xi], p, prepared=prepared)
                status_fk, back = runner.call(fk, [u], p, prepared=prepared)
                ok = status == status_ik == status_fk == 0
                err = relative_error(back, xi) if ok else math.inf
                if err / (tolerance * kappa) > worst[0] / worst[1]:
                    worst = (err, tolerance * kappa)
                if model.inverse.partial:
                    twist = s.arrays["twist"]
                    status, u = runner.call(ik, [twist], p, prepared=prepared)
                    status, got = runner.call(fk, [u], p, prepared=prepared)
                    off = relative_error(got, twist) > UNACHIEVABLE_AT
                    if off and not runner.reports_unachievable(ik, [twist], p, prepared=prepared):
                        missed += 1
            rows.append((f"FK(IK(xi)) = xi, xi = FK(u){suffix}", runner.name, *worst))
            if model.inverse.partial:
                rows.append((f"unachievable twist reported{suffix}", runner.name,
                             float(missed), 0.0))
    return rows
