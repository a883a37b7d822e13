"""Robot descriptions: TOML files and built-in presets -> validated symbolic Robot."""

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
