"""The run to record (``calibration.planning``): what no run identifies, and the plan."""

import pytest

from symkin import derive, load_robot
from symkin.calibration.planning import PlanOptions, plan_run
from symkin.errors import SymkinError


def test_a_differential_drive_plan_holds_the_misalignments_and_excites_the_rest():
    planned = plan_run(derive(load_robot("diffdrive")), PlanOptions(side=2.0))
    assert {h.name for h in planned.held} == {"delta_left", "delta_right"}
    plan = planned.require()
    assert "parameters: radius_left, radius_right, L" in plan.describe()


def test_no_identifiable_parameter_is_refused_after_the_reasons():
    planned = plan_run(derive(load_robot("diffdrive")), PlanOptions(params=["delta_left"]))
    assert [h.name for h in planned.held] == ["delta_left"] and planned.plan is None
    with pytest.raises(SymkinError, match="diffdrive: no run identifies any of delta_left"):
        planned.require()
