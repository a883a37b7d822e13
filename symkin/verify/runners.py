"""Moved: each target's runner is ``symkin.targets.<target>.runner``, ``load_module`` is
``symkin.runtime``'s (re-exported here until every import follows)."""

from symkin.runtime import load_module
from symkin.targets.c.runner import (
    STRICT_C_FLAGS,
    CCompileError,
    CRunner,
    find_c_compiler,
    wrapper_source,
)
from symkin.targets.casadi.runner import CasadiRunner
from symkin.targets.numpy.runner import NumpyRunner

__all__ = ["load_module", "NumpyRunner", "CasadiRunner", "CRunner", "CCompileError",
           "find_c_compiler", "wrapper_source", "STRICT_C_FLAGS"]
