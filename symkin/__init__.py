"""symkin: symbolic kinematics of wheeled mobile robots.

Pipeline (one sub-package per stage)::

    description/  TOML robot description -> Robot (validated, symbolic values)
    derivation/   Robot -> KinematicModel (J, C1, Sigma, J#, global forms, Jacobians, class)
    printing/     KinematicModel -> function specs -> CSE -> target-language strings
    targets/      strings -> Jinja2 templates (templates/<target>/) -> (filename, text) pairs
"""

from symkin.derivation import KinematicModel, derive
from symkin.description import Robot, list_presets, load_robot
from symkin.errors import SymkinError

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
