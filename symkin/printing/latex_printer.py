"""LaTeX printing of model quantities with the description's symbols.

Matrices are printed entry by entry into ``bmatrix`` environments so that a reader (and the
test suite, which parses every entry back) sees exactly the model's expressions.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.printing.latex import LatexPrinter

from symkin.derivation.model import POSE, POSE_DOT, TWIST, KinematicModel
from symkin.derivation.simplify import tidy
from symkin.derivation.staged import Staged

__all__ = ["LatexNames", "Display", "display", "latex_matrix"]

_FIXED_NAMES = {
    TWIST[0]: r"\dot{x}_{m}", TWIST[1]: r"\dot{y}_{m}", TWIST[2]: r"\omega",
    POSE[0]: "x", POSE[1]: "y", POSE[2]: r"\theta",
    POSE_DOT[0]: r"\dot{x}", POSE_DOT[1]: r"\dot{y}", POSE_DOT[2]: r"\dot{\theta}",
}
# above this many operations a form is shown through its named terms
_DIRECT_LIMIT = 260


class _Printer(LatexPrinter):
    """SymPy's LaTeX printer; the unit step is H (theta is the robot's heading here)."""

    def _print_Heaviside(self, expr: sp.Heaviside, exp: object = None) -> str:
        text = r"H\left(%s\right)" % self._print(expr.args[0])
        return f"{text}^{{{exp}}}" if exp else text


class LatexNames:
    """symbol -> LaTeX for every symbol a model's expressions can contain."""

    def __init__(self, model: KinematicModel):
        names: dict[sp.Symbol, str] = dict(_FIXED_NAMES)
        robot = model.robot
        for p in robot.parameters:
            names[p.symbol] = p.latex
        speed = "v" if model.wheel_speed == "tangential" else r"\dot{\varphi}"
        for w, s in zip(robot.driven, model.speeds):
            names[s] = f"{speed}_{{{w.label}}}"
        for w in robot.steered:
            names[w.steer] = r"\beta_{%s}" % w.label
        for staged in (model.jsharp, model.ik, model.ik_global, model.dfdq, model.dfdu):
            for t in staged.terms:
                names[t.symbol] = t.latex
        self.names = names
        self._printer = _Printer({"symbol_names": names, "inv_trig_style": "full"})

    def __call__(self, expr: sp.Expr) -> str:
        return self._printer.doprint(expr)


def latex_matrix(matrix: sp.MatrixBase, names: LatexNames) -> str:
    rows = [" & ".join(names(e) for e in matrix.row(i)) for i in range(matrix.rows)]
    return "\\begin{bmatrix}\n" + " \\\\\n".join(rows) + "\n\\end{bmatrix}"


@dataclass(frozen=True)
class Display:
    """A quantity as printed: named terms (symbol LaTeX, definition LaTeX) and the matrix."""

    key: str
    terms: tuple[tuple[str, str, str], ...]  # (term symbol name, its LaTeX, definition)
    matrix: str


def display(key: str, value: Staged | sp.MatrixBase, names: LatexNames, nominal: dict | None,
            expand: bool = True) -> Display:
    """Print ``value`` (at ``nominal`` substitutions if given): directly when small (and
    ``expand``), else through its named intermediate terms."""
    staged = value if isinstance(value, Staged) else Staged.of(value)
    if nominal is not None:
        staged = staged.subs(nominal)
    if not staged.terms:
        matrix = sp.Matrix(staged.value)
        return Display(key, (), latex_matrix(matrix.applyfunc(tidy) if nominal is not None
                                             else matrix, names))
    if nominal is not None and expand:
        expanded = staged.expanded()
        if sp.count_ops(expanded) <= 10 * _DIRECT_LIMIT:
            simplified = sp.Matrix(expanded).applyfunc(tidy)
            if sp.count_ops(simplified) <= _DIRECT_LIMIT:
                return Display(key, (), latex_matrix(simplified, names))
    tidy_terms = tuple(
        (t.symbol.name, names.names[t.symbol],
         names(tidy(t.expr) if nominal is not None else t.expr))
        for t in staged.terms
    )
    value_matrix = sp.Matrix(staged.value)
    return Display(key, tidy_terms, latex_matrix(value_matrix, names))
