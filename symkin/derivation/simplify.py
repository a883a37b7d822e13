"""Bounded, targeted simplification of matrix entries (for display, and small entries for code).

Nothing here calls SymPy's general ``simplify``, ``nsimplify`` or ``trigsimp``, nor ``factor``
on anything but tiny polynomials: the entries come from a user's description and those calls
have no useful bound on their run time (``factor`` looped in Wang's algorithm on a coefficient
of 10^-600, ``simplify`` took 11 s for the LaTeX of a three-wheel omni with uneven spacing).
An entry is measured first (tree nodes, terms after expansion, distinct angles, generators,
bits of its rational coefficients) and only passes whose cost those measures bound run on it:

- grouping: the expanded entry collected over the trigonometric functions of its variables,
  common factors (numeric content, shared powers) pulled out of every group and of the sum:
  ``(-sqrt(3) (v_2 - v_3) cos(theta) + (-2 v_1 + v_2 + v_3) sin(theta))/3``;
- rational: ``together`` then ``cancel`` (a polynomial gcd) when a denominator is a sum and
  the expanded numerator and denominator have few terms; ``factor`` only on tiny polynomials
  (few generators, low degree, small coefficients);
- trigonometric, for entries with tan, a trigonometric denominator or a square: tan ->
  sin/cos, the Pythagorean identity as a polynomial reduction (sin^2 -> 1 - cos^2 or the
  reverse, whichever is shorter) and sin/cos -> tan where that shortens; only rewrites over the
  entry's own angles (never a phase shift such as cos t + sin t -> sqrt(2) sin(t + pi/4)).

Candidates are compared by operation count, then tree size, then SymPy's canonical order, so
the result depends only on the entry (identical on every run and hash seed).

Floats (constants folded to 30 digits) are never rationalised: they are masked as symbols
during the passes and while named terms are substituted into each other, and each constant
part is evaluated once at the end, where a sum that cancels to below 10^-28 of its largest
term (the resolution of 30-digit floats) is 0 and a value that close to an integer is that
integer (``L (cos^2 + sin^2)`` of a folded angle reads ``L``, not ``1.0 L``). An exact
constant that stays longer than ``LIMITS["number_ops"]`` after expansion (nested radicals of
cos(pi/20)) is shown as a 30-digit float too.

The measures and the choice between candidates are ``derivation.measure``; the masking and
evaluation of floats ``derivation.floats``; expansion ``derivation.expansion`` (SymPy's
``expand`` result, by plain distribution where that is all it would do).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.core.mul import _keep_coeff

from symkin.derivation.expansion import expand
from symkin.derivation.floats import (
    FloatMask,
    evaluated,
    mask_floats,
    rewritten,
    with_masks,
    without_masks,
)
from symkin.derivation.measure import (
    LIMITS,
    TRIG,
    angles_of,
    atoms_of,
    bits,
    cheapest,
    expanded_terms,
    generators,
    node_count,
    operations,
)
from symkin.derivation.staged import Staged, Term

__all__ = ["tidy", "tidy_matrix", "tidy_staged", "Folding", "tidy_expanded", "fewer_ops",
           "node_count", "operations", "LIMITS"]


def _is_monomial(expr: sp.Expr) -> bool:
    factors = sp.Mul.make_args(expr)
    return not any(f.is_Add or (f.is_Pow and f.base.is_Add) for f in factors)


def _expand(expr: sp.Expr) -> sp.Expr | None:
    """``expand(expr)`` when its size is bounded (``expr`` itself when it is already a sum of
    products without sums inside), else None."""
    if all(_is_monomial(t) for t in sp.Add.make_args(expr)):
        return expr
    if expanded_terms(expr, LIMITS["terms"]) > LIMITS["terms"]:
        return None
    return expand(expr)  # sp.expand's result, faster on sums of products (derivation.expansion)



def _cancelled(expr: sp.Expr) -> sp.Expr | None:
    """``cancel(together(expr))`` when its coefficients, generators and the expansion it
    implies are small, else None."""
    if generators(expr) > LIMITS["generators"] or bits(expr) > LIMITS["bits"]:
        return None
    combined = sp.together(expr)
    if node_count(combined, 4 * LIMITS["nodes"]) > 4 * LIMITS["nodes"]:
        return None
    num, den = sp.fraction(combined)
    limit = LIMITS["terms"]
    if expanded_terms(num, limit) > limit or expanded_terms(den, limit) > limit:
        return None
    return sp.cancel(combined)


def _small_factor(poly: sp.Expr) -> sp.Expr:
    """``factor`` of a polynomial only when it is tiny (few generators, low degree, few
    terms, small coefficients, no floats): there its run time is bounded."""
    if poly.is_number or not poly.is_Add or poly.has(sp.Float, sp.Dummy):
        return poly
    if (len(poly.args) > LIMITS["factor_terms"] or bits(poly) > LIMITS["factor_bits"]
            or generators(poly) > LIMITS["factor_generators"]):
        return poly
    try:
        degree = sp.Poly(poly).total_degree()
    except sp.PolynomialError:
        return poly
    if degree < 2 or degree > LIMITS["factor_degree"]:
        return poly
    return sp.factor(poly)


@lru_cache(maxsize=8192)
def _factor_out(expr: sp.Expr) -> sp.Expr:
    """A sum with its common factors in front: the numeric content (and -1 when every term is
    negative) and the powers every term shares, ``a x/2 + b x/2 -> x (a + b)/2`` (memoised,
    bounded: the groupings of an entry and its small-factor form ask for the same sums)."""
    terms = sp.Add.make_args(expr)
    if len(terms) < 2:
        return expr
    split = [t.as_coeff_Mul() for t in terms]
    if not all(c.is_Rational for c, _ in split):
        return expr
    numerators = [abs(int(c.p)) for c, _ in split]
    denominators = [int(c.q) for c, _ in split]
    content = sp.Rational(sp.igcd(*numerators), sp.ilcm(*denominators))
    if all(c.p < 0 for c, _ in split):  # negative rationals (SymPy's is_negative is slower)
        content = -content
    powers: list[dict[sp.Expr, int]] = []
    for _, rest in split:
        factors: dict[sp.Expr, int] = {}
        for f in sp.Mul.make_args(rest):
            base, exp = f.as_base_exp()
            if not exp.is_Integer:
                base, exp = f, sp.Integer(1)
            factors[base] = factors.get(base, 0) + int(exp)
        powers.append(factors)
    # only a base in every term can be common
    shared = set(powers[0]).intersection(*powers[1:])
    common = sp.Integer(1)
    for base in sorted(shared, key=sp.default_sort_key):
        exps = [p[base] for p in powers]
        if all(e > 0 for e in exps):
            common *= base ** min(exps)
        elif all(e < 0 for e in exps):
            common *= base ** max(exps)
    if content == 1 and common == 1:
        return expr
    divisor = content * common
    inner = sp.Add(*[t / divisor for t in terms])
    return _with_coefficient(content, common * inner if common != 1 else inner)


def _with_coefficient(coefficient: sp.Expr, expr: sp.Expr) -> sp.Expr:
    """``coefficient * expr`` without distributing a number over a sum: -(L + W), (a + b)/2."""
    if coefficient == -1 and expr.is_Add:
        return sp.Mul(sp.Integer(-1), expr, evaluate=False)
    return _keep_coeff(coefficient, expr)


def _grouped(expanded: sp.Expr, keys: set[sp.Expr] | None = None) -> sp.Expr:
    """An expanded sum collected over ``keys`` (factors: sin(theta), v_1, ...; by default the
    trigonometric functions of its variables), common factors pulled out of every group and
    then of the whole."""
    terms = sp.Add.make_args(expanded)
    if len(terms) < 2:
        return expanded
    groups: dict[sp.Expr, list[sp.Expr]] = {}
    for t in terms:
        key, rest = [], []
        for f in sp.Mul.make_args(t):
            base = f.as_base_exp()[0]
            keyed = (isinstance(base, TRIG) and not base.is_number) if keys is None \
                else base in keys
            (key if keyed else rest).append(f)
        groups.setdefault(sp.Mul(*key), []).append(sp.Mul(*rest))
    if len(groups) == 1:
        return _factor_out(expanded)
    parts = [_factor_out(sp.Add(*groups[k])) * k
             for k in sorted(groups, key=sp.default_sort_key)]
    return _factor_out(sp.Add(*parts))


def _linear_symbols(terms: tuple[sp.Expr, ...]) -> set[sp.Expr]:
    """Symbols that appear to the first power in the terms that have them, no two in one term
    (the wheel speeds of a forward kinematics row), chosen greedily, most frequent first."""
    seen: dict[sp.Expr, int] = {}
    bad: set[sp.Expr] = set()
    per_term = []
    for t in terms:
        here = set()
        for f in sp.Mul.make_args(t):
            base, exp = f.as_base_exp()
            if base.is_Symbol and not isinstance(base, FloatMask):
                (here.add(base) if exp == 1 else bad.add(base))
        per_term.append(here)
        for b in here:
            seen[b] = seen.get(b, 0) + 1
    chosen: set[sp.Expr] = set()
    for b in sorted(seen, key=lambda b: (-seen[b], sp.default_sort_key(b))):
        if b in bad or seen[b] < 2:
            continue
        if not any(b in here and here & chosen for here in per_term):
            chosen.add(b)
    return chosen if len(chosen) > 1 else set()


def _partly_grouped(grouped: sp.Expr) -> sp.Expr | None:
    """A grouped sum with a fraction shared by some groups only pulled out of those:
    L thetadot + ((xdot + sqrt(3) ydot) sin(theta) + ...)/2 rather than (2 L thetadot + ...)/2."""
    coefficient, inner = grouped.as_coeff_Mul()
    if coefficient.q == 1 or not inner.is_Add:
        return None
    whole = [t for t in inner.args if (t * coefficient).as_coeff_Mul()[0].q == 1]
    if not whole or len(whole) == len(inner.args):
        return None
    rest = [t * coefficient for t in inner.args if t not in whole]
    return sp.Add(*[t * coefficient for t in whole], _factor_out(sp.Add(*rest)))


def _groupings(expanded: sp.Expr) -> list[sp.Expr]:
    """``expanded`` grouped over all its variable angles, over each one alone (the heading
    theta alone: (v_1 sin(beta_1) + ...) sin(theta) + ...) and over its linear symbols
    (v_1 (L sin(beta_1) - W cos(beta_1)) + ...), with partial forms."""
    choices: list[set[sp.Expr] | None] = [None]
    terms = sp.Add.make_args(expanded)
    if len(terms) <= 2:  # nothing to group: the common factors only
        return [_factor_out(expanded)]
    if len(terms) <= LIMITS["group_terms"]:
        variable = sorted({a for a in angles_of(expanded) if not a.is_number},
                          key=sp.default_sort_key)
        if 1 < len(variable) <= LIMITS["angles"]:
            choices += [{f(a) for f in TRIG} for a in variable]
        linear = _linear_symbols(terms)
        if linear:
            choices.append(linear)
    forms = []
    for choice in choices:
        grouped = _grouped(expanded, choice)
        partly = _partly_grouped(grouped)
        forms += [grouped] if partly is None else [grouped, partly]
    return forms


def _display_forms(rational: sp.Expr) -> list[sp.Expr]:
    """A cancelled rational function as grouped numerator over factored denominator."""
    num, den = sp.fraction(rational)
    num_x, den_x = _expand(num), _expand(den)
    if num_x is None or den_x is None:
        return []
    den_form = _factor_out(_small_factor(den_x))
    forms = [g / den_form for g in _groupings(num_x)]
    factored = _small_factor(num_x)
    if factored is not num_x:
        forms.append(_factor_out(factored) / den_form)
    return forms


def _reduce_power(poly: sp.Expr, square: sp.Expr, other: sp.Expr) -> sp.Expr:
    """``poly`` with every ``square``^k (k >= 2) written over ``1 - other^2``."""
    powers = {p: square ** (int(p.exp) % 2) * (1 - other**2) ** (int(p.exp) // 2)
              for p in atoms_of(poly, sp.Pow) if p.base == square and p.exp.is_Integer
              and p.exp >= 2}
    return sp.expand(poly.xreplace(powers)) if powers else poly


def _pythagoras(poly: sp.Expr, angles: list[sp.Expr]) -> sp.Expr:
    """The shortest of ``poly`` and ``poly`` with sin^2 + cos^2 = 1 used either way, angle
    by angle (``poly`` is an expanded polynomial of few terms)."""
    for a in angles:
        s, c = sp.sin(a), sp.cos(a)
        poly = cheapest([poly, _reduce_power(poly, s, c), _reduce_power(poly, c, s)])
    return poly


def _to_tan(expr: sp.Expr) -> sp.Expr:
    """sin(a)^p cos(a)^-q -> tan(a)^min(p, q) (...) in every product."""
    if expr.is_Atom:
        return expr
    args = [_to_tan(a) for a in expr.args]
    if not expr.is_Mul:
        return expr.func(*args) if args != list(expr.args) else expr
    powers: dict[sp.Expr, list[sp.Expr]] = {}
    rest = []
    for a in args:
        base, exp = a.as_base_exp()
        if isinstance(base, (sp.sin, sp.cos)) and exp.is_Integer:
            powers.setdefault(base.args[0], [sp.Integer(0), sp.Integer(0)])[
                0 if isinstance(base, sp.sin) else 1] += exp
        else:
            rest.append(a)
    if not any(p > 0 > q for p, q in powers.values()):
        return expr.func(*args) if args != list(expr.args) else expr
    for angle in sorted(powers, key=sp.default_sort_key):
        p, q = powers[angle]
        k = min(p, -q) if p > 0 > q else sp.Integer(0)
        rest += [sp.tan(angle) ** k, sp.sin(angle) ** (p - k), sp.cos(angle) ** (q + k)]
    return sp.Mul(*rest)


def _needs_trig(expanded: sp.Expr, powers: set[sp.Basic] | None = None) -> bool:
    """tan, a trigonometric denominator or a square: the trigonometric passes may shorten
    (``powers``: the powers in ``expanded`` if known)."""
    for p in atoms_of(expanded, sp.Pow) if powers is None else powers:
        if isinstance(p.base, TRIG) and (p.exp.is_negative or p.exp >= 2):
            return True
    return expanded.has(sp.tan)


def _trig_forms(expr: sp.Expr, display: bool) -> list[sp.Expr]:
    """tan -> sin/cos, cancelled, the Pythagorean identity either way, sin/cos -> tan."""
    angles = sorted(angles_of(expr), key=sp.default_sort_key)
    if len(angles) > LIMITS["angles"] or node_count(
            expr, LIMITS["trig_nodes"]) > LIMITS["trig_nodes"]:
        return []
    tangents = {t: sp.sin(t.args[0]) / sp.cos(t.args[0]) for t in atoms_of(expr, sp.tan)}
    rational = _cancelled(expr.xreplace(tangents))
    if rational is None:
        return []
    num, den = sp.fraction(rational)
    num_x, den_x = _expand(num), _expand(den)
    if num_x is None or den_x is None:
        return []
    reduced = _pythagoras(num_x, angles) / _pythagoras(den_x, angles)
    bases = [rational, reduced]
    again = _cancelled(reduced)
    if again is not None:
        bases.append(again)
    forms: list[sp.Expr] = []
    for base in bases:
        shown = _display_forms(base) if display else [sp.factor_terms(base)]
        forms += shown + [_to_tan(f) for f in shown]
    return forms


def _primitive(add: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """A sum as numeric content and primitive part with a positive leading term."""
    content, primitive = add.as_content_primitive()
    if primitive.could_extract_minus_sign():
        content, primitive = -content, -primitive
    return content, primitive


def _mask_denominators(expr: sp.Expr) -> tuple[sp.Expr, dict[sp.Basic, sp.Basic]]:
    """Sums that divide (up to a numeric factor) as opaque symbols wherever they occur, so
    that expansion keeps them whole and a factor shared by a numerator and its denominator
    cancels by itself: 16 (L^2 + W^2) x / (64 (L^2 + W^2)) -> x/4. The masked expression and
    the map back."""
    bases = {_primitive(p.base)[1] for p in atoms_of(expr, sp.Pow)
             if p.exp.is_negative and p.base.is_Add and not p.base.is_number}
    if not bases:
        return expr, {}
    masks = {b: sp.Dummy(f"den{i}") for i, b in enumerate(sorted(bases, key=sp.default_sort_key))}

    def visit(e: sp.Expr) -> sp.Expr:
        if e.is_Atom:
            return e
        args = [visit(a) for a in e.args]
        new = e.func(*args) if args != list(e.args) else e
        if new.is_Add:
            content, primitive = _primitive(new)
            if primitive in masks:
                return content * masks[primitive]
        return new

    return visit(expr), {d: b for b, d in masks.items()}


def _tidy_masked(expr: sp.Expr) -> sp.Expr:
    masked, unmask = _mask_denominators(expr)
    expanded = _expand(masked)
    if expanded is None:
        return expr
    forms: list[sp.Expr | None] = list(_groupings(expanded))
    if not unmask:
        forms.append(_factor_out(_small_factor(expanded)))
    candidates = [expr] + [f.xreplace(unmask) if unmask else f for f in forms if f is not None]
    powers = atoms_of(expanded, sp.Pow)
    divided = any(p.base in unmask and p.exp.is_negative for p in powers)
    if divided and node_count(expr, LIMITS["cancel_nodes"]) <= LIMITS["cancel_nodes"]:
        # a sum still divides: a polynomial gcd may find a factor it shares with the numerator
        cancelled = _cancelled(expr)
        if cancelled is not None:
            candidates += _display_forms(cancelled)
    if _needs_trig(expanded, powers):
        candidates += _trig_forms(expr, display=True)
    if any(isinstance(p.base, (sp.sin, sp.cos)) and p.exp.is_negative
           for p in powers):  # a sine over a cosine may become a tangent
        candidates += [_to_tan(c) for c in candidates[1:]]
    return cheapest(candidates, angles_of(expr))


def _fold_constants(expr: sp.Expr) -> tuple[sp.Expr, bool]:
    """``expr`` with every maximal constant subexpression through ``_tidy_number``, and
    whether ``expr`` itself is constant (then the caller tidies it)."""
    if expr.is_Atom:
        return expr, not isinstance(expr, sp.Symbol)
    results = [_fold_constants(a) for a in expr.args]
    if all(constant for _, constant in results):
        return expr, True
    args = [_tidy_number(a) if constant and not a.is_Atom else a for a, constant in results]
    return (expr.func(*args) if args != list(expr.args) else expr), False


@lru_cache(maxsize=8192)
def _tidy(expr: sp.Expr) -> sp.Expr:
    if expr.is_Atom:
        return expr
    if node_count(expr, LIMITS["number_nodes"]) > LIMITS["number_nodes"]:
        return expr
    expr, constant = _fold_constants(expr)
    if constant:
        return _tidy_number(expr)
    if node_count(expr, LIMITS["nodes"]) > LIMITS["nodes"]:
        return expr
    # floats (also those folding just made) as symbols; tidy() evaluates their parts at the end
    return _tidy_masked(with_masks(expr))

@lru_cache(maxsize=8192)
def _tidy_number(expr: sp.Expr) -> sp.Expr:
    """A constant: with floats, one 30-digit float; exact, expanded and radicals moved out
    of denominators when small, a 30-digit float when it stays longer than
    ``LIMITS["number_ops"]`` or has nested radicals (cos(pi/20))."""
    if expr.is_Atom:
        return expr
    if expr.has(sp.Float):
        return evaluated(expr, exact=False)
    best = expr
    if (node_count(expr, LIMITS["number_nodes"]) <= LIMITS["number_nodes"]
            and expanded_terms(expr, LIMITS["number_terms"]) <= LIMITS["number_terms"]):
        expanded = sp.expand(expr)
        candidates = [expr, expanded]
        if (any(p.exp.is_negative and not p.base.is_Rational for p in atoms_of(expanded, sp.Pow))
                and node_count(expanded, 80) <= 80):
            candidates.append(sp.radsimp(expanded))
        best = cheapest(candidates)
    if best.is_Rational or (operations(best) <= LIMITS["number_ops"]
                            and not _nested_radical(best)):
        return best
    return evaluated(best, exact=True)


def _nested_radical(expr: sp.Expr) -> bool:
    """A root of something with a root in it (sqrt(5/8 - sqrt(5)/8)): no closed form worth
    reading, and products of them do not simplify."""
    roots = [p for p in atoms_of(expr, sp.Pow) if not p.exp.is_Integer]
    return any(r.base.has(*[q for q in roots if q is not r]) for r in roots)


def tidy(expr: sp.Expr) -> sp.Expr:
    """A readable form of one entry (bounded passes, see the module docstring): rational
    functions cancelled, sums grouped over sin/cos of the variables with common factors in
    front, small trigonometric entries rewritten (sin/cos -> tan, sin^2 + cos^2 = 1)."""
    return without_masks(_tidy(with_masks(sp.sympify(expr))))


def _tidy_entry(masked: sp.Expr) -> sp.Expr:
    """``tidy`` of an expression whose floats are masked already."""
    return without_masks(_tidy(masked))


def tidy_matrix(matrix: sp.MatrixBase) -> sp.Matrix:
    return sp.Matrix(matrix).applyfunc(tidy)


def tidy_staged(staged: Staged, mapping: dict | None = None, value: bool = True,
                inline: bool = True) -> Staged:
    """``staged`` at ``mapping`` (symbol -> value) with every term tidied in order, and every
    entry of the value if ``value``; terms that become a number, a symbol or (if ``inline``)
    another short expression (``-(L + W)``) are substituted into what follows and dropped, so
    that what cancels between them does (G_13 = J_13 + J_23 + J_33 + J_43 = 0; with folded
    30-digit constants, 0 rather than 1e-31). Several quantities at one mapping: ``Folding``."""
    return Folding(mapping).staged(staged, value, inline)


_Chain = tuple[dict[sp.Basic, sp.Basic], tuple[Term, ...], dict[sp.Basic, tuple[sp.Basic, bool]]]


class Folding:
    """``tidy_staged`` at one ``mapping`` for several quantities, which share the work: each
    chain of terms is tidied once, and the values are substituted through its folded terms
    with each distinct subexpression substituted once. A model's J#, fk_global, df/dq and
    df/du share J#'s terms and most of their subexpressions (a 40-wheel omni: 133 terms, and
    14,288 tree nodes in the four values of which 1,025 are distinct), which SymPy's
    ``xreplace`` walks as trees. Lives as long as its caller keeps it (one document)."""

    def __init__(self, mapping: dict | None = None) -> None:
        self._mapping = {k: with_masks(sp.sympify(v)) for k, v in (mapping or {}).items()}
        self._chains: dict[tuple[tuple[Term, ...], bool], _Chain] = {}

    def staged(self, staged: Staged, value: bool = True, inline: bool = True) -> Staged:
        """What ``tidy_staged(staged, mapping, value, inline)`` returns."""
        folded, terms, memo = self._chain(staged.terms, inline)
        masked = with_masks(staged.value)
        finish = _tidy_entry if value else without_masks
        entries = [finish(_substituted(e, folded, memo)[0]) for e in masked]
        return Staged(terms, sp.ImmutableMatrix(*masked.shape, entries))

    def _chain(self, chain: tuple[Term, ...], inline: bool) -> _Chain:
        """The terms' substitutions (the mapping and the folded terms), the terms kept, and
        the memo of substitutions through them."""
        key = (chain, inline)
        if key not in self._chains:
            folded = dict(self._mapping)
            terms: list[Term] = []
            for t in chain:
                expr = _tidy_entry(with_masks(t.expr).xreplace(folded))
                if expr.is_number or expr.is_Symbol or (
                        inline and operations(expr) <= LIMITS["inline_ops"]):
                    folded[t.symbol] = with_masks(expr)
                else:
                    terms.append(Term(t.symbol, expr, t.latex))
            self._chains[key] = (folded, tuple(terms), {})
        return self._chains[key]


def _substituted(expr: sp.Basic, rule: dict[sp.Basic, sp.Basic],
                 memo: dict[sp.Basic, tuple[sp.Basic, bool]]) -> tuple[sp.Basic, bool]:
    """SymPy's ``expr._xreplace(rule)`` (the new expression and whether a rule applied below),
    each distinct subexpression once: ``memo`` holds the results under ``rule`` so far."""
    if not rule:
        return expr, False
    return rewritten(expr, rule.get, memo)


def tidy_expanded(staged: Staged, budget: int | None = None) -> sp.Matrix | None:
    """The value of a (tidied) ``staged`` with every term substituted, each entry tidied;
    None when an entry grows beyond ``LIMITS["nodes"]``, or when the tidied entries so far
    have more than ``budget`` operations (a caller that would refuse that form need not
    tidy the rest: tidying never adds operations)."""
    resolved: dict[sp.Basic, sp.Basic] = {}
    for t in staged.terms:
        resolved[t.symbol] = with_masks(t.expr).xreplace(resolved)
    entries = [with_masks(e).xreplace(resolved) for e in staged.value]
    if any(node_count(e, LIMITS["nodes"]) > LIMITS["nodes"] for e in entries):
        return None
    tidied, ops = [], 0
    for e in entries:
        tidied.append(_tidy_entry(e))
        ops += operations(tidied[-1])
        if budget is not None and ops > budget:
            return None
    rows, cols = staged.value.shape
    return sp.Matrix(rows, cols, tidied)


def fewer_ops(expr: sp.Expr, limit: int = 40) -> sp.Expr:
    """A small trigonometric entry rewritten when that saves operations (for code, not for
    display): cos(s) + sin(s) tan(s) -> 1/cos(s). Entries above ``limit`` operations, and
    rewrites that change the angles (they would break the sharing of sin, cos between
    entries), are left alone; so are numeric contents inside sums (the rows' own form)."""
    if not expr.has(*TRIG) or node_count(expr, 4 * limit) > 4 * limit:
        return expr
    ops = sp.count_ops(expr)
    if ops > limit or not _needs_trig(expr):
        return expr
    masked, unmask = mask_floats(expr)
    candidates = [masked, _to_tan(masked)]
    common = sp.factor_terms(masked)
    if abs(common.as_coeff_Mul()[0]) == 1:
        candidates.append(common)
    candidates += _trig_forms(masked, display=False)
    best = cheapest(candidates, angles_of(masked), sp.count_ops)
    best = best.xreplace(unmask) if unmask else best
    return best if sp.count_ops(best) < ops else expr
