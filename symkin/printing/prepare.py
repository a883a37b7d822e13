"""The parameter stage: what depends only on the parameters, computed once.

A robot's parameters (geometry, radii, misalignments) are constant for hours while its wheel
speeds and pose change every control tick. The split is a binding-time analysis of the function
specs, the same for every target:

* a subexpression is *static* when every symbol it reads is a parameter or a static named term
  (``_j00 = sin(delta) + cos(delta)``, the Gram matrix, its inverse ...);
* each function's expressions are rewritten with their maximal static subexpressions replaced
  by *fields* (an Add or Mul with static and dynamic operands has its static operands grouped
  into one field: ``L*W*omega`` reads the field ``L*W``);
* ``prepare`` computes every field of every function from the parameters (one CSE over all of
  them), and the ``<function>_prepared`` variants read the fields instead of the parameters.

For a robot without steering, ``J`` and ``J#`` are entirely static, so ``fk_local_prepared`` is
a matrix-vector product with the prepared entries of ``J#`` (21 operations for a mecanum robot,
misaligned or not). Fields that are whole entries of a matrix are named after it
(``jsharp_0_1``), a parameter read as it is keeps its name, and other factors are ``k<n>``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import sympy as sp

from symkin.derivation.measure import node_count
from symkin.derivation.model import KinematicModel
from symkin.derivation.staged import Staged, Term
from symkin.printing.cse import LoweredFunction, lower
from symkin.printing.functions import function_specs
from symkin.printing.spec import Block, FunctionSpec, Loop, MatVec, OutputSpec

__all__ = ["Field", "ParameterStage", "parameter_stage", "build_parameter_stage"]


@dataclass(frozen=True)
class Field:
    """One prepared value: ``symbol`` (its name in every target) = ``expr`` of the parameters
    (and of the model's static named terms)."""

    symbol: sp.Symbol
    expr: sp.Expr
    description: str


@dataclass(frozen=True)
class ParameterStage:
    fields: tuple[Field, ...]
    prepare: LoweredFunction  # parameters -> every field, in order
    functions: tuple[LoweredFunction, ...]  # the prepared variants, in function_specs order

    @property
    def size(self) -> int:
        return len(self.fields)


# an expression of more nodes prints in more than 60 characters (most nodes are leaves of a
# character or more): not printed to find out
_SHOWN_NODES = 200


class _Fields:
    """Static subexpression -> field symbol, numbered in order of first use."""

    def __init__(self, parameters: tuple[sp.Symbol, ...], reserved: set[str]):
        self._parameters = set(parameters)
        self._reserved = set(reserved)
        self.by_expr: dict[sp.Expr, Field] = {}
        self._factors = 0

    def copy(self) -> _Fields:
        """A copy to try a split on (fields and expressions are immutable: the maps copied)."""
        other = copy.copy(self)
        other.by_expr, other._reserved = dict(self.by_expr), set(self._reserved)
        return other

    def _name(self, wanted: str) -> str:
        """``wanted``, or ``wanted_2``, ``wanted_3``, ... if a parameter or an argument
        component already has that name (no ``__``, which C++ reserves)."""
        name, n = wanted, 1
        while name in self._reserved:
            n += 1
            name = f"{wanted}_{n}"
        self._reserved.add(name)
        return name

    def of(self, expr: sp.Expr, entry: tuple[str, str] | None = None) -> sp.Expr:
        """The field that holds ``expr`` (numbers stay numbers); ``entry``: (name, what) when
        ``expr`` is a whole entry of a named matrix, so the field is named after it."""
        if expr.is_number:
            return expr
        field = self.by_expr.get(expr)
        if field is None:
            if expr in self._parameters:
                symbol, what = expr, f"the parameter {expr.name}"
            elif entry is not None:
                symbol, what = sp.Symbol(self._name(entry[0]), real=True), entry[1]
            else:
                symbol = sp.Symbol(self._name(f"k{self._factors}"), real=True)
                self._factors += 1
                shown = str(expr) if node_count(expr, _SHOWN_NODES) <= _SHOWN_NODES else ""
                what = (shown if shown and expr.free_symbols <= self._parameters
                        and len(shown) <= 60 else "a value of the parameters")
            field = Field(symbol, expr, what)
            self.by_expr[expr] = field
        return field.symbol


class _Splitter:
    """Rewrites expressions with their maximal static subexpressions replaced by fields."""

    def __init__(self, static: set[sp.Symbol], fields: _Fields):
        self.static = static
        self.fields = fields
        self._is_static: dict[sp.Basic, bool] = {}

    def is_static(self, expr: sp.Basic) -> bool:
        known = self._is_static.get(expr)
        if known is None:
            if expr.is_Atom:
                known = expr.is_number or expr in self.static
            else:
                known = all(self.is_static(a) for a in expr.args)
            self._is_static[expr] = known
        return known

    def split(self, expr: sp.Expr, entry: tuple[str, str] | None = None) -> sp.Expr:
        if self.is_static(expr):
            return self.fields.of(expr, entry)
        if expr.is_Atom:
            return expr
        args = [self.split(a) for a in expr.args if not self.is_static(a)]
        static = [a for a in expr.args if self.is_static(a)]
        if static and (expr.is_Add or expr.is_Mul):
            # group the static operands into one field (numbers alone stay inline)
            return expr.func(self.fields.of(expr.func(*static)), *args)
        if static:
            args = [self.split(a) if not self.is_static(a) else self.fields.of(a)
                    for a in expr.args]
        return expr.func(*args)


def _static_terms(specs: list[FunctionSpec], parameters: tuple[sp.Symbol, ...]
                  ) -> tuple[list[Term], set[sp.Symbol]]:
    """Every named term of the specs, in order, and the static symbols (parameters and the
    terms that read only static symbols)."""
    terms: dict[sp.Symbol, Term] = {}
    for spec in specs:
        for step in (*spec.steps, *(spec.prepared_steps or ())):
            staged = step.staged if isinstance(step, Block) else \
                step.body if isinstance(step, Loop) else None
            for t in staged.terms if staged is not None else ():
                terms.setdefault(t.symbol, t)
    static = set(parameters)
    for t in terms.values():
        if t.expr.free_symbols <= static:
            static.add(t.symbol)
    return [t for t in terms.values() if t.symbol in static], static


def _entry_name(step: Block, spec: FunctionSpec, index: int) -> tuple[str, str] | None:
    """(field name, description) for entry ``index`` of a block that is a matrix local or the
    function's returned matrix; None for bound locals."""
    if step.bind is not None:
        return None
    label = step.matrix or (spec.output.name if len(spec.output.shape) == 2 else None)
    if label is None:
        return None
    rows, cols = step.staged.shape
    i, j = divmod(index, cols)
    shown = {"Jsharp": "J#"}.get(label, label)
    return f"{label.lower()}_{i}_{j}", f"{shown}[{i}][{j}]"


def _prepared_spec(spec: FunctionSpec, splitter: _Splitter) -> FunctionSpec:
    """The prepared variant of ``spec``: where it has two orders (``prepared_steps``, J#
    formed, and ``steps``, J# u right to left), the one whose prepared form costs fewer
    operations per call (the matrix on a tie), tried on a copy of the fields."""
    steps = spec.prepared_steps
    if steps is not None:
        def cost(candidate: tuple) -> int:
            trial = _Splitter(splitter.static, splitter.fields.copy())
            return lower(_split_steps(spec, candidate, trial), ()).ops

        if cost(spec.steps) < cost(steps):
            steps = spec.steps
    return _split_steps(spec, steps or spec.steps, splitter)


def _split_steps(spec: FunctionSpec, chosen: tuple, splitter: _Splitter) -> FunctionSpec:
    steps = []
    for step in chosen:
        if isinstance(step, MatVec):
            steps.append(step)
            continue
        staged = step.staged if isinstance(step, Block) else step.body
        terms = tuple(Term(t.symbol, splitter.split(t.expr), t.latex)
                      for t in staged.terms if not splitter.is_static(t.symbol))
        value = [splitter.split(e, _entry_name(step, spec, k) if isinstance(step, Block)
                                else None) for k, e in enumerate(staged.value)]
        split = Staged.of(sp.Matrix(*staged.shape, value), terms)
        steps.append(replace(step, staged=split) if isinstance(step, Block)
                     else replace(step, body=split))
    return replace(spec, name=f"{spec.name}_prepared", steps=tuple(steps), prepared_steps=None)


def parameter_stage(model: KinematicModel) -> ParameterStage:
    """The fields, ``prepare`` and the prepared variant of every function (shared with the
    model's ``printing.lowered.Lowered``)."""
    from symkin.printing.lowered import lowered

    return lowered(model).stage


def build_parameter_stage(model: KinematicModel) -> ParameterStage:
    """The parameter stage of ``model``, computed (``parameter_stage`` shares it)."""
    specs = function_specs(model)
    parameters = model.parameters
    static_terms, static = _static_terms(specs, parameters)
    reserved = {s.name for s in parameters}
    for spec in specs:
        reserved |= {c.name for a in spec.arguments for c in a.components}
    fields = _Fields(parameters, reserved)
    splitter = _Splitter(static, fields)
    prepared = [_prepared_spec(spec, splitter) for spec in specs]
    field_list = tuple(fields.by_expr.values())
    symbols = tuple(f.symbol for f in field_list)
    value = Staged.of(sp.Matrix(len(field_list), 1, [f.expr for f in field_list]), static_terms)
    prepare_spec = FunctionSpec(
        "prepare", "Parameter stage: every value that depends only on the parameters",
        r"k = k(p)", (), OutputSpec("prepared", (len(field_list),), "prepared values",
                                    tuple(s.name for s in symbols)),
        (Block(value),), value)
    return ParameterStage(
        fields=field_list,
        prepare=lower(prepare_spec, parameters),
        functions=tuple(lower(spec, symbols) for spec in prepared),
    )
