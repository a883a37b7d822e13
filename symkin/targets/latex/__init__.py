"""The LaTeX target: ``<robot>.tex`` (``tex``), the document's content shared with the Markdown
target (``document``) and the LaTeX printer of both (``printer``)."""

from __future__ import annotations

from symkin.targets.base import Files, Target
from symkin.targets.latex.document import equations
from symkin.targets.latex.tex import render

__all__ = ["TARGET", "LatexTarget", "render", "equations"]


class LatexTarget(Target):
    name = "latex"
    summary = "a standalone LaTeX document of the derived model"

    def files(self, lowered, options) -> Files:
        return render(lowered.model)


TARGET = LatexTarget()
