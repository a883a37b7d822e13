"""The NumPy target: ``<robot>_numpy.py`` (``module``), its expression printer (``printer``)
and ``symkin check``'s runner (``runner``)."""

from __future__ import annotations

from pathlib import Path

from symkin.description.names import read_reserved
from symkin.targets.base import Files, Target, load_module
from symkin.targets.numpy.module import render

__all__ = ["TARGET", "NumpyTarget", "render"]


class NumpyTarget(Target):
    name = "numpy"
    summary = "a Python module that imports only NumPy, broadcasting over batch dimensions"
    reserved = read_reserved(Path(__file__).parent / "reserved.toml")[0]
    marker = "\ndef prepare("

    def files(self, lowered, options) -> Files:
        return render(lowered.model, lowered=lowered)

    def check_file(self, robot_name: str) -> str:
        return f"{robot_name}_numpy.py"

    def runners(self, model, path: Path, folder: Path, notices: list[str]) -> list:
        from symkin.targets.numpy.runner import NumpyRunner

        return [NumpyRunner(load_module(path))]


TARGET = NumpyTarget()
