"""The Markdown target: ``<robot>.md`` (``text``), the LaTeX document's content as
GitHub-flavoured Markdown."""

from __future__ import annotations

from symkin.targets.base import Files, Target
from symkin.targets.markdown.text import escape_markdown, inline_math, prose, render

__all__ = ["TARGET", "MarkdownTarget", "render", "escape_markdown", "inline_math", "prose"]


class MarkdownTarget(Target):
    name = "markdown"
    summary = "the LaTeX document's content as GitHub-flavoured Markdown"

    def files(self, lowered, options) -> Files:
        return render(lowered.model)


TARGET = MarkdownTarget()
