"""The derived model as ``verify-doc`` sees it, per robot a document names: the LaTeX
spellings of its symbols, the named quantities a document may use (J, J^#, Sigma, C_1, B,
R(theta), ...), a marker's NAME=EXPR options, the document's own symbols and definitions, the
``POINTS`` seeded sample points (parameters within the description's domain, as ``check``
draws them, at ``DIGITS`` digits) and the model's quantities at them (computed once per
robot and sample: the map lives as long as the document's check)."""

from __future__ import annotations

from dataclasses import dataclass, field

import mpmath
import sympy as sp

from symkin.derivation.model import KinematicModel, rotation
from symkin.targets.latex.printer import LatexNames
from symkin.verify.latex_symbols import MathError, Spellings, canonical_symbol
from symkin.verify.reference import draw_samples

__all__ = ["POINTS", "DIGITS", "OUTPUTS", "Definition", "RobotState", "prepare",
           "document_symbol", "sample_points", "model_quantity", "model_value",
           "couplings"]

POINTS = 5
DIGITS = 30
# the model vector each kind binds, and the named vector of it
OUTPUTS = {"ik": ("ik", "inputs"), "fk": ("fk", "twist"), "fk_global": ("fk_global",
            "pose_dot"), "ik_global": ("ik_global", "inputs")}


@dataclass
class Definition:
    """A document's ``define`` marker: its symbol, the expression, the marker's options."""

    symbol: sp.Symbol
    expr: sp.Expr
    overrides: list[tuple[list[sp.Symbol], sp.Expr]]
    line: int = 0  # where the document defines it


@dataclass
class RobotState:
    """A robot's model and the document's symbols and definitions for it."""

    model: KinematicModel
    spellings: Spellings
    named: set[str]
    expression_names: dict[str, sp.Expr]
    definitions: list[Definition] = field(default_factory=list)
    doc_symbols: dict[str, sp.Symbol] = field(default_factory=dict)
    samples: list[dict[sp.Symbol, sp.Float]] | None = None
    cache: dict = field(default_factory=dict)


def _spellings(model: KinematicModel) -> Spellings:
    names = LatexNames(model).names
    spellings: dict[str, sp.Symbol] = {}
    terms = {t.symbol for s in (model.jsharp, model.ik, model.ik_global, model.dfdq,
                                model.dfdu) for t in s.terms}
    for symbol, tex in names.items():
        if symbol in terms:
            continue  # a document defines the intermediate terms it uses
        try:
            spellings[canonical_symbol(tex)] = symbol
        except MathError:
            continue
    aliases = {"v_{x}": model.twist[0], "v_{y}": model.twist[1]}
    for i, symbol in enumerate(model.inputs):
        aliases[f"u_{{{i + 1}}}"] = symbol
    for p in model.robot.parameters:
        try:
            aliases[canonical_symbol(p.name)] = p.symbol
        except MathError:
            pass
    for spelling, symbol in aliases.items():
        spellings.setdefault(spelling, symbol)
    return Spellings(spellings)


def _named(model: KinematicModel, spellings: Spellings) -> set[str]:
    """The named quantities the document may use; a spelling the robot uses for a symbol
    (a parameter called J) stays that symbol."""
    named = {"J", "jsharp", "R", "R_T", "dfdq", "dfdu", "twist", "pose", "pose_dot", "inputs"}
    if model.sigma is not None:
        named.add("Sigma")
    if model.C1.rows:
        named.add("C1")
    if model.contact is not None:
        named.add("B")
    taken = {"J": ("J", "jsharp"), "R": ("R", "R_T"), "B": ("B",), "u": ("inputs",),
             "q": ("pose",), "C_{1}": ("C1",)}
    for spelling, names in taken.items():
        if spellings.get(spelling) is not None:
            named -= set(names)
    return named


def prepare(model: KinematicModel) -> RobotState:
    """A robot's state for checking a document: its spellings and named quantities."""
    spellings = _spellings(model)
    robot = model.robot
    expression_names: dict[str, sp.Expr] = {p.name: p.symbol for p in robot.parameters}
    expression_names.update({s.name: s for s in model.inputs})
    expression_names.update({s.name: s.symbol for s in robot.steering})
    return RobotState(model, spellings, _named(model, spellings), expression_names)


def document_symbol(state: RobotState, spelling: str) -> sp.Symbol:
    """The document's own symbol spelled ``spelling`` (made on first use, real)."""
    if spelling not in state.doc_symbols:
        state.doc_symbols[spelling] = sp.Symbol(f"doc[{spelling}]", real=True)
        state.spellings.names[spelling] = state.doc_symbols[spelling]
    return state.doc_symbols[spelling]


def sample_points(state: RobotState) -> list[dict[sp.Symbol, sp.Float]]:
    """The ``POINTS`` sample points (symbol -> value, ``DIGITS`` digits): parameters, twist,
    pose, its rates, inputs and steering angles; drawn once per robot."""
    if state.samples is None:
        model = state.model
        out = []
        for s in draw_samples(model, POINTS, seed=20261217):
            values: dict[sp.Symbol, sp.Float] = {
                p.symbol: sp.Float(repr(s.params[p.name]), DIGITS)
                for p in model.robot.parameters}
            for symbols, array in ((model.twist, s.arrays["twist"]),
                                   (model.pose, s.arrays["pose"]),
                                   (model.pose_dot, s.arrays["pose_dot"]),
                                   (model.inputs, s.arrays["u"])):
                for sym, v in zip(symbols, array):
                    values[sym] = sp.Float(repr(float(v)), DIGITS)
            for st, v in zip(model.robot.steering, s.arrays["steering"]):
                values.setdefault(st.symbol, sp.Float(repr(float(v)), DIGITS))
            out.append(values)
        state.samples = out
    return state.samples


def model_quantity(model: KinematicModel, name: str) -> sp.MatrixBase | object:
    """The model's quantity a document names (``named``: J, jsharp, R, R_T, Sigma, B, ...)."""
    if name == "R" or name == "R_T":
        matrix = rotation(model.pose[2])
        return matrix if name == "R" else matrix.T
    if name == "Sigma":
        return model.sigma
    if name == "B":
        return model.contact.B
    if name in ("twist", "pose", "pose_dot", "inputs"):
        return sp.Matrix(getattr(model, name))
    return getattr(model, name)


def model_value(state: RobotState, name: str, values: dict) -> mpmath.matrix:
    """The model quantity ``name`` at the sample ``values`` (30 digits)."""
    key = (name, tuple(sorted((str(k), str(v)) for k, v in values.items())))
    if key not in state.cache:
        quantity = model_quantity(state.model, name)
        if hasattr(quantity, "evaluate"):
            matrix = quantity.evaluate(values, DIGITS)
        else:
            matrix = sp.Matrix(quantity).xreplace(values).evalf(DIGITS)
        out = mpmath.matrix(matrix.rows, matrix.cols)
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                entry = matrix[i, j]
                if not entry.is_real or not entry.is_finite:
                    raise MathError(f"the model's {name} is not real at the sample point")
                out[i, j] = mpmath.mpf(sp.Float(entry, DIGITS)._mpf_)
        state.cache[key] = out
    return state.cache[key]


def couplings(state: RobotState) -> dict[str, sp.Expr]:
    """The coupled wheels' steering angles by their document spelling ``\\beta_{sX}``."""
    return {r"\beta_{s%s}" % w.label: w.coupling for w in state.model.robot.steered
            if w.coupling is not None}
