"""Target-independent specification of the generated functions.

A function is a sequence of steps over named arguments:

* ``Block``: evaluate a staged matrix (after CSE) and either bind its entries (a column) to
  named locals, assemble it into a named matrix local, or return it;
* ``MatVec``: multiply a matrix local by a vector (an argument slice or locals);
* ``Loop``: repeat a staged column a fixed number of times, each time assigning it to the
  state locals it reads (bound by an earlier block): a fixed iteration, printed as a loop.

Every target prints the same specs, so the function set, argument order and the split between
parameter-only work (done once per call) and per-sample work are decided here, once; so are the
parameters' default values and what the generated code says of a calibrated one
(``default_values``, ``calibration_preamble``).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from symkin.derivation.staged import Staged
from symkin.description.schema import Parameter, Robot

__all__ = ["Argument", "Block", "MatVec", "Loop", "FunctionSpec", "OutputSpec", "DefaultValue",
           "default_values", "steer_limit_values", "calibration_preamble"]


@dataclass(frozen=True)
class DefaultValue:
    """A parameter's default in generated code: ``value`` (exact, SI units, the parameter's
    unit) is the ``[calibration]`` value where the description has one (measured in
    ``source``), else the nominal one (``source`` None)."""

    parameter: Parameter
    value: sp.Expr
    source: str | None = None

    @property
    def shown(self) -> str:
        """The default as a comment shows it (15 significant digits, the parameter's unit)."""
        return format(float(self.value), ".15g")

    @property
    def nominal(self) -> str:
        """The nominal value as a comment shows it (15 significant digits)."""
        return format(float(self.parameter.value), ".15g")

    @property
    def note(self) -> str:
        """What a comment says of a calibrated default (``calibrated from run1.csv (nominal
        0.1)``); empty for a nominal one."""
        if self.source is None:
            return ""
        return f"calibrated from {self.source} (nominal {self.nominal})"


def default_values(robot: Robot) -> list[DefaultValue]:
    """The defaults of ``robot``'s parameters, in their order (``Robot.defaults``)."""
    defaults = robot.defaults()
    return [DefaultValue(p, defaults[p.symbol],
                         robot.calibrated_from if p.name in robot.calibration else None)
            for p in robot.parameters]


def steer_limit_values(robot: Robot) -> dict[str, float | None]:
    """Steering input name -> its limit in rad (None: unlimited), as the Python modules state
    them (STEER_LIMITS)."""
    return {s.name: None if limit is None else float(limit)
            for s, limit in robot.steer_limits.items()}


def calibration_preamble(robot: Robot) -> str:
    """The preamble's line of a calibrated robot's generated files ("" if not calibrated)."""
    if not robot.calibration:
        return ""
    return ("Calibrated: the parameter defaults carry values calibrated from "
            f"{robot.calibrated_from}.")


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
class Loop:
    state: tuple[sp.Symbol, ...]  # locals bound before the loop, reassigned by each pass
    body: Staged  # one pass: its value (a column) is the next state
    count: int
    note: str  # what the passes do (the loop's comment)


@dataclass(frozen=True)
class FunctionSpec:
    name: str
    summary: str
    equation: str  # LaTeX
    arguments: tuple[Argument, ...]
    output: OutputSpec
    steps: tuple[Block | MatVec | Loop, ...]
    reference: Staged  # the model quantity the function computes (for verification)
    can_fail: str = ""  # when the result is undefined (documented; C returns an error code)
    note: str = ""  # what every target's documentation of the function adds (one sentence)
    # an IK that returns the nearest achievable twist's inputs where the twist is not
    # achievable: every target compares FK of its result with the request and reports it
    # (NumPy/CasADi TwistNotAchievableWarning, C <ROBOT>_ERR_UNACHIEVABLE)
    unachievable: bool = False
    # the steps the prepared variant splits, where they differ (printing.order: the direct
    # function evaluates J# u right to left, the prepared one multiplies the prepared J#)
    prepared_steps: tuple[Block | MatVec | Loop, ...] | None = None
