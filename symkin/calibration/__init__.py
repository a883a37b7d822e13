"""Calibration from logged runs: misalignments, wheel radii, track, the time offset and the
tracked body's pose estimated by nonlinear least squares over the integrated odometry of
windows (``fit``), then over the whole run as a factor graph (``smoother``).

``read_log`` (a CSV file or a ROS 2 bag) -> ``Log``; ``calibrate(model, log, Options())`` ->
``Calibration`` (estimates, standard errors, correlations, what the log cannot identify and
why, residuals before and after); ``calibration.report`` prints and writes it.
"""

from __future__ import annotations

from pathlib import Path

from symkin.calibration.fit import Calibration, Options, calibrate
from symkin.calibration.log import Log
from symkin.derivation.model import KinematicModel

__all__ = ["read_log", "calibrate", "Options", "Calibration", "Log"]


def read_log(path: str, model: KinematicModel, counts_per_rev: float | None = None,
             joint_topic: str | None = None, pose_topic: str | None = None,
             counter_bits: int | None = None) -> Log:
    """A ``.csv`` file through ``csv_log``, anything else (a rosbag2 folder, ``.db3``,
    ``.mcap``) through ``bag_log``; topic names only apply to bags; ``counter_bits``: the
    encoder counter's width, to unwrap its counts."""
    if Path(path).suffix.lower() == ".csv":
        from symkin.calibration.csv_log import read_csv_log

        return read_csv_log(path, model, counts_per_rev, counter_bits)
    from symkin.calibration import bag_log

    return bag_log.read_bag_log(path, model, joint_topic or bag_log.DEFAULT_JOINT_TOPIC,
                                pose_topic or bag_log.DEFAULT_POSE_TOPIC, counts_per_rev,
                                counter_bits)
