r"""``symkin verify-doc``: the marked equations of a document against the derived model.

What a marker's KIND claims (the symbols a relation computes are bound to the model's values
of them, everything else is an input drawn at random):

* ``J``, ``jsharp``, ``Sigma``, ``C1``, ``B``, ``dfdq``, ``dfdu``: matrix equations.
  ``J``, ``J^{\#}`` (``J^{+}``, ``J^{-1}``), ``\Sigma``, ``C_1``, ``B``,
  ``\frac{\partial f}{\partial q}``, ``\frac{\partial f}{\partial u}`` are the model's
  wherever they appear, as are ``R(\theta)`` and ``R(\theta)^\top`` (products, ``^\top``,
  ``^{-1}``).
* ``ik``: the wheel speeds (and steering angles) from the body twist: ``u``, ``v_1``, ... are
  the model's ``u = J xi_m``.
* ``fk``: the body twist from the inputs (``\xi_m``, ``\dot{x}_m``, ``\omega``).
* ``fk_global``: the world-frame rates (``\dot q``, ``\dot{x}``, ``\dot{\theta}``).
* ``ik_global``: the inputs from the pose and its rates.
* ``coupling``: a coupled wheel's steering angle ``\beta_{sX}`` from the steering inputs.
* ``effective_track``: the skid-steer multiplier ``\chi``.
* ``define``: ``NAME = EXPR``, a symbol of the document for the equations after it.

Options: ``delta=0`` sets every misalignment (``delta=EXPR`` likewise), ``NAME=EXPR`` sets a
parameter or an input by its description name, or defines a document symbol by its LaTeX
spelling (``k=L+W``, ``\delta=steer``); EXPR is a description expression
(symkin.description.expressions), never evaluated as code.

Equality: symbolically where both sides are small (an expanded difference that is 0), else
numerically at ``POINTS`` seeded random samples (parameters within the description's domain,
as ``check`` draws them) at 30 digits, entry by entry, relative tolerance ``TOLERANCE``.

The modules: ``doc_model`` (the derived model as the document sees it: spellings, samples,
values at 30 digits), ``doc_symbolic`` (symbolic equality where it is cheap), this one (an
equation's sides evaluated and compared, the report).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import mpmath
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import Robot
from symkin.errors import SymkinError
from symkin.targets.latex.printer import LatexNames
from symkin.verify.doc_hints import Mismatch, hints, solve_definition
from symkin.verify.doc_model import (
    DIGITS,
    OUTPUTS,
    POINTS,
    Definition,
    RobotState,
    couplings,
    document_symbol,
    model_value,
    prepare,
    sample_points,
)
from symkin.verify.doc_options import (
    Conventions,
    Options,
    bind_speeds,
    document_spellings,
    parse_options,
    speed_symbols,
)
from symkin.verify.doc_scan import KINDS, Equation, Marker, near_markers, scan
from symkin.verify.doc_symbolic import symbolically_equal
from symkin.verify.latex_math import Item, read_side
from symkin.verify.latex_scalars import evaluate
from symkin.verify.latex_symbols import (
    MathError,
    Spellings,
    canonical_symbol,
    split_top,
    strip_layout,
)

__all__ = ["KINDS", "Result", "verify_document", "format_report", "POINTS", "TOLERANCE"]

TOLERANCE = mpmath.mpf("1e-15")


@dataclass(frozen=True)
class Result:
    """One marked equation: ``status`` "ok", "mismatch" or "unreadable"; ``detail`` says
    how it was decided or what differs. A line that is almost a marker is a "warning" (no
    marker)."""

    line: int
    marker: Marker | None
    status: str
    detail: str


# ---------------------------------------------------------------------------------------------
# evaluating a side


@dataclass
class _Context:
    state: RobotState
    kind: str
    values: dict[sp.Symbol, sp.Float]  # the sample, options applied (model symbols)
    env: dict[sp.Symbol, mpmath.mpf]  # every symbol a document expression may use
    conventions: Conventions
    _maps: tuple | None = None

    @property
    def maps(self) -> tuple:
        """The conventions' maps at this sample (mpmath)."""
        if self._maps is None:
            self._maps = self.conventions.maps(len(self.state.model.inputs),
                                               lambda e: evaluate(e, self.env), mpmath.matrix)
        return self._maps


def _context(state: RobotState, kind: str, sample: dict, options: Options,
             conventions: Conventions | None = None,
             fixed: dict[sp.Symbol, mpmath.mpf] | None = None) -> _Context:
    """The sample with the marker's values, what the relation computes bound to the model's
    values, the document's wheel speeds and definitions (``fixed`` ones as given)."""
    values = dict(sample)
    env = {k: mpmath.mpf(v._mpf_) for k, v in values.items()}
    for symbols, expr in options.values:
        value = evaluate(expr, env)
        for s in symbols:
            env[s] = value
            if s in values:
                values[s] = sp.Float(mpmath.nstr(value, DIGITS + 5), DIGITS)
    ctx = _Context(state, kind, values, env, conventions or options.conventions)
    # what the relation computes: bound to the model's values
    if kind in OUTPUTS:
        quantity, vector = OUTPUTS[kind]
        bound = model_value(state, quantity, values)
        symbols = getattr(state.model, vector)
        for i, s in enumerate(symbols):
            env[s] = bound[i, 0]
    elif kind == "coupling":
        for spelling, expr in couplings(state).items():
            env[document_symbol(state, spelling)] = evaluate(expr, env)
    elif kind == "effective_track":
        from symkin.derivation.contact import effective_track

        found = effective_track(state.model.robot)
        if found is None:
            raise MathError("this robot has no skid-steer effective track")
        env[document_symbol(state, r"\chi")] = evaluate(found[1], env)
    bind_speeds(state.model, ctx.conventions, env)
    for d in state.definitions:  # in document order: a definition may use an earlier one
        if fixed and d.symbol in fixed:
            env[d.symbol] = fixed[d.symbol]
            continue
        local = dict(env)
        for symbols, expr in d.overrides:
            for s in symbols:
                local[s] = evaluate(expr, local)
        try:
            env[d.symbol] = evaluate(d.expr, local)
        except MathError:
            continue  # an equation that uses it says "has no value"
    return ctx


def _value(items: list[Item], ctx: _Context) -> mpmath.matrix:
    """The product of ``items`` at the context (a 1x1 matrix for a scalar)."""
    out: mpmath.matrix | None = None
    scale = mpmath.mpf(1)
    for item in items:
        if item.kind == "scalar":
            scale *= evaluate(item.value, ctx.env)
            continue
        if item.kind == "matrix":
            rows = item.value
            m = mpmath.matrix(len(rows), len(rows[0]))
            for i, row in enumerate(rows):
                for j, (expr, _) in enumerate(row):
                    m[i, j] = evaluate(expr, ctx.env)
        elif item.kind == "group":
            m = _value(item.value, ctx)
        else:
            m = _named_value(item.value, ctx)
        for op in item.post:
            if op == "T":
                m = m.T
            else:
                if m.rows != m.cols:
                    raise MathError(f"{item.text!r}: the inverse of a {m.rows}x{m.cols} matrix")
                try:
                    m = mpmath.inverse(m)
                except ZeroDivisionError:
                    raise MathError(f"{item.text!r} is singular at the sample point") from None
        if out is None:
            out = m
        else:
            if out.cols != m.rows:
                raise MathError(f"cannot multiply a {out.rows}x{out.cols} matrix by "
                                f"{item.text!r}, {m.rows}x{m.cols}")
            out = out * m
    if out is None:
        out = mpmath.matrix([[1]])
    return out * scale


def _named_value(name: str, ctx: _Context) -> mpmath.matrix:
    """A quantity the document names, as the document's conventions read it."""
    model = ctx.state.model
    conventions = ctx.conventions
    if name == "inputs" and not conventions.identity:
        symbols = speed_symbols(model) + model.steers
        return mpmath.matrix([[ctx.env[s]] for s in symbols])
    if name in ("twist", "pose", "pose_dot", "inputs"):
        symbols = getattr(model, name)
        if name == "twist":
            symbols = tuple(symbols[j] for j in conventions.twist)
        return mpmath.matrix([[ctx.env[s]] for s in symbols])
    value = model_value(ctx.state, name, ctx.values)
    return value if conventions.identity else conventions.transform(name, value, ctx.maps)


# ---------------------------------------------------------------------------------------------
# one equation


def _sides(state: RobotState, text: str, spellings: Spellings, quantities: dict[str, str]
           ) -> list[tuple[str, list[Item]]]:
    text = strip_layout(text)
    parts = [p.strip() for p in split_top(text, "=")]
    if len(parts) < 2 or not all(parts):
        raise MathError("not an equation 'LEFT = RIGHT'")
    named = state.named | set(quantities.values())
    return [(p, read_side(p, spellings, named, quantities)) for p in parts]


def _side_lines(text: str) -> list[int]:
    """The line of each side's first character, from the equation's first line."""
    text = strip_layout(text)
    out, position = [], 0
    for raw in split_top(text, "="):
        lead = len(raw) - len(raw.lstrip())
        out.append(text.count("\n", 0, position + lead))
        position += len(raw) + 1
    return out


def _entry_line(eq: Prepared, text: str, found: Mismatch) -> int:
    """The line (from the equation's first) of the differing entry's row where a side's
    first factor is a matrix written out (row i of M v is M's row i; the right side first),
    else 0."""
    starts = _side_lines(text)
    for side in (found.side, 0):
        first = next((it for it in eq.sides[side][1] if it.kind != "scalar"), None)
        if first is not None and first.kind == "matrix" and not first.post and \
                found.i < len(first.lines):
            return starts[side] + first.lines[found.i]
    return 0


def _symbols_of(items: list[Item]) -> set[sp.Symbol]:
    out: set[sp.Symbol] = set()
    for item in items:
        if item.kind == "scalar":
            out |= item.value.free_symbols
        elif item.kind == "matrix":
            for row in item.value:
                for expr, _ in row:
                    out |= expr.free_symbols
        elif item.kind == "group":
            out |= _symbols_of(item.value)
    return out


def _entry_text(items: list[Item], text: str, i: int, j: int, shape: tuple[int, int]) -> str:
    """How the document writes entry (i, j) of a side."""
    matrices = [it for it in items if it.kind == "matrix"]
    if len(matrices) == 1 and all(it.kind == "scalar" for it in items if it is not matrices[0]):
        factor = " ".join(it.text for it in items if it.kind == "scalar")
        entry = matrices[0].value[i][j][1]
        return f"{factor} \\cdot ({entry})" if factor else entry
    if shape == (1, 1):
        return text
    index = f"[{i + 1}]" if shape[1] == 1 else f"[{i + 1},{j + 1}]"
    return f"({text}){index}" if " " in text else f"{text}{index}"


def _where(i: int, j: int, shape: tuple[int, int]) -> str:
    if shape == (1, 1):
        return ""
    if shape[1] == 1:
        return f"row {i + 1}"
    return f"row {i + 1}, column {j + 1}"


def _sample_text(ctx: _Context, used: set[sp.Symbol], spellings: Spellings | None = None
                 ) -> str:
    """The sample point: the robot's parameters (misalignments where not 0), the relation's
    inputs, and the other symbols the equation uses (not those the relation computes). With
    conventions the wheel speeds are the document's, by its spelling of a vector's entry
    (``\\dot{\\varphi}_{1}``) or as ``u_1 (document)``."""
    model = ctx.state.model
    names = dict(LatexNames(model).names)
    names.update({s: spelling for spelling, s in ctx.state.doc_symbols.items()})
    speeds = model.speeds
    if not ctx.conventions.identity:
        speeds = speed_symbols(model)
        for k, s in enumerate(speeds):
            entries = [spelling for spelling, t in (spellings.names.items() if spellings else ())
                       if t == s and spelling.endswith(f"_{{{k + 1}}}")
                       and spelling not in names.values()]
            names[s] = entries[0] if entries else f"u_{k + 1} (document)"
    inputs = speeds + model.steers
    outputs = set(getattr(model, OUTPUTS[ctx.kind][1])) if ctx.kind in OUTPUTS else set()
    if ctx.kind in ("ik", "ik_global"):
        outputs |= set(speeds)
    given = {"ik": model.twist, "fk": inputs, "fk_global": model.pose[2:] + inputs,
             "ik_global": model.pose[2:] + model.pose_dot}.get(ctx.kind, ())
    defined = {d.symbol for d in ctx.state.definitions}
    shown = [s for s in model.robot.symbols if ctx.env.get(s, 0) != 0 or s in used]
    for s in (*given, *sorted(used, key=str)):
        if s not in shown and s not in outputs and s not in defined and s in ctx.env:
            shown.append(s)
    return ", ".join(f"{names.get(s, s.name)} = {mpmath.nstr(ctx.env[s], 6)}" for s in shown)


@dataclass
class Prepared:
    """An equation read: its kind, sides (text, items), the symbols it uses, the marker's
    options."""

    kind: str
    sides: list[tuple[str, list[Item]]]
    used: set[sp.Symbol]
    options: Options
    spellings: Spellings


def compare(state: RobotState, eq: Prepared, conventions: Conventions | None = None,
            fixed: list[dict] | None = None) -> tuple[Mismatch | None, int, int]:
    """The sides at every sample point, entry by entry: (the first entry that differs, or
    None; the points checked; the entries of a side). ``conventions`` replace the marker's,
    ``fixed[k]`` the definitions' values at sample k."""
    checked = entries = 0
    for k, sample in enumerate(sample_points(state)):
        ctx = _context(state, eq.kind, sample, eq.options, conventions,
                       fixed[k] if fixed else None)
        values = [_value(items, ctx) for _, items in eq.sides]
        first = values[0]
        for side, value in enumerate(values[1:], 1):
            if (value.rows, value.cols) != (first.rows, first.cols):
                raise MathError(f"{eq.sides[0][0]!r} is {first.rows}x{first.cols} but "
                                f"{eq.sides[side][0]!r} is {value.rows}x{value.cols}")
            for i in range(first.rows):
                for j in range(first.cols):
                    if not _close(first[i, j], value[i, j]):
                        return Mismatch(k, side, i, j, values, ctx), checked, entries
        checked, entries = checked + 1, first.rows * first.cols
    return None, checked, entries


def _close(a: mpmath.mpf, b: mpmath.mpf) -> bool:
    return abs(a - b) <= TOLERANCE * max(1, abs(a), abs(b))


def _check_equation(state: RobotState, equation: Equation) -> tuple[str, str, Prepared | None,
                                                                     Mismatch | None]:
    marker = equation.marker
    kind = marker.kind
    options = parse_options(state.model, marker.options, state.expression_names,
                            lambda spelling: document_symbol(state, spelling))
    if kind == "define":
        return (*_define(state, equation, options), None, None)
    if kind == "coupling":  # the symbols the relation computes, named by the document
        for spelling in couplings(state):
            document_symbol(state, spelling)
    elif kind == "effective_track":
        document_symbol(state, r"\chi")
    spellings = document_spellings(state.model, state.spellings, options)
    sides = _sides(state, equation.text, spellings, options.quantities)
    used: set[sp.Symbol] = set()
    for _, items in sides:
        used |= _symbols_of(items)
    used |= {d.symbol for d in state.definitions}  # a definition may use another
    eq = Prepared(kind, sides, used, options, spellings)
    if symbolically_equal(state, kind, sides, options.values, options.conventions):
        return "ok", "symbolic", eq, None
    found, checked, entries = compare(state, eq)
    if found is None:
        return ("ok", f"{entries} entr{'y' if entries == 1 else 'ies'}, numeric at {checked} "
                "points", eq, None)
    first, value = found.values[0], found.values[found.side]
    shape = (first.rows, first.cols)
    i, j = found.i, found.j
    where = _where(i, j, shape)
    left = _short(_entry_text(sides[0][1], sides[0][0], i, j, shape))
    right = _short(_entry_text(sides[found.side][1], sides[found.side][0], i, j, shape))
    detail = (f"{where + ': ' if where else ''}{left} = {mpmath.nstr(first[i, j], 10)} "
              f"but {right} = {mpmath.nstr(value[i, j], 10)} at "
              f"{_sample_text(found.context, used, spellings)}")

    def holds(conventions: Conventions, nominal: bool) -> bool:
        """Whether the equation, read again under ``conventions``, holds."""
        values = options.values
        if nominal:
            values = [*values, (list(state.model.robot.misalignments), sp.Integer(0))]
        variant = replace(options, values=values, conventions=conventions)
        try:
            spellings = document_spellings(state.model, state.spellings, variant)
            sides = _sides(state, equation.text, spellings, variant.quantities)
            again = Prepared(kind, sides, used, variant, spellings)
            return compare(state, again)[0] is None
        except MathError:
            return False

    set_symbols = {s for symbols, _ in options.values for s in symbols}
    said = hints(state, sides, used, options.conventions, set_symbols, found, holds)
    found.line = _entry_line(eq, equation.text, found)
    return "mismatch", detail + "".join(f" ({h})" for h in said), eq, found


def _define(state: RobotState, equation: Equation, options: Options) -> tuple[str, str]:
    text = strip_layout(equation.text)
    parts = [p.strip() for p in split_top(text, "=")]
    if len(parts) != 2:
        raise MathError("a definition is 'SYMBOL = EXPR'")
    try:
        spelling = canonical_symbol(parts[0])
    except MathError:
        raise MathError(f"a definition's left side is one symbol, not {parts[0]!r}") from None
    if state.spellings.get(spelling) is not None and spelling not in state.doc_symbols:
        raise MathError(f"{spelling} is the robot's symbol: a definition cannot change it")
    items = read_side(parts[1], state.spellings, set())
    if len(items) != 1 or items[0].kind != "scalar":
        raise MathError("a definition's right side is a scalar expression")
    symbol = document_symbol(state, spelling)
    state.definitions.append(Definition(symbol, items[0].value, options.values, equation.line))
    return "ok", f"defines {spelling}"


def _blame_definition(d: Definition, state: RobotState, checked: list, results: list[Result]
                      ) -> None:
    """A definition that two or more equations use, all mismatching, and that one value of
    its symbol at each sample point makes all of them hold: reported at the definition (its
    value and the one they need), the equations ok with that value."""
    users = [(k, eq, found) for k, s, eq, found in checked
             if s is state and eq is not None and d.symbol in eq.used and results[k].line > d.line]
    if len(users) < 2 or any(found is None for _, _, found in users):
        return
    _, first, found = users[0]
    needed = []
    for k, sample in enumerate(sample_points(state)):
        def entry(x: mpmath.mpf, k: int = k, sample: dict = sample) -> mpmath.mpf:
            ctx = _context(state, first.kind, sample, first.options, fixed={d.symbol: x})
            a = _value(first.sides[0][1], ctx)[found.i, found.j]
            return a - _value(first.sides[found.side][1], ctx)[found.i, found.j]

        ctx = _context(state, first.kind, sample, first.options)
        value = solve_definition(entry, ctx.env.get(d.symbol, mpmath.mpf(1)))
        if value is None:
            return
        needed.append({d.symbol: value})
    try:
        if any(compare(state, eq, fixed=needed)[0] is not None for _, eq, _ in users):
            return
    except MathError:
        return
    spelling = next(k for k, v in state.doc_symbols.items() if v == d.symbol)
    ctx = _context(state, first.kind, sample_points(state)[0], first.options)
    define = next(k for k, r in enumerate(results) if r.line == d.line and r.marker.kind ==
                  "define")
    lines = ", ".join(str(results[k].line) for k, _, _ in users)
    results[define] = replace(results[define], status="mismatch", detail=(
        f"{spelling} = {mpmath.nstr(ctx.env[d.symbol], 10)} but the equations at lines "
        f"{lines} hold with {spelling} = {mpmath.nstr(needed[0][d.symbol], 10)} at "
        f"{_sample_text(ctx, d.expr.free_symbols)}"))
    for k, _, _ in users:
        results[k] = replace(results[k], status="ok", detail=(
            f"holds with {spelling} as the equations need (its definition at line {d.line} "
            "mismatches)"))


# ---------------------------------------------------------------------------------------------
# the document


def verify_document(path: Path, load: Callable[[str], Robot],
                    derive: Callable[[Robot], KinematicModel]) -> tuple[list[Result],
                                                                        list[Equation]]:
    """Every marked equation of the document at ``path`` checked; returns (results, the
    equations no marker asks about). ``load(name)`` gives the robot a marker names."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SymkinError(f"{path}: cannot read the document ({exc})") from None
    equations = scan(path, text)
    robots: dict[str, RobotState] = {}
    results = [Result(line, None, "warning", why) for line, why in near_markers(path, text)]
    checked: list[tuple[int, RobotState, Prepared | None, Mismatch | None]] = []
    for eq in equations:
        marker = eq.marker
        if marker is None:
            continue
        if marker.kind not in KINDS:
            results.append(Result(eq.line, marker, "unreadable",
                                  f"unknown kind {marker.kind!r} (one of {', '.join(KINDS)})"))
            continue
        if marker.robot not in robots:
            robots[marker.robot] = prepare(derive(load(marker.robot)))
        state = robots[marker.robot]
        prepared = found = None
        try:
            with mpmath.workdps(DIGITS):
                status, detail, prepared, found = _check_equation(state, eq)
        except MathError as exc:
            status, detail = "unreadable", str(exc)
        except RecursionError:  # a tree deeper than Python's stack (the parser's own limit)
            status, detail = "unreadable", "nested too deeply to read"
        checked.append((len(results), state, prepared, found))
        # a mismatch on the line of its entry, where the document writes the matrix out
        line = eq.line + (found.line if found is not None else 0)
        results.append(Result(line, marker, status, detail))
    with mpmath.workdps(DIGITS):
        for state in robots.values():
            for d in state.definitions:
                try:
                    _blame_definition(d, state, checked, results)
                except MathError:  # a sample where it cannot be evaluated: no blame
                    continue
    return results, [eq for eq in equations if eq.marker is None]


_SUGGEST = [(r"J^{\#}", "jsharp"), (r"J^\#", "jsharp"), (r"J^{+}", "jsharp"), ("J", "J"),
            (r"\Sigma", "Sigma"), ("C_1", "C1"), (r"\dot q", "fk_global"),
            (r"\dot{q}", "fk_global"), (r"\dot{x}_", "fk"), (r"\dot x_", "fk"), (r"\omega", "fk"),
            (r"\dot{x}", "fk_global"), (r"\dot x", "fk_global"), ("v_", "ik"), ("u", "ik")]


def _suggest(text: str) -> str:
    left = text.split("=", 1)[0].strip()
    for start, kind in _SUGGEST:
        if left.startswith(start) or left.startswith(r"\begin{bmatrix} " + start):
            return kind
    return "KIND"


def format_report(path: Path, results: list[Result], unmarked: list[Equation], markdown: bool,
                  robot: str | None) -> tuple[str, bool]:
    """The report's lines and whether the document passed (every marked equation ok and at
    least one marked)."""
    lines = [f"{path}:{r.line}: warning: {r.detail}" for r in results if r.marker is None]
    results = [r for r in results if r.marker is not None]
    for r in results:
        word = {"ok": "ok", "mismatch": "MISMATCH", "unreadable": "UNREADABLE"}[r.status]
        lines.append(f"{path}:{r.line}: {word} [{r.marker.label}] {r.detail}")
    bad = [r for r in results if r.status != "ok"]
    checked = [r for r in results if r.marker.kind != "define"]
    if not results:
        displays = [eq for eq in unmarked if eq.display and "=" in eq.text]
        lines.append(f"{path}: no equation is marked for checking ({len(displays)} display "
                     "equations found)")
        name = robot or "ROBOT"
        for eq in displays[:8]:
            marker = f"symkin: {name} {_suggest(eq.text)}"
            marker = f"<!-- {marker} -->" if markdown else f"% {marker}"
            lines.append(f"  line {eq.line} ({_short(eq.text)}): mark it with '{marker}' on "
                         "a line before it")
        lines.append("  kinds: " + ", ".join(KINDS) + "; options: delta=0, NAME=EXPR "
                     "(symkin verify-doc --help)")
        return "\n".join(lines), False
    summary = (f"{path}: {len(checked)} equation{'' if len(checked) == 1 else 's'} checked: "
               f"{sum(r.status == 'ok' for r in checked)} ok, "
               f"{sum(r.status == 'mismatch' for r in results)} mismatched, "
               f"{sum(r.status == 'unreadable' for r in results)} unreadable")
    lines.append(summary)
    return "\n".join(lines), not bad and bool(checked)


def _short(text: str) -> str:
    flat = " ".join(text.split())
    return flat if len(flat) <= 60 else flat[:57] + "..."
