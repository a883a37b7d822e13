"""Moved to ``symkin.targets.mjcf.writer`` (re-exported here until every import follows)."""

from symkin.targets.mjcf.writer import *  # noqa: F403
from symkin.targets.mjcf.writer import __all__  # noqa: F401
