"""symkin: symbolic kinematics of wheeled mobile robots.

Pipeline (one sub-package per stage)::

    description/  TOML robot description -> Robot (validated, symbolic values)
    derivation/   Robot -> KinematicModel (J, C1, Sigma, J#, global forms, Jacobians, class)
    printing/     KinematicModel -> function specs -> CSE -> target-language strings
    targets/      strings -> Jinja2 templates (templates/<target>/) -> (filename, text) pairs
"""

import gc as _gc

# Importing SymPy creates about a million objects and no garbage: the cyclic collector's
# passes over them during the import (some 0.07 s of a cold start) find nothing to free, so
# it is paused until the imports are done (and left as it was).
_collecting = _gc.isenabled()
_gc.disable()
try:
    from symkin.derivation import KinematicModel, derive
    from symkin.description import Robot, list_presets, load_robot
    from symkin.errors import SymkinError
finally:
    if _collecting:
        _gc.enable()
    del _collecting

__version__ = "0.1.0"

__all__ = [
    "KinematicModel",
    "Robot",
    "SymkinError",
    "derive",
    "list_presets",
    "load_robot",
    "__version__",
]
