"""The run to record for a calibration (``symkin calibrate --plan``): what no run can identify
is said first, and the excitation plan (``calibration.plan``) excites the rest."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError

if TYPE_CHECKING:
    from symkin.calibration.identify import Held
    from symkin.calibration.plan import Plan

__all__ = ["PlanOptions", "RunPlan", "plan_run"]


@dataclass(frozen=True)
class PlanOptions:
    """``params``: the parameters to identify by name (None: the defaults of a calibration,
    ``default_unknowns``); ``side``: the square's side, m (None: the plan's default)."""

    params: list[str] | None = None
    side: float | None = None


@dataclass(frozen=True)
class RunPlan:
    """``held``: the wanted parameters no run identifies (each with its reason); ``plan``:
    the excitation run for the others (None: no run identifies any of ``wanted``, the names
    asked for)."""

    robot: str
    wanted: list[str]
    held: list[Held]
    plan: Plan | None

    def require(self) -> Plan:
        """The plan, or the SymkinError saying that no run identifies any wanted parameter."""
        if self.plan is None:
            raise SymkinError(f"{self.robot}: no run identifies any of {', '.join(self.wanted)}")
        return self.plan


def plan_run(model: KinematicModel, options: PlanOptions) -> RunPlan:
    """The excitation run for ``model`` and what it cannot identify (an unknown parameter
    name is a SymkinError)."""
    from symkin.calibration.identify import identifiable
    from symkin.calibration.plan import excitation_plan
    from symkin.calibration.unknowns import default_unknowns, resolve_unknowns
    from symkin.runtime import casadi_module

    module = casadi_module(model)
    wanted = (default_unknowns(model, offset=False) if options.params is None
              else resolve_unknowns(model, options.params, offset=False))
    kept, held = identifiable(model, module, wanted)
    plan = excitation_plan(model, [u.name for u in kept],
                           **({"side": options.side} if options.side else {})) if kept else None
    return RunPlan(model.robot.name, [u.name for u in wanted], list(held), plan)
