"""Moved to ``symkin.calibration.recorder`` (a calibration log recorded in MuJoCo); this
re-export keeps ``examples/calibration/record_squares.py`` working until the integrator
points it there and removes this module."""

from symkin.calibration.recorder import record_log  # noqa: F401
