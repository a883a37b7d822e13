"""The Markdown document: the LaTeX document's displays, marker for marker and string for
string (so the LaTeX parse-back covers it); GFM that GitHub and GitLab render (math in
fenced blocks, inline math without | or \\\\, text fields escaped); deterministic."""

import dataclasses
import os
import re
import subprocess
import sys

import pytest

from symkin import derive, load_robot
from symkin.cli import main
from symkin.description.loader import preset_path
from symkin.targets import latex, markdown
from symkin.targets.latex.document import content, equations
from symkin.targets.latex.printer import escape_text
from symkin.targets.markdown import escape_markdown, inline_math, prose
from symkin.targets.render import provenance
from tests.conftest import PRESETS, ROOT, model_of

# a marker line (ROBOT KIND [OPTIONS]) and the math fence on the next line
_MD_DISPLAY = re.compile(r"^<!-- symkin: (\S+) (\S+)((?: \S+)*) -->\n```math\n(.*?)\n```$",
                         re.M | re.S)
_TEX_DISPLAY = re.compile(r"^% symkin: (\S+) (\S+)((?: \S+)*)\n\\\[ (.*?) \\\]$", re.M | re.S)
_FITWIDTH = re.compile(r"\\fitwidth\{(.*?)\n?\}", re.S)


def md_displays(text):
    """(robot, kind, options, math) for every marker, in document order."""
    return [(r, k, o.split(), m) for r, k, o, m in _MD_DISPLAY.findall(text)]


def tex_displays(text):
    """The same for the LaTeX document, the \\fitwidth wrapper taken off."""
    def unwrapped(math):
        fit = _FITWIDTH.fullmatch(math)
        return fit.group(1) if fit else math  # effective_track has no \fitwidth

    return [(r, k, o.split(), unwrapped(m)) for r, k, o, m in _TEX_DISPLAY.findall(text)]


def documents(model):
    ((md_name, md),) = markdown.render(model)
    ((_, tex),) = latex.render(model)
    return md_name, md, tex


def outside_math(text):
    """The document without its fenced math and its HTML comments (preamble, markers)."""
    return re.sub(r"```math\n.*?\n```|<!--.*?-->", "", text, flags=re.S)


@pytest.mark.parametrize("name", PRESETS)
def test_every_equation_has_its_marker_and_the_latex_documents_math(name):
    model = model_of(name)
    filename, md, tex = documents(model)
    assert filename == f"{name}.md"
    shown = md_displays(md)
    # every marker line is followed by a math fence, and every fence has a marker
    assert md.count("<!-- symkin: ") == len(shown) == md.count("```math\n")
    assert all(r == name for r, _, _, _ in shown)
    keyed = [(k, o) for _, k, o, _ in shown if k not in ("define", "coupling",
                                                           "effective_track")]
    expected = []
    for eq in equations(model):
        misaligned = eq["key"].endswith("_misaligned")
        expected.append((eq["key"].removesuffix("_misaligned"), [] if misaligned else
                         ["delta=0"]))
        # the terms displayed before the equation: define, with the equation's options
        kinds = [(k, o) for _, k, o, _ in shown]
        end = kinds.index(expected[-1])
        terms = len(eq["display"].terms)
        assert kinds[end - terms:end] == [("define", expected[-1][1])] * terms, eq["key"]
        assert [m.split(" = ", 1)[0] for _, _, _, m in shown[end - terms:end]] == [
            symbol for _, symbol, _ in eq["display"].terms]
    assert keyed == expected
    # the displays are the LaTeX document's, marker for marker and character for character
    # (both print through LatexNames): the LaTeX parse-back test covers these entries
    assert shown == tex_displays(tex)
    assert sum(k == "coupling" for _, k, _, _ in shown) == sum(
        w.coupling is not None for w in model.robot.wheels)
    assert [k for _, k, _, _ in shown].count("effective_track") == (name in ("skid4", "skid6"))


@pytest.mark.parametrize("name", ["mecanum", "swerve4", "car4"])
def test_markdown_math_parses_back_to_the_model(name):
    """The Markdown's displays, put back into the LaTeX document's form, parse back to the
    model (tests.targets.test_latex.check_parse_back)."""
    check_parse_back = pytest.importorskip("tests.targets.test_latex").check_parse_back
    model = model_of(name)
    _, md, _ = documents(model)
    rebuilt = ""
    for robot, kind, options, math in md_displays(md):
        end = "\n}" if "\n" in math else "}"  # an equation's brace on a line of its own
        marker = " ".join([robot, kind, *options])
        rebuilt += f"% symkin: {marker}\n\\[ \\fitwidth{{{math}{end} \\]\n"
    assert check_parse_back(model, rebuilt) > 20


@pytest.mark.parametrize("name", PRESETS)
def test_markdown_is_github_flavoured_and_free_of_latex_markup(name):
    _, md, _ = documents(model_of(name))
    assert "\\fitwidth" not in md and "\\textsuperscript" not in md and "\\section" not in md
    text = outside_math(md)
    # inline math: $...$ pairs in every line, no | (a cell border) and no \\ (an escape)
    for line in text.splitlines():
        unescaped = re.sub(r"\\.", "", line)
        assert unescaped.count("$") % 2 == 0, line
        for math in re.findall(r"(?<!\\)\$(.*?)(?<!\\)\$", line):
            assert math and math == math.strip() and "|" not in math and "\\\\" not in math, line
    # every table row has as many cells as its header
    tables = re.findall(r"((?:^\|.*\|\n)+)", text, re.M)
    assert len(tables) == 2
    for table in tables:
        rows = [re.sub(r"\\.", "", row) for row in table.splitlines()]
        assert rows[1] == "|" + " --- |" * (rows[0].count("|") - 1)
        assert {row.count("|") for row in rows} == {rows[0].count("|")}, table
    assert "## Parameters" in md and "## Wheels" in md and "## Model" in md


def test_preamble_says_what_generated_it_from_what():
    model = model_of("mecanum")
    _, md, tex = documents(model)
    info = provenance(model)
    assert md.startswith(
        f"<!-- mecanum.md: generated by symkin {info['version']} from preset mecanum\n"
        f"(sha256 {info['digest']}) with the template markdown/ROBOT.md.jinja. Do not edit.\n"
        "-->\n\n# Four-wheel mecanum platform: kinematic model\n")
    assert tex.startswith(f"% mecanum.tex: generated by symkin {info['version']} from preset "
                          f"mecanum\n% (sha256 {info['digest']}) with the template latex/")
    assert md.count("-->") == md.count("<!--")


def test_document_has_the_latex_documents_tables_rule_and_class():
    _, md, _ = documents(model_of("mecanum"))
    assert "| $r$ | r | $0.0895$ | m | wheel radius |" in md
    assert ("| front\\_left | swedish ($\\gamma$) | $L$ | $W$ | "
            "$- \\arctan{\\left(\\frac{W}{L} \\right)} + \\frac{\\pi}{2}$ | $- \\frac{\\pi}{4}$ | "
            "$r$ | yes | $\\delta_{1}$ | -- |") in md
    assert "type $(3,0)$: $\\delta_m = 3$, $\\delta_s = 0$, holonomic (omnidirectional). " \
           "Forward kinematics: $J^{\\#} = J^{+} = (J^\\top J)^{-1} J^\\top$ (least squares: " \
           "the robot is redundant)." in md
    assert "$v_{1}$ (v\\_front\\_left, m/s),\n" in md
    _, car, _ = documents(model_of("car4"))
    assert "| $\\delta_{fl}$ | coupled |" in car and "limit $\\pm 35^\\circ$." in car
    _, skid, _ = documents(model_of("skid4"))
    assert "<!-- symkin: skid4 effective_track -->\n```math\n\\chi = \\frac{L^{2} w_{\\perp}}" \
           "{T^{2}} + 1\n```\n\n($\\chi = 1.851$ at the nominal values)" in skid


def test_stacked_rule_inline_has_no_double_backslash():
    """swerve4's rule stacks J over C_1 in a bmatrix: \\\\ is written \\cr inline."""
    _, md, tex = documents(model_of("swerve4"))
    assert "B = \\begin{bmatrix} J \\\\ C_1 \\end{bmatrix}" in tex
    assert "B = \\begin{bmatrix} J \\cr  C_1 \\end{bmatrix}$" in md


def test_escaping_markdown_text_inline_math_and_prose():
    assert escape_markdown("a_b *c* [d](e) <f> |g| #1 `h` ~i~ $j$ &amp; \\k !") == (
        "a\\_b \\*c\\* \\[d\\](e) \\<f\\> \\|g\\| \\#1 \\`h\\` \\~i\\~ \\$j\\$ \\&amp; "
        "\\\\k \\!")
    assert escape_markdown("- a") == "\\- a" and escape_markdown("12. b") == "12\\. b"
    assert escape_markdown("+") == "\\+" and escape_markdown("a - b") == "a - b"
    assert escape_markdown("caf\u00e9 \u00b5m") == "caf\u00e9 \u00b5m"
    assert inline_math(r"\left|x\right| + \|y\| \\ z") == \
        r"$\left\vert x\right\vert  + \Vert y\Vert  \cr  z$"
    assert prose(r"a_b ($x_1$) *c* $\dot q$.") == r"a\_b ($x_1$) \*c\* $\dot q$."


def _odd_text(tmp_path):
    """diffdrive with Markdown syntax in its title, summary, reference and a description."""
    odd = "*bold* _it_ |pipe| <b>tag</b> [link](x) #3 ~s~ a&b $5"
    text = preset_path("diffdrive").read_text().replace('name = "diffdrive"', 'name = "odd"')
    text = re.sub(r'^title = ".*"$', f'title = "# Title {odd}"', text, count=1, flags=re.M)
    text = re.sub(r'^summary = ".*"$', f'summary = "- Summary {odd}"', text, count=1,
                  flags=re.M)
    text = re.sub(r'^reference = ".*"$', f'reference = "1. Ref {odd}"', text, count=1,
                  flags=re.M)
    text = text.replace('description = "wheel radius"', f'description = "radius {odd}"')
    path = tmp_path / "odd.toml"
    path.write_text(text)
    return derive(load_robot(str(path))), odd


def test_text_fields_with_markdown_syntax_are_escaped(tmp_path):
    model, odd = _odd_text(tmp_path)
    ((_, md),) = markdown.render(model)
    escaped = escape_markdown(odd)
    assert escaped == ("\\*bold\\* \\_it\\_ \\|pipe\\| \\<b\\>tag\\</b\\> \\[link\\](x) \\#3 "
                       "\\~s\\~ a\\&b \\$5")
    assert f"# \\# Title {escaped}: kinematic model\n" in md
    assert f"\n\\- Summary {escaped} Reference: 1\\. Ref {escaped}.\n" in md
    assert f"| $r$ | r | $0.1$ | m | radius {escaped} |" in md
    text = outside_math(md)
    assert "<b>" not in text and "|pipe|" not in text.replace("\\|", "")
    # the same fields in the LaTeX document, through escape_text
    ((_, tex),) = latex.render(model)
    assert f"radius {escape_text(odd)} \\\\" in tex
    # what the loader refuses (backslash, backtick) is escaped too
    robot = dataclasses.replace(model.robot, title="a\\b `c`")
    ((_, special),) = markdown.render(dataclasses.replace(model, robot=robot))
    assert "# a\\\\b \\`c\\`: kinematic model" in special


def test_shared_prose_is_latex_as_written():
    """Captions, rules and classes are plain text with $math$: as LaTeX source they need no
    escaping (so one string serves both documents)."""
    for name in PRESETS:
        model = model_of(name)
        fields = content(model, escape_text, str)
        sentences = [eq["caption"] for eq in fields["equations"]]
        sentences += [fields["rule"], fields["structure"]] + [w["type"] for w in
                                                             fields["wheels"]]
        for sentence in sentences:
            for text in sentence.split("$")[::2]:
                assert escape_text(text) == text, (name, text)


def test_markdown_is_byte_identical_twice_and_across_hash_seeds():
    script = ("import sys\nfrom symkin import derive, load_robot\n"
              "from symkin.targets import markdown\n"
              "sys.stdout.write(markdown.render(derive(load_robot('swerve4')))[0][1])\n")
    first = markdown.render(derive(load_robot("swerve4")))[0][1]
    assert first == markdown.render(derive(load_robot("swerve4")))[0][1]
    env = {**os.environ, "PYTHONHASHSEED": "777", "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, cwd=ROOT, timeout=300, check=True).stdout
    assert out == first


def test_emit_markdown_writes_the_robot_folder(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["derive", "omni3", "--emit", "markdown", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out.splitlines() == [str(out / "omni3" / "omni3.md")]
    assert "rendering markdown" in captured.err
    assert [p.name for p in (out / "omni3").iterdir()] == ["omni3.md"]
    model = model_of("omni3")
    assert (out / "omni3" / "omni3.md").read_text() == markdown.render(model)[0][1]
    assert (out / "omni3" / "omni3.md").read_text() == \
        (ROOT / "generated" / "omni3" / "omni3.md").read_text()
