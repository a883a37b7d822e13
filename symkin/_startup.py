"""How the ``symkin`` command starts (a program that imports symkin is not touched).

The command is ``main`` here: ``[project.scripts]`` and ``python -m symkin`` call it.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["frozen_imports", "main"]


@contextmanager
def frozen_imports() -> Iterator[None]:
    """Run the block (the command's imports) with the cyclic collector paused, then move what
    it made to the permanent generation and resume the collector.

    Importing SymPy creates about a million objects and no garbage: the collector's passes
    over them (some 0.07 s of a cold start) find nothing to free, and once frozen no later
    pass traverses them. Only for a process that ends after one command: a program that
    imports symkin keeps its collector as it was.
    """
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def main() -> int:
    """The ``symkin`` command: its imports under ``frozen_imports``, then ``symkin.cli.main``
    on ``sys.argv``; returns the exit status."""
    with frozen_imports():
        from symkin.cli import main as command
    return command()
