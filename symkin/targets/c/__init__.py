"""The C target: ``<robot>.h`` (``header``), its expression printer (``printer``) and
``symkin check``'s runner (``runner``: the header compiled with the system compiler)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from symkin.description.names import read_reserved
from symkin.targets.base import BrokenRunner, Files, Target
from symkin.targets.c.header import PRECISIONS, operation_counts, render

__all__ = ["TARGET", "CTarget", "COptions", "render", "operation_counts", "PRECISIONS"]


@dataclass(frozen=True)
class COptions:
    precision: str = "double"  # default real type of the header (<ROBOT>_REAL)


class CTarget(Target):
    name = "c"
    summary = "a header-only C99 library (no allocation, no globals), in double or float"
    reserved = read_reserved(Path(__file__).parent / "reserved.toml")[0]
    marker = "_prepare(const "
    Options = COptions

    def files(self, lowered, options: COptions) -> Files:
        return render(lowered.model, precision=options.precision, lowered=lowered)

    def check_file(self, robot_name: str) -> str:
        return f"{robot_name}.h"

    def runners(self, model, path: Path, folder: Path, notices: list[str]) -> list:
        from symkin.targets.c.runner import CRunner, find_c_compiler

        if find_c_compiler() is None:
            notices.append("c: skipped, no C compiler (cc, gcc or clang) found")
            return []
        try:
            return [CRunner(model, folder / "c", header=path)]
        except RuntimeError as exc:  # the header does not compile: every C check fails
            notices += [f"c: {line}" for line in CRunner.error_lines(exc)]
            return [BrokenRunner("c")]


TARGET = CTarget()
