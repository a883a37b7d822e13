"""``symkin check``'s runner of the NumPy module: one sample through the imported module."""

from __future__ import annotations

from types import ModuleType

import numpy as np

from symkin.printing.spec import FunctionSpec
from symkin.targets.base import flags_ignored, warns_unachievable

__all__ = ["NumpyRunner"]


class NumpyRunner:
    name = "numpy"
    functions = True

    def __init__(self, module: ModuleType):
        self.module = module

    def call(self, spec: FunctionSpec, args: list, params: dict, prepared: bool = False
             ) -> tuple[int, np.ndarray]:
        """(0, value); ``prepared``: called with ``prepare(params)`` in place of params."""
        with flags_ignored(self.module):
            value = self._invoke(spec, args, params, prepared)
        return 0, np.asarray(value, dtype=float)

    def reports_unachievable(self, spec: FunctionSpec, args: list, params: dict,
                             prepared: bool = False) -> bool:
        return warns_unachievable(self.module,
                                  lambda: self._invoke(spec, args, params, prepared))

    def _invoke(self, spec: FunctionSpec, args: list, params: dict, prepared: bool):
        if prepared:
            params = self.module.prepare(params)
        return getattr(self.module, spec.name)(
            **{a.name: v for a, v in zip(spec.arguments, args)}, params=params)

    def defaults(self) -> dict[str, float]:
        return dict(self.module.DEFAULT_PARAMS)

    def comparisons(self) -> list:
        return []
