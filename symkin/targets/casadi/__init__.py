"""The CasADi target: ``<robot>_casadi.py`` (``module``), its expression printer
(``printer``) and ``symkin check``'s runner (``runner``)."""

from __future__ import annotations

from pathlib import Path

from symkin.description.names import read_reserved
from symkin.targets.base import Files, Target, load_module
from symkin.targets.casadi.module import render

__all__ = ["TARGET", "CasadiTarget", "render"]


class CasadiTarget(Target):
    name = "casadi"
    summary = "a Python module that builds casadi.Function objects (SX, or MX on request)"
    # the NumPy and CasADi modules share one group of names (numpy/reserved.toml)
    reserved = read_reserved(Path(__file__).parents[1] / "numpy" / "reserved.toml")[0]
    marker = "\ndef _build_prepare("

    def files(self, lowered, options) -> Files:
        return render(lowered.model, lowered=lowered)

    def check_file(self, robot_name: str) -> str:
        return f"{robot_name}_casadi.py"

    def runners(self, model, path: Path, folder: Path, notices: list[str]) -> list:
        from symkin.targets.casadi.runner import CasadiRunner

        return [CasadiRunner(load_module(path))]


TARGET = CasadiTarget()
