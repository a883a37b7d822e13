"""printing.lowered: what printing computes once per model is a value printing owns (the
derivation layer's model is not written to), shared by the targets of one derive, and the
map of recent models is bounded."""

from __future__ import annotations

from symkin.derivation import derive
from symkin.description import load_robot
from symkin.printing import lowered as lowered_module
from symkin.printing.lowered import RECENT, Lowered, lowered
from symkin.printing.prepare import parameter_stage
from symkin.printing.steps import lowered_functions
from symkin.targets import render_targets


def test_rendering_writes_nothing_into_the_model():
    model = derive(load_robot("diffdrive"))
    render_targets(model, ["numpy", "c", "latex", "markdown"])
    # the model's own lazily derived matrices may be there; nothing of printing's
    assert "lowered" not in model._cache and "parameter_stage" not in model._cache
    assert ("document", "equations") not in model._cache


def test_the_targets_of_one_model_share_its_lowering():
    model = derive(load_robot("diffdrive"))
    shared = lowered(model)
    assert lowered(model) is shared
    assert parameter_stage(model) is shared.stage
    assert lowered_functions(model) == list(shared.functions)
    assert shared.part("x", lambda m: object()) is shared.part("x", lambda m: object())


def test_recent_models_only_are_kept():
    models = [derive(load_robot("diffdrive")) for _ in range(RECENT + 1)]
    first = lowered(models[0])
    for model in models[1:]:
        lowered(model)
    assert len(lowered_module._RECENT) <= RECENT
    assert lowered(models[0]) is not first  # dropped, computed again
    assert isinstance(lowered(models[0]), Lowered)
