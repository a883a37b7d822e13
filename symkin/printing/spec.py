"""Target-independent specification of the generated functions.

A function is a sequence of steps over named arguments:

* ``Block``: evaluate a staged matrix (after CSE) and either bind its entries (a column) to
  named locals, assemble it into a named matrix local, or return it;
* ``MatVec``: multiply a matrix local by a vector (an argument slice or locals).

Every target prints the same specs, so the function set, argument order and the split between
parameter-only work (done once per call) and per-sample work are decided here, once.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from symkin.derivation.staged import Staged

__all__ = ["Argument", "Block", "MatVec", "FunctionSpec", "OutputSpec"]


@dataclass(frozen=True)
class Argument:
    """A vector argument ``name`` of shape (..., len(components))."""

    name: str
    components: tuple[sp.Symbol, ...]
    units: tuple[str, ...]
    description: str
    keyword: bool = False  # Python: keyword-only after ``params`` (required, default None)

    @property
    def size(self) -> int:
        return len(self.components)


@dataclass(frozen=True)
class OutputSpec:
    name: str
    shape: tuple[int, ...]  # (n,) for a vector, (rows, cols) for a matrix
    description: str
    components: tuple[str, ...] = ()  # names of a vector's entries
    units: tuple[str, ...] = ()


@dataclass(frozen=True)
class Block:
    staged: Staged
    bind: tuple[sp.Symbol, ...] | None = None  # bind the entries to these locals
    matrix: str | None = None  # or assemble into this matrix local; neither: the output


@dataclass(frozen=True)
class MatVec:
    matrix: str
    vector: tuple[sp.Symbol, ...]
    bind: tuple[sp.Symbol, ...] | None = None  # None: the product is the output


@dataclass(frozen=True)
class FunctionSpec:
    name: str
    summary: str
    equation: str  # LaTeX
    arguments: tuple[Argument, ...]
    output: OutputSpec
    steps: tuple[Block | MatVec, ...]
    reference: Staged  # the model quantity the function computes (for verification)
    can_fail: str = ""  # when the result is undefined (documented; C returns an error code)
