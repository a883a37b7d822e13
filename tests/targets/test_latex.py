"""The LaTeX document: every equation parsed back and compared with the model; compiles;
bounded rendering time; text typeset as written."""

import dataclasses
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import sympy as sp

from symkin import derive, load_robot
from symkin.derivation.simplify import LIMITS, fewer_ops, tidy
from symkin.targets import latex
from symkin.targets.latex.printer import TYPESETTABLE, escape_text
from tests.conftest import PRESETS, ROOT, model_of, require_tool

# a marker line (the contract with symkin verify-doc: ROBOT KIND [OPTIONS]) and its display
_DISPLAY = re.compile(r"^% symkin: (\S+) (\S+)((?: \S+)*)\n(\\\[ .*? \\\])$", re.M | re.S)
_TERM = re.compile(r"\\\[ \\fitwidth\{(.*?) = (.*)\} \\\]")
# an equation: the matrix, after an optional scalar factor on its own line (\frac{1}{\Delta})
_EQ = re.compile(r"\\\[ \\fitwidth\{[^\n]*? =\n(?:(\\frac[^\n]*)\n)?"
                 r"\\begin\{bmatrix\}\n(.*?)\n\\end\{bmatrix\}\n\} \\\]", re.S)


def displays(text):
    """(robot, kind, options, display) for every marker line, in document order."""
    return [(robot, kind, options.split(), shown)
            for robot, kind, options, shown in _DISPLAY.findall(text)]


def parse_displays(model, text):
    """key -> (factor, matrix body) of every equation, and key -> [(term LaTeX, definition)]
    of the terms displayed before it (kind define, with the equation's options)."""
    equations, terms, pending = {}, {}, []
    for robot, kind, options, shown in displays(text):
        assert robot == model.robot.name
        if kind == "define":
            pending.append((options, *_TERM.fullmatch(shown).groups()))
        elif kind not in ("coupling", "effective_track"):
            assert options in ([], ["delta=0"]), (kind, options)
            key = kind if options else f"{kind}_misaligned"
            assert key not in equations and all(o == options for o, _, _ in pending), key
            terms[key] = [(lhs, definition) for _, lhs, definition in pending]
            pending = []
            equations[key] = _EQ.fullmatch(shown).groups()
        else:
            assert options == [] and not pending, kind
    assert not pending
    return equations, terms


def model_quantities(model):
    """key -> (model quantity, nominal?) for every equation the document must contain."""
    out = {"J": (model.J, True), "jsharp": (model.jsharp, True),
           "fk_global": (model.fk_global, True), "ik_global": (model.ik_global, True),
           "dfdq": (model.dfdq, True), "dfdu": (model.dfdu, True),
           "J_misaligned": (model.J, False), "jsharp_misaligned": (model.jsharp, False)}
    if model.C1.rows:
        out["C1"] = (model.C1, True)
    if model.contact is not None:
        out["B"] = (model.contact.B, True)
    if model.sigma is not None:
        out["Sigma"] = (model.sigma, True)
    if model.steers:
        out["ik"] = (model.ik, True)
        out["ik_misaligned"] = (model.ik, False)
    elif model.inverse.kind == "contact":  # the contact inverse K^+ xi, at nominal
        out["ik"] = (model.ik, True)
    return out


def _only(text: str, kinds: set[str]) -> str:
    """The document with only its nominal (delta=0) displays of ``kinds`` marked, with the
    defines just before each (everything before the first marker kept)."""
    lines = text.splitlines(keepends=True)
    starts = [i for i, line in enumerate(lines) if line.startswith("% symkin: ")]
    kept, pending = lines[:starts[0]], []
    for a, b in zip(starts, starts[1:] + [len(lines)]):
        kind, *options = lines[a].split()[3:]
        if kind == "define":
            pending.append(lines[a:b])
        elif kind in kinds and options == ["delta=0"]:
            kept += [line for block in pending for line in block] + lines[a:b]
            pending = []
        else:
            pending = []
    return "".join(kept)


def check_parse_back(model, text, keys=None, only=None):
    """Every marked display of the LaTeX ``text`` (``only``: those of these kinds at delta=0)
    checked by ``symkin verify-doc`` against ``model`` (the document must state every model
    quantity once, each ok); returns the number of entries of the equations ``keys``
    (default: all)."""
    from symkin.verify.doc_check import verify_document

    equations, _ = parse_displays(model, text)
    assert set(equations) == set(model_quantities(model))
    if only is not None:
        text = _only(text, only)
        assert {key for key, _ in parse_displays(model, text)[0].items()} == set(only)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{model.robot.name}.tex"
        path.write_text(text, encoding="utf-8")
        results, _ = verify_document(path, lambda name: model.robot, lambda robot: model)
    assert [(r.line, r.detail) for r in results if r.status != "ok"] == []
    assert len(results) >= len(parse_displays(model, text)[0])  # each equation checked
    entries = 0
    for key, (_, body) in equations.items():
        if keys is None or key in keys:
            rows = body.split(" \\\\\n")
            entries += len(rows) * len(rows[0].split(" & "))
    return entries


@pytest.mark.parametrize("name", PRESETS)
def test_every_equation_parses_back_to_the_model(name):
    model = model_of(name)
    ((_, text),) = latex.render(model)
    assert check_parse_back(model, text) > 20


@pytest.mark.parametrize("name", ["skid4", "skid6"])
def test_effective_track_parses_back_to_the_closed_form(name, tmp_path):
    """The skid-steer presets state chi (omega = (v_R - v_L) / (chi T)); verify-doc finds it
    equal to derivation.contact's closed form (kind effective_track), and a wrong one not."""
    from symkin.verify.doc_check import verify_document

    model = model_of(name)
    ((_, text),) = latex.render(model)
    assert "wheel\\_separation\\_multiplier" in text
    block = text[text.index(f"% symkin: {name} effective_track\n"):]
    block = block[:block.index(" \\]") + 3]
    wrong = block.replace(r"\chi = ", r"\chi = 2 + ", 1)
    for shown, status in ((block, "ok"), (wrong, "mismatch")):
        path = tmp_path / "chi.tex"
        path.write_text(shown)
        (result,) = verify_document(path, lambda _: model.robot, lambda _: model)[0]
        assert (result.marker.kind, result.status) == ("effective_track", status)


def test_misaligned_jsharp_has_the_determinant_in_front():
    """J#(delta) = 1/Delta [C ...]: the factor is printed once, and the parse-back above
    multiplies it in (a wrong factor fails there)."""
    for name in ("omni3", "mecanum", "swerve4"):
        ((_, text),) = latex.render(model_of(name))
        block = text[text.index(f"% symkin: {name} jsharp\n"):]
        block = block[:block.index("\\end{bmatrix}")]
        assert "\\frac{1}{\\Delta}\n\\begin{bmatrix}" in block, name
        matrix = block[block.index("\\begin{bmatrix}"):]
        assert "\\Delta" not in matrix, name


def _omni(name, angles):
    """A description of Swedish omniwheels (gamma = 0) tangential to a circle of radius L at
    the polar angles ``angles`` (docs/guide/describing.md format)."""
    wheels = "".join(f"""
[[wheels]]
name = "w{i + 1}"
label = "{i + 1}"
type = "swedish"
alpha = "{a}"
l = "L"
beta = "pi"
gamma = 0
radius = "r"
driven = true
""" for i, a in enumerate(angles))
    return f"""[robot]
name = "{name}"
title = "{name}"

[parameters.r]
value = 0.05
unit = "m"
description = "wheel radius"

[parameters.L]
value = 0.2
unit = "m"
description = "centre to wheel"
""" + wheels


STRESS = {
    "omni3_uneven": ["0deg", "100deg", "230deg"],
    "omni20": [f"{i}*pi/10" for i in range(20)],
    "omni40": [f"{i}*pi/20" for i in range(40)],
}


def test_latex_of_uneven_and_many_wheel_omnis_is_bounded_and_right(tmp_path, monkeypatch):
    """Rendering was 9-13 s (uneven spacing), 5-11 s (20 wheels) and more than 60 s
    (40 wheels) with a general simplify. What is asserted is the cause: no general
    simplify, trigsimp or nsimplify runs while rendering, factor only on tiny polynomials
    (the bounded passes do the work; their timings are in ``make bench``'s scaling table),
    plus a hang guard far above the noise of a loaded machine. The nominal J and J# still
    equal the model."""
    def refuse(*args, **kwargs):
        raise AssertionError("a general SymPy simplification ran while rendering")

    factor = sp.factor

    def tiny_factor(poly, *args, **kwargs):  # factor is allowed on tiny polynomials only
        assert len(sp.Add.make_args(poly)) <= LIMITS["factor_terms"], poly
        return factor(poly, *args, **kwargs)

    for name, angles in STRESS.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(_omni(name, angles))
        model = derive(load_robot(str(path)))
        with monkeypatch.context() as patch:
            for module, fn in ((sp, "simplify"), (sp, "nsimplify"), (sp, "trigsimp"),
                               (sys.modules["sympy.simplify.simplify"], "simplify"),
                               (sys.modules["sympy.simplify.simplify"], "nsimplify"),
                               (sys.modules["sympy.simplify.trigsimp"], "trigsimp")):
                patch.setattr(module, fn, refuse)
            patch.setattr(sp, "factor", tiny_factor)
            start = time.perf_counter()
            ((_, text),) = latex.render(model)
            elapsed = time.perf_counter() - start
        assert elapsed < 30.0, (name, elapsed)  # hang guard: the regression was > 60 s
        # J and J# at scale (every display of every preset: the test above)
        assert check_parse_back(model, text, keys={"J", "jsharp"},
                                only={"J", "jsharp"}) >= 2 * 3 * len(angles)
        assert "e-3" not in text.split(f"% symkin: {name} J\n")[0]  # no float noise


def test_latex_is_deterministic_across_runs_and_hash_seeds(tmp_path):
    """Byte-identical documents: again in this process and in fresh processes with other
    hash seeds (set iteration order must not leak into the output)."""
    path = tmp_path / "omni3_uneven.toml"
    path.write_text(_omni("omni3_uneven", STRESS["omni3_uneven"]))
    script = (
        "import sys\n"
        "from symkin import derive, load_robot\n"
        "from symkin.targets import latex\n"
        "for spec in sys.argv[1:]:\n"
        "    sys.stdout.write(latex.render(derive(load_robot(spec)))[0][1])\n"
    )
    specs = ["mecanum", "swerve4", str(path)]
    here = "".join(latex.render(derive(load_robot(spec)))[0][1] for spec in specs)
    assert here == "".join(latex.render(derive(load_robot(spec)))[0][1] for spec in specs)
    for seed in ("1", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT)}
        out = subprocess.run([sys.executable, "-c", script, *specs], capture_output=True,
                             text=True, env=env, cwd=ROOT, timeout=300, check=True).stdout
        assert out == here, seed


def test_tidy_is_bounded_on_user_controlled_expressions():
    """What made simplify/factor hang: a coefficient of 10^-600 (Wang's factorisation looped
    in nextprime), a product of 25 sums (2^25 terms when expanded), trigonometry of many
    angles. Each returns at once, and equal to its input."""
    xs = sp.symbols("x0:25", real=True)
    ys = sp.symbols("y0:25", real=True)
    L, W, t = sp.symbols("L W theta", real=True)
    tiny = sp.Rational(1, 10**600)
    cases = [
        tiny * L**2 * xs[0] + tiny * L * W * xs[1] + (tiny * L + W) ** 2 / (L + W),
        sp.Mul(*[x + y for x, y in zip(xs, ys)]) / (L + W),
        sum(sp.sin(k * t + x) * sp.cos(x) ** 2 for k, x in enumerate(xs[:12])),
        (L**2 - W**2) * sp.cos(t) ** 3 / ((L + W) * (1 - sp.sin(t) ** 2)),
    ]
    for expr in cases:
        start = time.perf_counter()
        out = tidy(expr)
        code = fewer_ops(expr)
        assert time.perf_counter() - start < 20.0, expr  # hang guard: these looped
        point = {s: sp.Rational(k + 3, 7 + k) for k, s in enumerate(
            sorted(expr.free_symbols, key=sp.default_sort_key))}
        for form in (out, code):
            assert abs((form - expr).xreplace(point).evalf(40)) < sp.Float("1e-30"), expr


def test_tidy_keeps_presets_closed_forms_and_floats():
    L, W, s, v1, v2 = sp.symbols("L W steer v_1 v_2", real=True)

    def shown(expr, expected):
        out = tidy(expr)
        assert str(out) == expected
        assert sp.simplify(out - expr) == 0  # small: a general simplify is fine in a test

    # sin/cos -> tan, the Pythagorean identity, cancelled common factors, factored sums
    shown(sp.sin(s) / (W * sp.cos(s)), "tan(steer)/W")
    shown(v1 * (sp.tan(s) ** 2 + 1) / (2 * W) + v2 * (sp.tan(s) ** 2 + 1) / (2 * W),
          "(v_1 + v_2)/(2*W*cos(steer)**2)")
    shown(16 * (L + W) / (32 * (-L - W) ** 2 + 32 * (L + W) ** 2), "1/(4*(L + W))")
    shown(v1 * sp.cos(s) * sp.tan(s) / W, "v_1*sin(steer)/W")
    shown(-L - W, "-(L + W)")
    assert fewer_ops(sp.sin(s) * sp.tan(s) + sp.cos(s)) == 1 / sp.cos(s)
    # no phase shift: cos + sin stays over the same angle
    assert tidy(sp.cos(s) + sp.sin(s)).atoms(sp.sin, sp.cos) == {sp.sin(s), sp.cos(s)}
    # floats stay floats (never rationalised); sums that cancel at 30 digits are 0
    c = sp.Float("0.7071067811865475244008443621", 30)
    assert tidy(c * L) == c * L
    assert tidy(L * (c * sp.sqrt(2) - 1) + W) == W


def test_document_has_tables_rule_and_class():
    model = model_of("mecanum")
    ((name, text),) = latex.render(model)
    assert name == "mecanum.tex"
    assert text.startswith("% mecanum.tex: generated by symkin")
    assert "front\\_left & swedish" in text
    assert "\\delta_{1}" in text  # misalignment symbols kept in the misaligned forms
    # the structural class and the rule in math mode, no plain-text formulas left
    assert "type $(3,0)$: $\\delta_m = 3$, $\\delta_s = 0$, holonomic" in text
    assert "Forward kinematics: $J^{\\#} = J^{+} = (J^\\top J)^{-1} J^\\top$ (least squares: " \
           "the robot is redundant)." in text
    assert "delta\\_m" not in text and "J\\#" not in text and "\\^{}" not in text
    # parameter values as the description wrote them, not as fractions
    assert "r & r & $0.0895$ & m &" in text and "W & W & $0.225$ & m &" in text
    assert "179" not in text and "\\frac{9}{40}" not in text
    # T1 fonts: '->' in the misalignment descriptions prints as written
    assert "\\usepackage[T1]{fontenc}" in text and "(beta -> beta + delta)" in text


def test_values_print_as_written_and_limits_in_degrees(tmp_path):
    text = _omni("written", ["0", "2*pi/3", "4*pi/3"]).replace(
        'value = 0.05', 'value = 0.0500').replace(
        '[parameters.L]', '[parameters.a]\nvalue = "30deg"\nunit = "rad"\n\n'
        '[parameters.k]\nvalue = "pi/2 + 1e-3"\nunit = "rad"\n\n[parameters.L]')
    path = tmp_path / "written.toml"
    path.write_text(text)
    ((_, doc),) = latex.render(derive(load_robot(str(path))))
    assert "r & r & $0.05$ & m &" in doc  # the TOML float 0.0500 is 0.05
    assert "a & a & $30^{\\circ}$ & rad &" in doc
    assert "k & k & $0.001 + \\frac{\\pi}{2}$ & rad &" in doc
    ((_, ackermann),) = latex.render(model_of("ackermann"))
    assert "\\pm 40^\\circ" in ackermann


_ASCII_TEXT = "a\\b {c} $d$ 50% #1 x_y ^ ~ <<x>> a--b ''q'' ,,w `t` \"u\" |v| -> &"
_LATIN = "".join(c for c in sorted(TYPESETTABLE) if ord(c) > 0x7E)


def test_escape_text_keeps_every_character_as_written():
    assert escape_text("a_b -> c") == "a\\_b -> c"
    assert escape_text("a--b") == "a-{}-b"  # no en-dash ligature
    assert escape_text("<<x>>") == "<{}<x>{}>"  # no guillemets
    assert escape_text("\\{}$&%#^~`") == ("\\textbackslash{}\\{\\}\\$\\&\\%\\#"
                                         "\\textasciicircum{}\\textasciitilde{}"
                                         "\\textasciigrave{}")
    assert escape_text(_LATIN) == _LATIN  # UTF-8 input, T1/TS1 glyphs
    assert escape_text("\u4e2d\u202e") == "\\texttt{U+4E2D}\\texttt{U+202E}"
    assert len(_LATIN) == 96 + 7 and {"\u00b0", "\u00b5", "\u00d7", "\u2026"} <= TYPESETTABLE


def _compile(tmp_path, filename, text):
    """pdflatex with every lost glyph an error (a character the fonts cannot print)."""
    pdflatex = require_tool("pdflatex")
    (tmp_path / filename).write_text(
        text.replace("\\begin{document}", "\\tracinglostchars=3\n\\begin{document}", 1),
        encoding="utf-8")
    result = subprocess.run(
        [pdflatex, "-interaction=nonstopmode", "-halt-on-error", filename],
        cwd=tmp_path, capture_output=True, text=True, errors="replace", timeout=300,
    )
    assert result.returncode == 0, result.stdout[-2000:]
    log = (tmp_path / filename.replace(".tex", ".log")).read_text(errors="replace")
    assert "Missing character" not in log
    return (tmp_path / filename.replace(".tex", ".pdf")).stat().st_size


@pytest.mark.parametrize("name", ["mecanum", "ackermann"])
def test_document_compiles_with_pdflatex(name, tmp_path):
    ((filename, text),) = latex.render(model_of(name))
    assert _compile(tmp_path, filename, text) > 10_000


def test_the_steered_contact_inverse_document_compiles_and_states_its_rule(tmp_path):
    """The kart's IK is Newton steps: the document states the rule (residual, start, steps)
    and displays no IK (the steps as a display are hundreds of terms: the misaligned one
    overflowed TeX); every other display is there."""
    model = derive(load_robot(ROOT / "tests" / "corpus" / "good" / "kart.toml"))
    ((filename, text),) = latex.render(model)
    assert "safeguarded Newton steps" in text and r"K(\sigma^*)^{+} \xi" in text
    markers = set(re.findall(r"^% symkin: kart (\w+)", text, flags=re.M))
    assert markers == {"J", "C1", "B", "Sigma", "jsharp", "fk_global", "dfdq", "dfdu",
                       "coupling", "define"}
    assert "Inverse kinematics" not in text.replace("Inverse kinematics:", "")
    assert _compile(tmp_path, filename, text) > 10_000


def test_every_typesettable_character_compiles(tmp_path):
    """Title, summary, reference and parameter descriptions with every non-ASCII character
    the loader admits (Latin-1 and the typographic dashes, quotes and ellipsis), loaded from a
    description; then every ASCII character LaTeX treats specially, and characters outside
    the set (printed as code points), put into the model directly."""
    half = len(_LATIN) // 2
    text = _omni("texts", ["0", "2*pi/3", "4*pi/3"]).replace(
        'title = "texts"',
        f'title = "Title {_LATIN[:half]}"\nsummary = "Summary {_LATIN[half:]}"\n'
        f'reference = "Ref. {_LATIN}"').replace(
        'description = "wheel radius"', f'description = "radius {_LATIN}"')
    path = tmp_path / "texts.toml"
    path.write_text(text, encoding="utf-8")
    model = derive(load_robot(str(path)))
    ((filename, doc),) = latex.render(model)
    assert f"Title {_LATIN[:half]}" in doc and f"radius {_LATIN}" in doc
    assert _compile(tmp_path, filename, doc) > 10_000
    robot = dataclasses.replace(model.robot, title=_ASCII_TEXT, summary="\u4e2d\u6587 text")
    ((_, special),) = latex.render(dataclasses.replace(model, robot=robot))
    assert "\\texttt{U+4E2D}\\texttt{U+6587} text" in special
    assert _compile(tmp_path, "special.tex", special) > 10_000
