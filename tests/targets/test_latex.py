"""The LaTeX document: every equation parsed back and compared with the model; compiles."""

import re
import subprocess

import numpy as np
import pytest
import sympy as sp

from symkin.printing.latex_printer import LatexNames
from symkin.targets import latex
from tests.conftest import PRESETS, model_of, require_tool

parse_latex = pytest.importorskip("sympy.parsing.latex").parse_latex
pytest.importorskip("antlr4")

_TERM = re.compile(r"% symkin-term: (\S+) (\S+)\n\\\[ \\fitwidth\{(.*?) = (.*)\} \\\]\n")
_EQ = re.compile(r"% symkin-eq: (\S+)\n\\\[ \\fitwidth\{.*? =\n\\begin\{bmatrix\}\n(.*?)\n"
                 r"\\end\{bmatrix\}\n\} \\\]", re.S)
_UNPARSEABLE = ("\\operatorname", "H\\left")  # atan2 and the unit step: compared as text


def model_quantities(model):
    """key -> (model quantity, nominal?) for every equation the document must contain."""
    out = {"J": (model.J, True), "jsharp": (model.jsharp, True),
           "fk_global": (model.fk_global, True), "ik_global": (model.ik_global, True),
           "dfdq": (model.dfdq, True), "dfdu": (model.dfdu, True),
           "J_misaligned": (model.J, False), "jsharp_misaligned": (model.jsharp, False)}
    if model.C1.rows:
        out["C1"] = (model.C1, True)
    if model.sigma is not None:
        out["Sigma"] = (model.sigma, True)
    if model.steers:
        out["ik"] = (model.ik, True)
        out["ik_misaligned"] = (model.ik, False)
    return out


_FUNCTION = re.compile(r"\\(?:sin|cos|tan|arctan)(?:\^\{\d+\})?\{")


def group_functions(text):
    """Wrap every ``\\cos{...}`` call in braces: SymPy's parser otherwise reads
    ``\\cos{(a)} \\tan{(b)}`` as cos(a tan(b))."""
    out, i = [], 0
    while True:
        match = _FUNCTION.search(text, i)
        if match is None:
            return "".join(out) + text[i:]
        depth, j = 1, match.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        inner = group_functions(text[match.end():j - 1])
        out.append(text[i:match.start()] + "{" + text[match.start():match.end()] + inner + "}}")
        i = j


class Parser:
    """parse_latex with the document's compound symbols replaced by placeholders."""

    def __init__(self, model):
        self.names = LatexNames(model)
        self.placeholders = {}
        self.by_name = {}
        for i, (sym, tex) in enumerate(sorted(self.names.names.items(),
                                              key=lambda kv: -len(kv[1]))):
            if re.fullmatch(r"[A-Za-z]", tex):
                self.by_name[tex] = sym
            else:
                self.placeholders[tex] = f"z_{{{i}}}"
                self.by_name[f"z_{{{i}}}"] = sym

    def __call__(self, text):
        for tex, placeholder in self.placeholders.items():
            text = text.replace(tex, placeholder)
        # "W \\left(a + b\\right)" is a product, not a call of a function W
        text = re.sub(r"(?<=[A-Za-z0-9}])\s+\\left\(", r" \\cdot \\left(", text)
        expr = parse_latex(group_functions(text))
        return expr.xreplace({s: self.by_name[s.name] for s in expr.free_symbols})


def random_values(model, nominal, rng):
    values = {}
    for p in model.robot.parameters:
        if p.misalignment_of is not None:
            values[p.symbol] = 0.0 if nominal else rng.uniform(-0.15, 0.15)
        else:
            values[p.symbol] = float(p.value) * rng.uniform(0.8, 1.2)
    for sym in (*model.twist, *model.pose, *model.pose_dot, *model.inputs):
        values.setdefault(sym, rng.uniform(-1, 1))
    return {k: sp.Float(v, 30) for k, v in values.items()}


@pytest.mark.parametrize("name", PRESETS)
def test_every_equation_parses_back_to_the_model(name):
    model = model_of(name)
    ((_, text),) = latex.render(model)
    parse = Parser(model)
    names = parse.names
    terms = {}
    for key, sym_name, _lhs, definition in _TERM.findall(text):
        terms.setdefault(key, []).append((sym_name, definition))
    equations = {key: body for key, body in _EQ.findall(text)}
    expected = model_quantities(model)
    assert set(equations) == set(expected)
    rng = np.random.default_rng(5)
    checked = 0
    for key, (quantity, nominal) in expected.items():
        staged = quantity if hasattr(quantity, "terms") else None
        zero = {d: 0 for d in model.robot.misalignments}
        for _ in range(3):
            values = random_values(model, nominal, rng)
            env = dict(values)
            for sym_name, definition in terms.get(key, []):
                sym = next(t.symbol for t in staged.terms if t.symbol.name == sym_name)
                if any(u in definition for u in _UNPARSEABLE):
                    term = next(t for t in (staged.subs(zero) if nominal else staged).terms
                                if t.symbol == sym)
                    assert definition == names(term.expr) or nominal
                    env[sym] = term.expr.xreplace(env).evalf(30)
                else:
                    env[sym] = parse(definition).xreplace(env).evalf(30)
            rows = [r.split(" & ") for r in equations[key].split(" \\\\\n")]
            if staged is not None:
                reference = (staged.subs(zero) if nominal else staged).evaluate(values)
            else:
                reference = sp.Matrix(quantity).xreplace(values).evalf(30)
            assert (len(rows), len(rows[0])) == reference.shape, key
            for i, row in enumerate(rows):
                for j, entry in enumerate(row):
                    if any(u in entry for u in _UNPARSEABLE):
                        continue
                    value = parse(entry).xreplace(env).evalf(30)
                    ref = reference[i, j]
                    assert abs(value - ref) <= 1e-20 * max(1, abs(ref)), (key, i, j, entry)
                    checked += 1
    assert checked > 20


def test_document_has_tables_rule_and_class():
    model = model_of("mecanum")
    ((name, text),) = latex.render(model)
    assert name == "mecanum.tex"
    assert text.startswith("% mecanum.tex: generated by symkin")
    assert "front\\_left & swedish" in text
    assert "the robot is redundant" in text and "type (3,0)" in text
    assert "\\delta_{1}" in text  # misalignment symbols kept in the misaligned forms


@pytest.mark.parametrize("name", ["mecanum", "ackermann"])
def test_document_compiles_with_pdflatex(name, tmp_path):
    pdflatex = require_tool("pdflatex")
    ((filename, text),) = latex.render(model_of(name))
    (tmp_path / filename).write_text(text)
    result = subprocess.run(
        [pdflatex, "-interaction=nonstopmode", "-halt-on-error", filename],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stdout[-2000:]
    assert (tmp_path / filename.replace(".tex", ".pdf")).stat().st_size > 10_000
