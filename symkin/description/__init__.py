"""Robot descriptions: TOML files and built-in presets -> validated symbolic Robot.

Module by module: ``loader`` (the tables, in order), ``fields`` (one field), ``expressions``
(the expression language), ``domain`` (the checks every set of values passes), ``names``,
``schema`` (the Robot). A wheel's own fields are its kind's (``symkin.wheels``); a URDF or
xacro file is ``symkin.urdf``'s, and ``symkin.load_robot`` takes all of them.
"""

from symkin.description.loader import list_presets, load_robot, parse_robot, preset_path
from symkin.description.schema import ForwardRule, Parameter, Robot, Wheel, WheelType

__all__ = [
    "ForwardRule",
    "Parameter",
    "Robot",
    "Wheel",
    "WheelType",
    "list_presets",
    "load_robot",
    "parse_robot",
    "preset_path",
]
