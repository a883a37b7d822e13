"""Finding equations and markers in Markdown and LaTeX, with their line numbers; reading
symbols the usual ways they are spelled."""

from pathlib import Path

import pytest
import sympy as sp

from symkin.errors import SymkinError
from symkin.verify.doc_scan import scan
from symkin.verify.latex_scalars import parse_scalar
from symkin.verify.latex_symbols import MathError, Spellings, canonical_symbol


def found(name, text):
    return [(eq.line, eq.text, eq.display, eq.marker.kind if eq.marker else None)
            for eq in scan(Path(name), text)]


def test_markdown_math_outside_code_with_markers():
    text = (
        "Intro $a = 1$ and \\$5, `$b = 2$` in code.\n"          # 1
        "<!-- symkin: mecanum J -->\n"                          # 2
        "```math\n"                                             # 3
        "J = 1\n"                                               # 4
        "```\n"                                                 # 5
        "~~~python\n"                                           # 6
        "x = '$$c = 3$$'\n"                                     # 7
        "~~~\n"                                                 # 8
        "<!-- a comment -->\n"                                  # 9
        "<!--symkin: mecanum ik delta=0-->\n"                   # 10
        "$$\n"                                                  # 11
        "v_1 = 2\n"                                             # 12
        "$$\n"                                                  # 13
    )
    assert found("a.md", text) == [(1, "a = 1", False, None), (4, "J = 1", True, "J"),
                                   (12, "v_1 = 2", True, "ik")]
    (eq,) = [e for e in scan(Path("a.md"), text) if e.marker and e.marker.kind == "ik"]
    assert eq.marker.options == ("delta=0",) and eq.marker.line == 10


def test_latex_environments_comments_and_verbatim():
    text = (
        "\\begin{document}\n"                                   # 1
        "% symkin: omni3 J\n"                                   # 2
        "\\begin{equation*} J = 1 % a comment = 5\n"            # 3
        "\\label{eq:j}\\end{equation*}\n"                       # 4
        "\\begin{verbatim}$x = 1$\\end{verbatim}\n"             # 5
        "% $y = 2$ commented out\n"                             # 6
        "costs 5\\% and \\(p = q\\)\n"                          # 7
        "% symkin: omni3 fk_global delta=0\n"                   # 8
        "\\begin{align}\n"                                      # 9
        "  \\dot{x} &= a \\nonumber \\\\\n"                     # 10
        "           &= b \\\\\n"                                # 11
        "  \\dot{y} &= \\begin{bmatrix} 1 \\\\ 2 \\end{bmatrix}\n"  # 12
        "\\end{align}\n"                                        # 13
    )
    got = found("a.tex", text)
    assert [(g[0], g[3]) for g in got] == [(3, "J"), (7, None), (10, "fk_global"),
                                           (12, "fk_global")]
    assert got[1][1] == "p = q"
    assert got[2][1].split() == ["\\dot{x}", "=", "a", "=", "b"]  # the continued row
    assert got[3][1].split() == "\\dot{y} = \\begin{bmatrix} 1 \\\\ 2 \\end{bmatrix}".split()
    assert "comment" not in got[0][1]


@pytest.mark.parametrize("name, text, says", [
    ("a.tex", "% symkin: omni3 J\n% symkin: omni3 ik\n\\[ J = 1 \\]\n",
     "a.tex:1: a symkin marker with no equation before the next marker"),
    ("a.rst", "", "not a Markdown (.md) or LaTeX (.tex) document"),
    ("a.md", "<!-- symkin: omni3 -->\n$$J$$", "a.md:1: a symkin marker names a robot"),
])
def test_marker_mistakes_are_one_line_errors(name, text, says):
    with pytest.raises(SymkinError, match=None) as info:
        scan(Path(name), text)
    assert says in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("written, canonical", [
    ("v_1", "v_{1}"), ("v_{1}", "v_{1}"), (r"\dot x_m", r"\dot{x}_{m}"),
    (r"\dot{x_m}", r"\dot{x}_{m}"), (r"\dot{x}_{m}", r"\dot{x}_{m}"),
    (r"\dot\theta", r"\dot{\theta}"), (r"\delta_1", r"\delta_{1}"),
    (r"v_{\parallel  1}", r"v_{\parallel 1}"), (r"\omega", r"\omega"),
])
def test_a_symbol_reads_the_same_however_it_is_spelled(written, canonical):
    assert canonical_symbol(written) == canonical


def test_scalars_read_as_a_reader_would():
    a, b, W, th = sp.symbols("a b W theta")
    names = Spellings({"a": a, "b": b, "W": W, r"\theta": th})
    cases = {
        r"W (a + b)": W * (a + b),  # a product, not a call
        r"(a+b)\tan\theta/(2W)": (a + b) * sp.tan(th) / (2 * W),
        r"\cos{\left(\theta \right)} \sin{\left(\theta \right)}": sp.cos(th) * sp.sin(th),
        r"\operatorname{atan}_{2}{\left(a,b \right)}": sp.atan2(a, b),
        r"\operatorname{atan2}(a, b)": sp.atan2(a, b),
        r"2 H\left(a\right) - 1": 2 * sp.Heaviside(a, 1) - 1,
        r"\frac{\sqrt{3}}{2} a": sp.sqrt(3) / 2 * a,
        r"\cos^2\theta": sp.cos(th) ** 2,
    }
    for text, expected in cases.items():
        got = parse_scalar(text, names)
        with sp.evaluate(True):
            assert sp.simplify(got.doit() - expected) == 0, text
    with pytest.raises(MathError, match="unknown symbol c"):
        parse_scalar("a c", names)


def test_markers_with_any_number_of_percent_signs_and_inside_math():
    tex = (
        "%% symkin: omni3 J\n"                                  # 1
        "\\[ J = 1 \\]\n"                                       # 2
        "%%% symkin: omni3 ik delta=0\n"                        # 3
        "\\begin{align}\n"                                      # 4
        "  v_1 &= a \\\\\n"                                     # 5
        "  % symkin: omni3 fk\n"                                # 6
        "  \\omega &= b\n"                                      # 7
        "\\end{align}\n"                                        # 8
    )
    assert [(line, kind) for line, _, _, kind in found("a.tex", tex)] == [
        (2, "J"), (5, "ik"), (7, "fk")]
    md = (
        "%% symkin: omni3 J %%\n"                               # 1 (Obsidian's comment)
        "$$J = 1$$\n"                                           # 2
        "```math\n"                                             # 3
        "% symkin: omni3 ik\n"                                  # 4
        "v_1 = a % a comment\n"                                 # 5
        "```\n"                                                 # 6
        "`% symkin: omni3 fk` in code is not a marker: $x = 1$\n"  # 7
    )
    assert found("a.md", md) == [(2, "J = 1", True, "J"), (5, "v_1 = a", True, "ik"),
                                 (7, "x = 1", False, None)]


def test_a_block_of_rows_is_an_equation_a_row_each():
    md = ("<!-- symkin: mecanum ik delta=0 -->\n"                # 1
          "$$\\begin{aligned}\n"                                # 2
          "v_1 &= v_x - v_y \\\\\n"                             # 3
          "v_2 &= v_x + v_y, \\quad v_3 = v_x\n"                # 4
          "\\end{aligned}$$\n")                                 # 5
    assert [(line, text, kind) for line, text, _, kind in found("a.md", md)] == [
        (3, "v_1 = v_x - v_y", "ik"), (4, "v_2 = v_x + v_y", "ik"), (4, "v_3 = v_x", "ik")]


@pytest.mark.parametrize("name, line, says", [
    ("a.tex", "% symkin mecanum ik", "no ':' after 'symkin'"),
    ("a.tex", "% symkim: mecanum ik", "'symkim' is not 'symkin'"),
    ("a.tex", "<!-- symkin: mecanum ik -->", "a '<!--' comment is not read here"),
    ("a.md", "// symkin: mecanum ik", "a '//' comment is not read here"),
    ("a.tex", "# symkin: mecanum ik", "a '#' comment is not read here"),
    ("a.md", "<!-- Symkin: mecanum J -->", "'Symkin' is not 'symkin'"),
])
def test_a_line_that_almost_is_a_marker_is_named(name, line, says):
    from symkin.verify.doc_scan import near_markers

    text = f"intro\n{line}\n$$J = 1$$\n"
    ((at, why),) = near_markers(Path(name), text)
    assert at == 2 and says in why and "symkin: ROBOT KIND" in why


@pytest.mark.parametrize("text", [
    "# symkin notes\n", "## Symkin: checking our robot\n", "% symkin is the tool we use\n",
    "% symkin: mecanum ik\n", "<!-- symkin: mecanum ik -->\n"])
def test_markers_and_prose_are_not_near_markers(text):
    from symkin.verify.doc_scan import near_markers

    assert near_markers(Path("a.md"), text) == []
