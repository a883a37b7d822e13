"""Moved to ``symkin.paper`` (the report sits above ``sim`` and ``physics``); this re-export
keeps ``symkin/cli.py``'s imports working until the integrator points them at
``symkin.paper`` and removes this module."""

from symkin.paper import PaperSettings, write_paper  # noqa: F401
