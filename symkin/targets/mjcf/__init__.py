"""The MJCF target: ``<robot>.xml``, the robot as a MuJoCo model at its nominal parameters
(misalignments included, mounted physically), for the physics simulation and for users' own
tools. Writing it needs no MuJoCo (``writer``, with the wheels' placement in ``layout`` and the
physical values in ``settings``); ``symkin check`` loads it and reads the wheels back
(``readback``)."""

from __future__ import annotations

from pathlib import Path

from symkin.targets.base import Comparison, Files, Target
from symkin.targets.mjcf.writer import mjcf_xml

__all__ = ["TARGET", "MjcfTarget", "render", "TOLERANCE"]

TOLERANCE = 1e-8  # the file writes 9 significant digits


def render(model) -> Files:
    """[(file name, text)] of the MJCF model."""
    return [(f"{model.robot.name}.xml", mjcf_xml(model))]


class MjcfRunner:
    """The MJCF file compiled by MuJoCo: its wheel rows against the model's J and sliding
    rows, and any other disagreement (``readback.mjcf_problems``) as a failed row's notices."""

    name = "mjcf"
    functions = False

    def __init__(self, model, path: Path):
        self.model, self.path = model, path

    def comparisons(self) -> list[Comparison]:
        from symkin.targets.mjcf.readback import mjcf_problems, mjcf_rows, model_rows

        return [Comparison("MJCF wheels = rolling, sliding rows", mjcf_rows(self.model, self.path),
                           model_rows(self.model), TOLERANCE,
                           tuple(mjcf_problems(self.model, self.path)))]

    def defaults(self) -> None:
        return None


class MjcfTarget(Target):
    name = "mjcf"
    summary = "the robot as a MuJoCo model (MJCF) at its nominal parameters"

    def files(self, lowered, options) -> Files:
        return render(lowered.model)

    def check_file(self, robot_name: str) -> str:
        return f"{robot_name}.xml"

    def runners(self, model, path: Path, folder: Path, notices: list[str]) -> list:
        try:
            import mujoco  # noqa: F401
        except ImportError:
            notices.append("mjcf: skipped, MuJoCo is not installed (pip install "
                           "'symkin[physics]')")
            return []
        return [MjcfRunner(model, path)]


TARGET = MjcfTarget()
