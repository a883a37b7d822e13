r"""A marker's options: values, symbol maps and the conventions of the document.

Each option is ``NAME=VALUE``:

* ``delta=EXPR``: every misalignment; ``NAME=EXPR``: a parameter or an input by its
  description name (a parameter's constant value is validated as ``--set`` validates it), or
  a symbol of the document by its LaTeX spelling (``k=L+W``). EXPR is a description expression
  (symkin.description.expressions), never evaluated as code.
* ``SPELLING=NAME`` where NAME is one of the robot's symbols (``\dot\varphi_1=v_front_left``):
  the document's symbol *is* that symbol (bound where the relation computes it).
* ``SPELLING=QUANTITY`` (``\mathcal{V}=twist``, ``\dot\xi_I=pose_dot``, ``\dot\phi=u``,
  ``H=J``): the document's name for a model vector or matrix, in the document's conventions;
  a vector's entries ``SPELLING_1``, ``SPELLING_2``, ... (or by wheel label) too.
* ``order=W,W,...``: the document's order of the driven wheels, by wheel name or label.
* ``speeds=rad/s`` (or ``m/s``): the unit of the document's wheel speeds (a wheel's angular
  speed is its rim speed over its radius).
* ``twist=A,B,C``: the document's order of the body twist, of ``vx``, ``vy``, ``omega``
  (Modern Robotics writes ``omega,vx,vy``).
* ``rotation=world_to_body``: the document's ``R(\theta)`` maps world to body (Siegwart et
  al.'s), the transpose of the model's; ``body_to_world`` is the default.

Conventions act on the document's side only: the document's input vector is ``U u`` (the
model's inputs ``u`` reordered and scaled), its twist vector ``X xi``, its J ``U_s J X^T``,
its J^# ``X J^# U_s^{-1}``, Sigma ``X Sigma``, C_1 ``C_1 X^T``, df/du ``df/du U^{-1}``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.domain import domain_problems, parameter_problem
from symkin.description.expressions import ExpressionError, parse_expression
from symkin.verify.latex_scalars import evaluate
from symkin.verify.latex_symbols import MathError, Spellings, canonical_symbol, unbold

__all__ = ["CONVENTIONS", "QUANTITIES", "Conventions", "Options", "parse_options",
           "default_conventions", "conventions_of", "speed_symbols", "document_spellings",
           "bind_speeds"]

CONVENTIONS = ("order", "speeds", "twist", "rotation")
# the quantities a document may name by its own spelling, and what they are
QUANTITIES = {"twist": "twist", "xi": "twist", "pose": "pose", "q": "pose",
              "pose_dot": "pose_dot", "qdot": "pose_dot", "inputs": "inputs", "u": "inputs",
              "J": "J", "jsharp": "jsharp", "R": "R", "R_T": "R_T", "Sigma": "Sigma",
              "C1": "C1", "dfdq": "dfdq", "dfdu": "dfdu"}
_TWIST_NAMES = {"vx": 0, "vy": 1, "omega": 2}


@dataclass(frozen=True)
class Conventions:
    """How the document orders and scales the model's vectors (see the module)."""

    speeds: tuple[int, ...]  # the document's k-th wheel speed is the model's speeds[k] ...
    scale: tuple[sp.Expr, ...]  # ... times scale[k]
    twist: tuple[int, ...] = (0, 1, 2)  # the document's k-th twist entry is the model's
    world_to_body: bool = False
    words: tuple[str, ...] = ()  # the options as written

    @property
    def identity(self) -> bool:
        return (self.speeds == tuple(range(len(self.speeds))) and all(s == 1 for s in self.scale)
                and self.twist == (0, 1, 2) and not self.world_to_body)

    def maps(self, n_inputs: int, number: Callable[[sp.Expr], object],
             matrix: Callable[[list], object]) -> tuple[object, object, object, object, object]:
        """(U, U^-1, U_s, U_s^-1, X) built with ``matrix`` from entries by ``number`` (SymPy
        or mpmath): the document's inputs ``U u``, twist ``X xi``; U_s the speeds' block."""
        n = len(self.speeds)
        u = [[number(sp.Integer(0))] * n_inputs for _ in range(n_inputs)]
        ui = [row[:] for row in u]
        for k, (j, s) in enumerate(zip(self.speeds, self.scale)):
            u[k][j] = number(s)
            ui[j][k] = number(1 / s)
        for k in range(n, n_inputs):
            u[k][k] = ui[k][k] = number(sp.Integer(1))
        x = [[number(sp.Integer(int(self.twist[i] == j))) for j in range(3)] for i in range(3)]
        return (matrix(u), matrix(ui), matrix([r[:n] for r in u[:n]]),
                matrix([r[:n] for r in ui[:n]]), matrix(x))

    def transform(self, name: str, value, maps: tuple) -> object:
        """The document's ``name`` from the model's ``value`` (a SymPy or mpmath matrix)."""
        u, ui, us, usi, x = maps
        if name == "J":
            return us * value * x.T
        if name == "jsharp":
            return x * value * usi
        if name == "Sigma":
            return x * value
        if name == "C1":
            return value * x.T
        if name == "dfdu":
            return value * ui
        if name in ("R", "R_T") and self.world_to_body:
            return value.T
        return value


def default_conventions(model: KinematicModel) -> Conventions:
    n = len(model.speeds)
    return Conventions(tuple(range(n)), (sp.Integer(1),) * n)


@dataclass
class Options:
    """A marker's options read: values set (symbols, expression), the document's spellings of
    the robot's symbols, its names of model quantities, and its conventions."""

    values: list[tuple[list[sp.Symbol], sp.Expr]]
    conventions: Conventions
    aliases: dict[str, sp.Symbol] = field(default_factory=dict)  # spelling -> model symbol
    quantities: dict[str, str] = field(default_factory=dict)  # spelling -> quantity name


def parse_options(model: KinematicModel, options: tuple[str, ...],
                  expression_names: dict[str, sp.Expr], spelling_of: Callable[[str], sp.Symbol]
                  ) -> Options:
    """The marker's options read and checked (MathError naming the option). ``spelling_of``
    gives the symbol of a LaTeX spelling (a document's own one made on first use)."""
    robot = model.robot
    out = Options([], default_conventions(model))
    conventions: dict[str, str] = {}
    for option in options:
        name, sep, text = option.partition("=")
        if not sep or not name or not text:
            raise MathError(f"option {option!r}: write NAME=VALUE (e.g. delta=0, k=L+W, "
                            "speeds=rad/s)")
        if name in CONVENTIONS:
            if name in conventions:
                raise MathError(f"option {option!r}: {name} is given twice")
            conventions[name] = text
            continue
        if name != "delta" and name not in expression_names and text in QUANTITIES:
            out.quantities[_spelling(option, name)] = QUANTITIES[text]
            continue
        symbols = {s.name: s for s in _model_symbols(model)}
        if name != "delta" and name not in expression_names and text in symbols:
            # the document's spelling of the robot's symbol (\omega_{bz}=omega)
            out.aliases[_spelling(option, name)] = symbols[text]
            continue
        try:
            value = parse_expression(text, expression_names)
        except ExpressionError as exc:
            raise MathError(f"option {option!r}: {exc}") from None
        if name == "delta":
            targets = list(robot.misalignments)
        elif name in expression_names:
            targets = [expression_names[name]]
        else:
            targets = [spelling_of(_spelling(option, name))]
        out.values.append((targets, value))
    _validate(model, out.values, options)
    out.conventions = conventions_of(model, conventions)
    return out


def _spelling(option: str, name: str) -> str:
    try:
        return canonical_symbol(unbold(name))
    except MathError:
        raise MathError(f"option {option!r}: {name!r} is neither a parameter or input of the "
                        "robot, a convention (" + ", ".join(CONVENTIONS) + ") nor one LaTeX "
                        "symbol") from None


def _model_symbols(model: KinematicModel) -> set[sp.Symbol]:
    return {*model.robot.symbols, *model.inputs, *model.twist, *model.pose, *model.pose_dot}


def _validate(model: KinematicModel, values: list, options: tuple[str, ...]) -> None:
    """Constant parameter values checked as ``--set`` checks them."""
    robot = model.robot
    by_symbol = {p.symbol: p for p in robot.parameters}
    nominal = robot.defaults()
    point = dict(nominal)
    for symbols, expr in values:
        if expr.free_symbols:
            continue  # an expression of other symbols: the samples decide
        for s in symbols:
            if s in by_symbol:
                problem = parameter_problem(by_symbol[s], float(expr))
                if problem:
                    option = next(o for o in options if o.split("=", 1)[0] in
                                  (by_symbol[s].name, "delta"))
                    raise MathError(f"option {option!r}: {by_symbol[s].name} {problem}")
                point[s] = expr
    problems = domain_problems(robot, point)
    if problems:
        where, message = problems[0]
        raise MathError(f"options {' '.join(options)}: with these values, {where}: {message}")


def conventions_of(model: KinematicModel, given: dict[str, str]) -> Conventions:
    base = default_conventions(model)
    wheels = [w for w in model.robot.wheels if w.driven]
    order = list(base.speeds)
    if "order" in given:
        names = [n.strip() for n in given["order"].split(",")]
        index = {}
        for k, w in enumerate(wheels):
            index[w.name] = index[w.label] = k
        unknown = [n for n in names if n not in index]
        if unknown:
            raise MathError(f"option 'order={given['order']}': no driven wheel {unknown[0]!r} "
                            f"(the driven wheels: {', '.join(w.name for w in wheels)})")
        order = [index[n] for n in names]
        if sorted(order) != list(range(len(wheels))):
            raise MathError(f"option 'order={given['order']}': name each of the "
                            f"{len(wheels)} driven wheels once")
    scale = [sp.Integer(1)] * len(order)
    if "speeds" in given:
        unit = given["speeds"]
        if unit not in ("rad/s", "m/s"):
            raise MathError(f"option 'speeds={unit}': rad/s (angular speeds) or m/s (rim "
                            "speeds)")
        if unit != model.speed_unit:  # rim speed = angular speed * radius
            scale = [1 / wheels[j].radius if unit == "rad/s" else wheels[j].radius
                     for j in order]
    twist = base.twist
    if "twist" in given:
        names = [n.strip() for n in given["twist"].split(",")]
        if sorted(names) != sorted(_TWIST_NAMES):
            raise MathError(f"option 'twist={given['twist']}': an order of vx, vy, omega")
        twist = tuple(_TWIST_NAMES[n] for n in names)
    world_to_body = False
    if "rotation" in given:
        if given["rotation"] not in ("world_to_body", "body_to_world"):
            raise MathError(f"option 'rotation={given['rotation']}': world_to_body (R(theta) "
                            "maps world to body, Siegwart et al.) or body_to_world")
        world_to_body = given["rotation"] == "world_to_body"
    words = tuple(f"{k}={v}" for k, v in given.items())
    return Conventions(tuple(order), tuple(scale), twist, world_to_body, words)


def speed_symbols(model: KinematicModel) -> tuple[sp.Symbol, ...]:
    """The document's wheel speeds, in its order and unit (symbols of their own: their values
    are ``U u`` of the model's)."""
    return tuple(sp.Symbol(f"doc[u_{k + 1}]", real=True) for k in range(len(model.speeds)))


def document_spellings(model: KinematicModel, spellings: Spellings, options: Options
                       ) -> Spellings:
    r"""The spellings an equation under these options reads: the marker's aliases, the entries
    of the vectors it names (``\dot\phi=u``: ``\dot{\phi}_{1}``, ``\dot{\phi}_{fl}``),
    and, with conventions, every wheel speed the document writes as its own speed (numbered
    ones in the document's order, ``v_{L}`` by label)."""
    conventions = options.conventions
    names = dict(spellings.names)
    names.update(options.aliases)
    driven = [w for w in model.robot.wheels if w.driven]
    doc = speed_symbols(model) if not conventions.identity else model.speeds
    by_model = {j: doc[k] for k, j in enumerate(conventions.speeds)}  # a wheel's own speed
    labels = {"twist": ("x", "y", r"\omega"), "pose": ("x", "y", r"\theta"),
              "pose_dot": ("x", "y", r"\theta")}
    for spelling, name in options.quantities.items():
        if name == "inputs":
            for k in range(len(doc)):
                names[f"{spelling}_{{{k + 1}}}"] = doc[k]
                names[f"{spelling}_{{{driven[k].label}}}"] = by_model[k]
            for k, symbol in enumerate(model.steers):
                names[f"{spelling}_{{{len(doc) + k + 1}}}"] = symbol
        elif name in labels:
            entries = list(getattr(model, name))
            for label, symbol in zip(labels[name], entries):
                names[f"{spelling}_{{{label}}}"] = symbol
            order = conventions.twist if name == "twist" else (0, 1, 2)
            for k, j in enumerate(order):
                names[f"{spelling}_{{{k + 1}}}"] = entries[j]
    if not conventions.identity:
        for spelling, symbol in list(names.items()):
            if symbol not in model.speeds:
                continue
            numbered = re.fullmatch(r".*_\{([0-9]+)\}", spelling)
            k = int(numbered.group(1)) - 1 if numbered else -1
            names[spelling] = doc[k] if 0 <= k < len(doc) else \
                by_model[model.speeds.index(symbol)]
    return Spellings(names)


def bind_speeds(model: KinematicModel, conventions: Conventions, env: dict) -> None:
    """The document's wheel speeds into ``env`` from the model's there (mpmath)."""
    if conventions.identity:
        return
    documents = speed_symbols(model)
    for k, (j, scale) in enumerate(zip(conventions.speeds, conventions.scale)):
        model_speed = model.speeds[j]
        if model_speed in env:
            env[documents[k]] = evaluate(scale, env) * env[model_speed]
