"""``symkin check``'s runner of the CasADi module: one sample through its casadi.Functions."""

from __future__ import annotations

from types import ModuleType

import numpy as np

from symkin.printing.spec import FunctionSpec
from symkin.targets.base import flags_ignored, warns_unachievable

__all__ = ["CasadiRunner"]


class CasadiRunner:
    name = "casadi"
    functions = True

    def __init__(self, module: ModuleType):
        self.module = module

    def call(self, spec: FunctionSpec, args: list, params: dict, prepared: bool = False
             ) -> tuple[int, np.ndarray]:
        """(0, value); ``prepared``: ``<name>_prepared`` with ``prepare(params)``."""
        with flags_ignored(self.module):
            value = self._invoke(spec, args, params, prepared)
        return 0, np.array(value, dtype=float).reshape(spec.output.shape)

    def reports_unachievable(self, spec: FunctionSpec, args: list, params: dict,
                             prepared: bool = False) -> bool:
        return warns_unachievable(self.module,
                                  lambda: self._invoke(spec, args, params, prepared))

    def _invoke(self, spec: FunctionSpec, args: list, params: dict, prepared: bool):
        positional = [v for a, v in zip(spec.arguments, args) if not a.keyword]
        keyword = [v for a, v in zip(spec.arguments, args) if a.keyword]
        values = self.module.params_vector(params)
        if prepared:
            fn, values = getattr(self.module, f"{spec.name}_prepared"), self.module.prepare(values)
        else:
            fn = getattr(self.module, spec.name)
        return fn(*positional, values, *keyword)

    def defaults(self) -> dict[str, float]:
        return dict(self.module.DEFAULT_PARAMS)

    def comparisons(self) -> list:
        return []
