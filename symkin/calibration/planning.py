"""The run to record for a calibration (``symkin calibrate --plan``): what no run can identify
is said first, and the excitation plan (``calibration.plan``) excites the rest."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.sim.primitives import SPEED, TURN_RATE

if TYPE_CHECKING:
    from symkin.calibration.identify import Held
    from symkin.calibration.plan import Plan

__all__ = ["PlanOptions", "RunPlan", "plan_run"]


@dataclass(frozen=True)
class PlanOptions:
    """``params``: the parameters to identify by name (None: the defaults of a calibration,
    ``default_unknowns``); ``side``: the square's side, m; ``speed``: the robot's top speed,
    m/s (None: the plan's defaults)."""

    params: list[str] | None = None
    side: float | None = None
    speed: float | None = None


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


def _reach(model: KinematicModel) -> float:
    """The driven wheels' largest distance from the base origin, m: a turn on the spot at
    omega rolls that wheel at omega times it."""
    import sympy as sp

    values = model.robot.defaults()
    return max(max(float(sp.sympify(sp.sqrt(w.x**2 + w.y**2)).xreplace(values).evalf())
                   for w in model.robot.driven), 1e-3)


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
    settings: dict[str, float] = {}
    if options.side:
        settings["side"] = options.side
    if options.speed:
        settings.update(speed=min(options.speed, SPEED),
                        turn_rate=min(TURN_RATE, options.speed / _reach(model)))
    plan = excitation_plan(model, [u.name for u in kept], **settings) if kept else None
    return RunPlan(model.robot.name, [u.name for u in wanted], list(held), plan)
