"""Moved to ``symkin.targets.mjcf.layout`` (re-exported here until every import follows)."""

from symkin.targets.mjcf.layout import *  # noqa: F403
from symkin.targets.mjcf.layout import __all__  # noqa: F401
