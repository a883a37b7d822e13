"""What printing makes of a model, once: the CSE'd functions and the parameter stage.

``Lowered`` is a value owned by whoever asked for it (the derivation layer's model is never
written to); its parts are computed on first use. ``lowered(model)`` returns the one of a
recent model, so that the targets of one ``derive`` (rendered one call each) share it: a
bounded map of the last ``RECENT`` models, not a cache that grows with the process.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from functools import cached_property
from typing import TYPE_CHECKING, Any

from symkin.derivation.model import KinematicModel

if TYPE_CHECKING:
    from symkin.printing.cse import LoweredFunction
    from symkin.printing.prepare import ParameterStage

__all__ = ["Lowered", "lowered", "RECENT"]

RECENT = 4  # models whose lowering is kept (a derive renders one; the fuzz a few at a time)


class Lowered:
    """The printing layer's view of ``model``: ``functions`` (every function of
    ``printing.functions``, CSE'd), ``stage`` (the parameter stage), and ``part(key,
    build)`` for what a target derives from them once (the document's equations)."""

    def __init__(self, model: KinematicModel):
        self.model = model
        self._parts: dict[str, Any] = {}

    @cached_property
    def functions(self) -> tuple[LoweredFunction, ...]:
        from symkin.printing.cse import lower
        from symkin.printing.functions import function_specs

        return tuple(lower(spec, self.model.parameters) for spec in function_specs(self.model))

    @cached_property
    def stage(self) -> ParameterStage:
        from symkin.printing.prepare import build_parameter_stage

        return build_parameter_stage(self.model)

    def part(self, key: str, build: Callable[[KinematicModel], Any]) -> Any:
        """``build(model)``, computed once per ``Lowered`` under ``key``."""
        if key not in self._parts:
            self._parts[key] = build(self.model)
        return self._parts[key]


# id(model) -> (model, its Lowered); the model is held so that its id is not reused
_RECENT: OrderedDict[int, tuple[KinematicModel, Lowered]] = OrderedDict()


def lowered(model: KinematicModel) -> Lowered:
    """The ``Lowered`` of ``model``, shared with the last calls for the same model object."""
    key = id(model)
    hit = _RECENT.get(key)
    if hit is not None and hit[0] is model:
        _RECENT.move_to_end(key)
        return hit[1]
    result = Lowered(model)
    _RECENT[key] = (model, result)
    while len(_RECENT) > RECENT:
        _RECENT.popitem(last=False)
    return result
