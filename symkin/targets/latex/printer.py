"""LaTeX printing of model quantities with the description's symbols, and of plain text.

Matrices are printed entry by entry into ``bmatrix`` environments so that a reader (and the
test suite, which parses every entry back) sees exactly the model's expressions. Nominal
forms are simplified with the bounded passes of ``symkin.derivation.simplify`` (never a
general ``simplify``).

Text fields (title, summary, reference, descriptions, units) are typeset with
``escape_text``: every character of ``TYPESETTABLE`` (symkin.description.schema: printable
ASCII, Latin-1 and a few typographic characters) prints as itself under ``[T1]{fontenc}`` and
``[utf8]{inputenc}``; the description loader refuses anything else.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp
from sympy.printing.latex import LatexPrinter

from symkin.description.schema import TYPESETTABLE
from symkin.printing.code_printing import TermOrder

if TYPE_CHECKING:
    from symkin.derivation.model import KinematicModel
    from symkin.derivation.simplify import Folding
    from symkin.derivation.staged import Staged

__all__ = ["LatexNames", "Display", "display", "latex_matrix", "escape_text", "TYPESETTABLE"]

# ASCII characters that are LaTeX syntax, as text
_ASCII_ESCAPES = {
    "\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&", "%": r"\%",
    "#": r"\#", "_": r"\_", "^": r"\textasciicircum{}", "~": r"\textasciitilde{}",
    "`": r"\textasciigrave{}",
}
# doubled characters that T1 fonts turn into ligatures (-- en dash, '' and ,, quotes, << and
# >> guillemets): kept apart
_LIGATURE_PAIRS = "-',<>"



def _fixed_names() -> dict[sp.Symbol, str]:
    from symkin.derivation.model import POSE, POSE_DOT, TWIST

    return {
        TWIST[0]: r"\dot{x}_{m}", TWIST[1]: r"\dot{y}_{m}", TWIST[2]: r"\omega",
        POSE[0]: "x", POSE[1]: "y", POSE[2]: r"\theta",
        POSE_DOT[0]: r"\dot{x}", POSE_DOT[1]: r"\dot{y}", POSE_DOT[2]: r"\dot{\theta}",
    }

# a nominal form is shown directly (every term substituted) when it has at most this many
# operations, or no more than through its named terms
_DIRECT_LIMIT = 260


def escape_text(text: str) -> str:
    """``text`` as LaTeX text that prints every character as written (``->`` stays ``->``,
    ``--`` two hyphens). Characters outside ``TYPESETTABLE`` (which the loader refuses)
    print as their code point, ``U+4E2D``."""
    out = []
    previous = ""
    for c in text:
        if c == previous and c in _LIGATURE_PAIRS:
            out.append("{}")
        if c in _ASCII_ESCAPES:
            out.append(_ASCII_ESCAPES[c])
        elif c in TYPESETTABLE:
            out.append(c)
        else:
            out.append(r"\texttt{U+%04X}" % ord(c))
        previous = c
    return "".join(out)


class _Printer(TermOrder, LatexPrinter):
    """SymPy's LaTeX printer (the order of a sum's terms memoised); the unit step is H
    (theta is the robot's heading here).

    Each distinct subexpression is printed once per printer: a document prints the same
    sums, products and numbers in many entries (the sum of a row of J# in every row of
    fk_global and df/dq, a wheel's constants in J, J#, df/du, ...). SymPy's printer is a
    function of the expression alone when called without keyword arguments (its settings are
    fixed at construction; a parent's context, brackets or a sign, is applied to the child's
    text by the parent), so the text is reused; calls with keyword arguments (a power's
    exponent passed to a function's printer) are printed each time. The table lives as long
    as the printer (a ``LatexNames``: one document)."""

    def __init__(self, settings: dict) -> None:
        super().__init__(settings)
        self._texts: dict[sp.Basic, str] = {}

    def _print(self, expr: object, **kwargs: object) -> str:
        # SymPy objects only (a Python True equals 1 as a key)
        if kwargs or not isinstance(expr, sp.Basic):
            return super()._print(expr, **kwargs)
        if expr not in self._texts:
            self._texts[expr] = super()._print(expr)
        return self._texts[expr]

    def _print_Heaviside(self, expr: sp.Heaviside, exp: object = None) -> str:
        text = r"H\left(%s\right)" % self._print(expr.args[0])
        return f"{text}^{{{exp}}}" if exp else text


class LatexNames:
    """symbol -> LaTeX for every symbol a model's expressions can contain."""

    def __init__(self, model: KinematicModel):
        names: dict[sp.Symbol, str] = _fixed_names()
        robot = model.robot
        for p in robot.parameters:
            names[p.symbol] = p.latex
        speed = "v" if model.wheel_speed == "tangential" else r"\dot{\varphi}"
        for w, s in zip(robot.driven, model.speeds):
            names[s] = f"{speed}_{{{w.label}}}"
        for w in robot.steered:
            if w.steer is not None:
                names[w.steer] = r"\beta_{%s}" % w.label
        for s in robot.steering:
            names[s.symbol] = s.latex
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
    """A quantity as printed: named terms (symbol name, its LaTeX, definition LaTeX), a scalar
    factor in front of the matrix ("" for none) and the matrix."""

    key: str
    terms: tuple[tuple[str, str, str], ...]
    matrix: str
    factor: str = ""


def _ops(matrix: sp.MatrixBase) -> int:
    from symkin.derivation.simplify import operations

    return sum(operations(e) for e in matrix)


def _direct(staged: Staged) -> tuple[sp.Matrix | None, Staged]:
    """The value with every term substituted and tidied when every entry stays small and the
    whole has at most ``_DIRECT_LIMIT`` operations or no more than through its terms (None
    otherwise); and ``staged`` with its value tidied."""
    from symkin.derivation.simplify import operations, tidy_expanded

    terms = sum(operations(t.expr) for t in staged.terms)
    # the tidied value has at most the operations of the untidied one: a direct form above
    # this budget loses both comparisons below
    budget = max(_DIRECT_LIMIT, terms + _ops(staged.value))
    direct = tidy_expanded(staged, budget)
    if direct is None:
        return None, _tidy_value(staged)
    ops = _ops(direct)
    if ops <= budget:
        return direct, staged
    staged = _tidy_value(staged)  # compared with the value as it would be shown
    return (direct if ops <= terms + _ops(staged.value) else None), staged


def _tidy_value(staged: Staged) -> Staged:
    from symkin.derivation.simplify import tidy
    from symkin.derivation.staged import Staged

    return Staged(staged.terms, sp.ImmutableMatrix(sp.Matrix(staged.value).applyfunc(tidy)))


def _common_denominator(matrix: sp.MatrixBase) -> sp.Symbol | None:
    """A term symbol D such that every term of every nonzero entry is divided by D once."""
    entries = [e for e in matrix if e != 0]
    if len(entries) < 2:
        return None
    first = sp.Add.make_args(entries[0])[0]
    candidates = sorted((f.base for f in sp.Mul.make_args(first)
                         if f.is_Pow and f.exp == -1 and f.base.is_Symbol),
                        key=sp.default_sort_key)
    for d in candidates:
        inverse = 1 / d
        if all(inverse in sp.Mul.make_args(t) for e in entries for t in sp.Add.make_args(e)):
            return d
    return None


def _factor_out(matrix: sp.MatrixBase, names: LatexNames) -> tuple[str, sp.Matrix]:
    d = _common_denominator(matrix)
    if d is None:
        return "", sp.Matrix(matrix)
    scaled = sp.Matrix(matrix).applyfunc(
        lambda e: sp.Add(*[t * d for t in sp.Add.make_args(e)]))
    return r"\frac{1}{%s}" % names(d), scaled


def display(key: str, value: Staged | sp.MatrixBase, names: LatexNames,
            nominal: Folding | None, expand: bool = True, simplify: bool = False) -> Display:
    """Print ``value``: at the substitutions of ``nominal`` if given (a ``Folding``, which the
    displays of one document share; terms and entries tidied, shown directly when small and
    ``expand``), else as derived (entries of a plain matrix tidied if ``simplify``). A term
    symbol that divides every entry is written in front, 1/Delta."""
    from symkin.derivation.simplify import tidy
    from symkin.derivation.staged import Staged

    staged = value if isinstance(value, Staged) else Staged.of(value)
    if nominal is not None:
        staged = nominal.staged(staged, value=False, inline=expand)
        if staged.terms and expand:
            direct, staged = _direct(staged)
            if direct is not None:
                return Display(key, (), latex_matrix(direct, names))
        else:
            staged = _tidy_value(staged)
    elif simplify and not staged.terms:
        staged = Staged.of(sp.Matrix(staged.value).applyfunc(tidy))
    terms = tuple((t.symbol.name, names.names[t.symbol], names(t.expr)) for t in staged.terms)
    factor, matrix = _factor_out(staged.value, names) if staged.terms else ("", staged.value)
    return Display(key, terms, latex_matrix(matrix, names), factor)
