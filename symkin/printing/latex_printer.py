"""Moved to ``symkin.targets.latex.printer`` (re-exported here until every import follows)."""

from symkin.targets.latex.printer import *  # noqa: F403
from symkin.targets.latex.printer import __all__  # noqa: F401
