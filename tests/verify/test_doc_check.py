r"""``symkin verify-doc`` on documents typed by hand: the paper's closed forms (eqs. 42, 60, 78
and 93, in the paper's notation) pass; one flipped sign, one swapped index or one exchanged
wheel row fails and the report names that entry; equivalent forms pass; what cannot be read
is said in one line, and nothing a document says runs away."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from symkin import derive, load_robot
from symkin.cli import main
from symkin.verify.doc_check import format_report, verify_document
from tests.hypothesis_profiles import examples

# The paper's equations as its authors typed them: eq. (42) the differential drive's global
# forward kinematics, (60) the bicycle model's forward kinematics with the steering angle
# delta, (78) the three-wheel omni robot's inverse Jacobian, (93) the mecanum robot's
# pseudo-inverse with k = L + W and its inverse kinematics.
PAPER_TEX = r"""\documentclass{article}
\usepackage{amsmath}
\begin{document}
Differential drive, eq.~(42):
% symkin: diffdrive fk_global delta=0
\begin{align}
  \dot{x} &= \frac{v_L + v_R}{2} \cos\theta, \\
  \dot{y} &= \frac{v_L + v_R}{2} \sin\theta, \\
  \dot{\theta} &= \frac{v_R - v_L}{L}.
\end{align}
Ackermann (bicycle model), eq.~(60), $\delta$ the steering angle:
% symkin: ackermann fk delta=0 \delta=steer
\begin{equation}
  \begin{bmatrix} \dot{x}_m \\ \dot{y}_m \\ \omega \end{bmatrix} =
  \begin{bmatrix} \frac{v_L + v_R}{2} \\ 0 \\ \frac{(v_L + v_R)\tan\delta}{2W} \end{bmatrix}
\end{equation}
Three omniwheels, eq.~(78):
% symkin: omni3 jsharp delta=0
\[
  J^{-1} = \frac{1}{3}
  \begin{bmatrix}
    0 & -\sqrt{3} & \sqrt{3} \\
    2 & -1 & -1 \\
    \frac{1}{L} & \frac{1}{L} & \frac{1}{L}
  \end{bmatrix}
\]
Mecanum, eq.~(93), with
% symkin: mecanum define
$k = L + W$:
% symkin: mecanum jsharp delta=0
\begin{equation}
  J^{\#} = J^{+} = \frac{1}{4}
  \begin{bmatrix}
    1 & 1 & 1 & 1 \\
    -1 & 1 & 1 & -1 \\
    -\frac{1}{k} & \frac{1}{k} & -\frac{1}{k} & \frac{1}{k}
  \end{bmatrix}
\end{equation}
and its inverse kinematics
% symkin: mecanum ik delta=0
\begin{align}
  v_1 &= \dot{x}_m - \dot{y}_m - k\omega \\
  v_2 &= \dot{x}_m + \dot{y}_m + k\omega \\
  v_3 &= \dot{x}_m + \dot{y}_m - k\omega \\
  v_4 &= \dot{x}_m - \dot{y}_m + k\omega
\end{align}
\end{document}
"""

# the same equations in a README (GitHub-flavoured Markdown)
PAPER_MD = r"""# Our robots

The differential drive (eq. 42):

<!-- symkin: diffdrive fk_global delta=0 -->
```math
\begin{bmatrix} \dot x \\ \dot y \\ \dot\theta \end{bmatrix} =
\begin{bmatrix} \frac{v_L + v_R}{2} \cos\theta \\ \frac{v_L + v_R}{2} \sin\theta \\
\frac{v_R - v_L}{L} \end{bmatrix}
```

The omni robot (eq. 78), `$not math in code$`:

<!-- symkin: omni3 jsharp delta=0 -->
$$
J^{-1} = \frac{1}{3}\begin{bmatrix} 0 & -\sqrt{3} & \sqrt{3} \\ 2 & -1 & -1 \\
\frac{1}{L} & \frac{1}{L} & \frac{1}{L} \end{bmatrix}
$$

The mecanum robot (eq. 93), with <!-- symkin: mecanum define --> $k = L + W$,

<!-- symkin: mecanum jsharp delta=0 -->
$$ J^{\#} = \frac{1}{4}\begin{bmatrix} 1 & 1 & 1 & 1 \\ -1 & 1 & 1 & -1 \\
-\frac{1}{k} & \frac{1}{k} & -\frac{1}{k} & \frac{1}{k} \end{bmatrix} $$

and wheel 1 turns at <!-- symkin: mecanum ik delta=0 --> $v_1 = v_x - v_y - (L+W)\omega$.
"""


def verify(tmp_path: Path, text: str, name: str = "doc.tex"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    results, unmarked = verify_document(path, load_robot, derive)
    return results, unmarked


def statuses(results):
    return [(r.line, r.marker.kind if r.marker else None, r.status) for r in results]


def test_the_papers_closed_forms_pass_in_latex(tmp_path):
    results, _ = verify(tmp_path, PAPER_TEX)
    lines = PAPER_TEX.splitlines()
    checked = [r for r in results if r.marker.kind != "define"]
    assert [r.status for r in results] == ["ok"] * len(results), statuses(results)
    # every row of an align is its own equation, at its own line
    assert [lines[r.line - 1].strip()[:8] for r in checked] == [
        r"\dot{x} ", r"\dot{y} ", r"\dot{\th", r"\begin{b", r"J^{-1} =", r"J^{\#} =",
        "v_1 &= \\", "v_2 &= \\", "v_3 &= \\", "v_4 &= \\"]
    report, passed = format_report(tmp_path / "doc.tex", results, [], False, None)
    assert passed and report.endswith("10 equations checked: 10 ok, 0 mismatched, 0 unreadable")


def test_the_papers_closed_forms_pass_in_markdown(tmp_path):
    results, unmarked = verify(tmp_path, PAPER_MD, "README.md")
    assert [r.status for r in results] == ["ok"] * 5, statuses(results)
    assert [r.line for r in results] == [7, 16, 20, 23, 26]
    assert unmarked == []  # the code span is not math


@pytest.mark.parametrize("mutation, line, named", [
    # one sign flipped: J#[3,3] of eq. (93)
    ((r"-\frac{1}{k} & \frac{1}{k} & -\frac{1}{k} & \frac{1}{k}",
      r"-\frac{1}{k} & \frac{1}{k} & \frac{1}{k} & \frac{1}{k}"), 36, "row 3, column 3"),
    # one index swapped: v_4 written v_3 ...
    ((r"v_4 &= \dot{x}_m - \dot{y}_m + k\omega", r"v_3 &= \dot{x}_m - \dot{y}_m + k\omega"),
     45, "v_3 = "),
    # ... and L for W in eq. (60)
    ((r"\tan\delta}{2W}", r"\tan\delta}{2L}"), 15, "row 3: \\omega"),
    # one wheel's row exchanged: eq. (78), wheel 1's column with wheel 2's
    ((r"0 & -\sqrt{3} & \sqrt{3} \\", r"-\sqrt{3} & 0 & \sqrt{3} \\"), 22, "row 1, column 1"),
    # eq. (42): the rotation's sign
    ((r"\frac{v_R - v_L}{L}", r"\frac{v_L - v_R}{L}"), 9, r"\dot{\theta} = "),
])
def test_one_wrong_entry_fails_and_is_named(tmp_path, mutation, line, named):
    """Reported on the line of the wrong entry (a matrix's row) or of the equation."""
    old, new = mutation
    assert PAPER_TEX.count(old) == 1
    results, _ = verify(tmp_path, PAPER_TEX.replace(old, new))
    bad = [r for r in results if r.status != "ok"]
    assert [(r.line, r.status) for r in bad] == [(line, "mismatch")], statuses(results)
    assert named in bad[0].detail
    # both values, at the sample point
    values = re.findall(r"= (-?[0-9.]+(?:e-?[0-9]+)?)", bad[0].detail)
    assert len(values) >= 3 and " at " in bad[0].detail


def test_the_cli_reports_line_numbers_and_exits_non_zero_on_a_mismatch(tmp_path, capsys):
    path = tmp_path / "paper.tex"
    path.write_text(PAPER_TEX.replace(r"v_2 &= \dot{x}_m + \dot{y}_m + k\omega",
                                      r"v_2 &= \dot{x}_m + \dot{y}_m - k\omega"))
    assert main(["verify-doc", str(path), "-q"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == f"{path}: 10 equations checked: 9 ok, 1 mismatched, 0 unreadable"
    mismatch = [line for line in out if "MISMATCH" in line]
    assert len(mismatch) == 1 and mismatch[0].startswith(f"{path}:43: MISMATCH [mecanum ik "
                                                         "delta=0] v_2 = ")
    path.write_text(PAPER_TEX)
    assert main(["verify-doc", str(path), "-q"]) == 0


def test_several_documents_get_a_report_each_and_fail_if_one_fails(tmp_path, capsys):
    good, bad = tmp_path / "good.tex", tmp_path / "bad.tex"
    good.write_text(PAPER_TEX)
    bad.write_text(PAPER_TEX.replace(r"v_2 &= \dot{x}_m + \dot{y}_m + k\omega",
                                     r"v_2 &= \dot{x}_m + \dot{y}_m - k\omega"))
    assert main(["verify-doc", str(good), str(bad), "-q"]) == 1
    summaries = [line for line in capsys.readouterr().out.splitlines()
                 if " equations checked: " in line]
    assert summaries == [f"{good}: 10 equations checked: 10 ok, 0 mismatched, 0 unreadable",
                         f"{bad}: 10 equations checked: 9 ok, 1 mismatched, 0 unreadable"]
    assert main(["verify-doc", str(good), str(good), "-q"]) == 0
    assert capsys.readouterr().out.count(" equations checked: 10 ok") == 2
    # a missing or unknown document among them: refused before any report
    for other in (tmp_path / "missing.tex", tmp_path / "notes.txt"):
        assert main(["verify-doc", str(good), str(other), "-q"]) == 2
        assert " equations checked: " not in capsys.readouterr().out


EQUIVALENT = r"""
% symkin: diffdrive fk_global delta=0
\[ \dot{x} = \frac{v_L + v_R}{2} \left(2\cos^{2}\left(\frac{\theta}{2}\right) - 1\right) \]
% symkin: diffdrive fk_global delta=0
\[ \dot{\theta} = \frac{v_R}{L} - \frac{v_L}{L} \]
% symkin: mecanum J delta=0
\[ J = \begin{bmatrix} 1 & -1 & -L - W \\ 1 & 1 & L + W \\ 1 & 1 & -(W + L) \\
   1 & -1 & W + L \end{bmatrix} \]
% symkin: mecanum fk_global delta=0
\[ \dot q = R(\theta) J^{\#} u \]
% symkin: mecanum jsharp delta=0
\[ J^{\#} = (J^\top J)^{-1} J^\top \]
% symkin: diffdrive J
\[ J(\delta) = \begin{bmatrix} \cos\delta_L & \sin\delta_L & -\frac{L}{2}\cos\delta_L \\
   \cos\delta_R & \sin\delta_R & \frac{L}{2}\cos\delta_R \end{bmatrix} \]
% symkin: diffdrive fk_global delta=0 L=0.4
\[ \dot{\theta} = 2.5 (v_R - v_L) \]
"""


def test_equivalent_forms_named_results_and_substitutions_pass(tmp_path):
    """A trigonometric identity, an expanded and a reordered form, R(theta) J# u, the
    pseudo-inverse formula, the misaligned rows of the framework, and L = 0.4 substituted."""
    results, _ = verify(tmp_path, EQUIVALENT)
    assert [r.status for r in results] == ["ok"] * 7, [(r.line, r.detail) for r in results]
    assert results[2].detail == "symbolic"  # J: exact, expanded difference 0
    assert results[0].detail == "1 entry, numeric at 5 points"


def test_a_nominal_form_without_delta_0_fails_with_the_hint(tmp_path):
    results, _ = verify(tmp_path, EQUIVALENT.replace("% symkin: mecanum J delta=0",
                                                     "% symkin: mecanum J"))
    (bad,) = [r for r in results if r.status != "ok"]
    assert bad.status == "mismatch" and "add delta=0 to the marker" in bad.detail


@pytest.mark.parametrize("equation, says", [
    (r"\dot{x} = z \cos\theta", "unknown symbol z"),
    (r"\dot{x} = \int v_L \, dt", "cannot"),
    (r"\dot{x} = 10^{10^{10}}", "beyond"),
    (r"\dot{x} = 1" + "0" * 50, "more than 40 digits"),
    (r"\dot{x} = " + "{" * 80 + "1" + "}" * 80, "nested deeper"),
    (r"\dot{x} = \frac{1}{" + "v_L + " * 4000 + "v_R}", "longer than"),
    (r"\dot{x} \cos\theta", "not an equation"),
    (r"\begin{bmatrix} \dot{x} \\ \dot{y} \end{bmatrix} = \begin{bmatrix} 1 \\ 2 \\ 3 "
     r"\end{bmatrix}", "is 2x1 but"),
])
def test_what_cannot_be_read_is_said_in_one_line(tmp_path, equation, says):
    results, _ = verify(tmp_path, f"% symkin: diffdrive fk_global delta=0\n\\[ {equation} \\]\n")
    (result,) = results
    assert result.status == "unreadable" and says in result.detail, result.detail
    assert "\n" not in result.detail


def test_options_and_kinds_are_checked(tmp_path):
    results, _ = verify(tmp_path, "% symkin: diffdrive inverse\n\\[ J = 1 \\]\n"
                        "% symkin: diffdrive J L=\n\\[ J = 1 \\]\n"
                        "% symkin: diffdrive J L=open('x')\n\\[ J = 1 \\]\n")
    assert [r.status for r in results] == ["unreadable"] * 3
    assert "unknown kind 'inverse'" in results[0].detail
    assert "write NAME=VALUE" in results[1].detail
    assert "option \"L=open('x')\"" in results[2].detail


def test_an_unmarked_document_gets_a_hint(tmp_path, capsys):
    path = tmp_path / "notes.md"
    path.write_text("# Notes\n\n$$\nJ^{\\#} = \\frac{1}{4} M\n$$\n\nand $$v_1 = v_x$$\n")
    assert main(["verify-doc", str(path), "--robot", "mecanum", "-q"]) == 1
    out = capsys.readouterr().out
    assert "no equation is marked for checking (2 display equations found)" in out
    assert ("line 4 (J^{\\#} = \\frac{1}{4} M): mark it with '<!-- symkin: mecanum jsharp -->' "
            "on a line before it") in out
    assert "line 7 (v_1 = v_x): mark it with '<!-- symkin: mecanum ik -->'" in out


def test_bad_documents_are_refused_in_one_line(tmp_path, capsys):
    cases = {
        "a.txt": ("x", "not a Markdown (.md) or LaTeX (.tex) document"),
        "b.md": ("<!-- symkin: mecanum -->\n$$J = 1$$\n", "b.md:1: a symkin marker names a "
                 "robot and what the equation is"),
        "c.md": ("text\n<!-- symkin: mecanum J -->\n", "c.md:2: a symkin marker with no "
                 "equation after it"),
        "d.md": ("<!-- symkin: rover J -->\n$$J = 1$$\n", "a marker names the robot 'rover', "
                 "which is no preset"),
        "e.md": ("<!-- symkin: omni3 J -->\n$$J = 1$$\n", "a marker names the robot 'omni3' "
                 "but --robot is 'mecanum'"),
    }
    for name, (text, says) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        extra = ["--robot", "mecanum"] if name == "e.md" else []
        assert main(["verify-doc", str(path), "-q", *extra]) == 2, name
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and says in err, (name, err)
    assert main(["verify-doc", str(tmp_path / "missing.md"), "-q"]) == 2
    assert "no such document" in capsys.readouterr().err


def test_a_robot_beside_the_document_is_found(tmp_path, capsys):
    """A marker names a description next to the document (rover.toml)."""
    toml = (Path(__file__).parents[2] / "symkin/description/presets/diffdrive.toml").read_text()
    (tmp_path / "rover.toml").write_text(toml.replace('name = "diffdrive"', 'name = "rover"'))
    doc = tmp_path / "rover.md"
    doc.write_text("<!-- symkin: rover ik delta=0 -->\n"
                   "$$v_L = \\dot{x}_m - \\frac{L}{2}\\omega$$\n")
    assert main(["verify-doc", str(doc), "-q"]) == 0
    assert "1 equation checked: 1 ok" in capsys.readouterr().out


_TOKENS = [r"\dot{x}", r"\dot{\theta}", "v_L", "v_R", "L", "r", r"\theta", r"\delta_L", "2",
           "0.5", "+", "-", "=", "(", ")", "{", "}", "^", "_", r"\frac", r"\sqrt", r"\cos",
           r"\sin", r"\tan", r"\operatorname{atan}_2", ",", "&", r"\\", r"\begin{bmatrix}",
           r"\end{bmatrix}", "J", r"J^{\#}", "u", r"\dot q", r"R(\theta)", r"\left(",
           r"\right)", "^{-1}", r"^\top", "H", "k", " ", r"\int", "10^{99}", "/", r"\cdot"]


@settings(max_examples=examples("equations"), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_TOKENS), min_size=1, max_size=30),
       st.sampled_from(["fk_global delta=0", "J", "define", "ik delta=0 k=L"]))
def test_any_equation_is_checked_or_refused_never_a_crash(tokens, kind):
    """Whatever a document writes between the delimiters, verify-doc says ok, mismatch or
    unreadable (a one-line reason): no exception, no hang."""
    path = Path(tempfile.mkdtemp()) / "fuzz.tex"
    text = f"% symkin: diffdrive {kind}\n\\[ {''.join(tokens)} \\]\n"
    path.write_text(text, encoding="utf-8")
    results, _ = verify_document(path, load_robot, _derived)
    assert results  # rows, columns and joins may make several equations of the block
    for result in results:
        event(result.status)
        assert result.status in ("ok", "mismatch", "unreadable")
        assert "\n" not in result.detail


_MODELS: dict = {}


def _derived(robot):
    if robot.name not in _MODELS:
        _MODELS[robot.name] = derive(robot)
    return _MODELS[robot.name]


def test_the_other_ways_people_write_matrices(tmp_path):
    r"""SymPy's own printing (\left[\begin{matrix} ... \right]), pmatrix, bold quantities and
    \cdot between factors."""
    import sympy as sp

    model = derive(load_robot("omni3"))
    nominal = model.J.xreplace({d: 0 for d in model.robot.misalignments})
    printed = sp.latex(nominal)  # what a user pastes from SymPy
    text = (f"% symkin: omni3 J delta=0\n\\[ \\mathbf{{J}} = {printed} \\]\n"
            "% symkin: omni3 ik delta=0\n\\[ \\mathbf{u} = \\mathbf{J} \\cdot \\boldsymbol{\\xi}_m"
            " \\]\n"
            "% symkin: omni3 jsharp delta=0\n\\[ J^{-1} = \\frac{1}{3} \\begin{pmatrix} 0 & "
            "-\\sqrt{3} & \\sqrt{3} \\\\ 2 & -1 & -1 \\\\ \\frac{1}{L} & \\frac{1}{L} & "
            "\\frac{1}{L} \\end{pmatrix} \\]\n")
    assert r"\left[\begin{matrix}" in text
    results, _ = verify(tmp_path, text)
    assert [(r.status, r.detail) for r in results] == [
        ("ok", "symbolic"), ("ok", "3 entries, numeric at 5 points"),
        ("ok", "9 entries, numeric at 5 points")]


def test_two_wheels_rows_exchanged_in_j_fail_at_the_first_wheel(tmp_path):
    """The mecanum J with the front-left and front-right rows exchanged (a wheel order other
    libraries use): the first differing entry is wheel 1's."""
    right = (r"J = \begin{bmatrix} 1 & -1 & -(L + W) \\ 1 & 1 & L + W \\ 1 & 1 & -(L + W) \\"
             r" 1 & -1 & L + W \end{bmatrix}")
    swapped = (r"J = \begin{bmatrix} 1 & 1 & L + W \\ 1 & -1 & -(L + W) \\ 1 & 1 & -(L + W) \\"
               r" 1 & -1 & L + W \end{bmatrix}")
    results, _ = verify(tmp_path, f"% symkin: mecanum J delta=0\n\\[ {right} \\]\n"
                        f"% symkin: mecanum J delta=0\n\\[ {swapped} \\]\n")
    assert [r.status for r in results] == ["ok", "mismatch"]
    assert results[1].detail.startswith("row 1, column 2: J[1,2] = -1.0 but 1 = 1.0 at ")


def test_a_product_of_powers_is_decided_numerically_not_expanded(tmp_path):
    """(a+b+c+d)^8 (..)^8 (..)^8 (..)^8 multiplies out to some 10^8 terms: symbolic
    expansion is not tried (it would not finish), the samples decide."""
    import sympy as sp

    from symkin.verify.doc_symbolic import SYMBOLIC_TERMS, is_small

    L, W, r = sp.symbols("L W r")
    product = sp.Mul(*[sp.Pow(L + W + r + k, 8) for k in range(1, 5)])
    assert not is_small(product) and sp.count_ops(product) < 300
    entry = "(L+W+r+1)^{8} (L+W+r+2)^{8} (L+W+r+3)^{8} (L+W+r+4)^{8}"
    results, _ = verify(tmp_path, "% symkin: mecanum J delta=0\n\\[ J = \\begin{bmatrix} "
                        f"{entry} & -1 & -(L + W) \\\\ 1 & 1 & L + W \\\\ 1 & 1 & -(L + W) "
                        "\\\\ 1 & -1 & L + W \\end{bmatrix} \\]\n")
    assert [r.status for r in results] == ["mismatch"]
    assert results[0].detail.startswith("row 1, column 1: J[1,1] = 1.0 but ")
    assert SYMBOLIC_TERMS == 2000


def test_long_equations_are_read_in_bounded_time(tmp_path):
    """A side of 300 parenthesised terms is read once, not re-parsed per parenthesis (a hang
    guard, far above the expected few seconds); one of 1,200 is beyond what SymPy's parser
    can nest, and is refused in one line, not with a traceback."""
    import time

    def document(n):
        terms = " + ".join(["(v_R)"] * n) + " - " + " - ".join(["(v_L)"] * n)
        return ("% symkin: diffdrive fk_global delta=0\n"
                f"\\[ \\dot{{\\theta}} = \\frac{{{terms}}}{{{n} L}} \\]\n")

    start = time.perf_counter()
    results, _ = verify(tmp_path, document(150))
    assert [(r.status, r.detail) for r in results] == [("ok", "1 entry, numeric at 5 points")]
    assert time.perf_counter() - start < 120
    results, _ = verify(tmp_path, document(600))
    assert [r.status for r in results] == ["unreadable"]
    assert "\n" not in results[0].detail


MECANUM_ROWS = [r"v_x - v_y - k\omega", r"v_x + v_y + k\omega", r"v_x + v_y - k\omega",
                r"v_x - v_y + k\omega"]


def _rows(wrong: int | None = None) -> list[str]:
    rows = list(MECANUM_ROWS)
    if wrong is not None:  # one sign flipped
        rows[wrong] = rows[wrong].replace(r"- k\omega", r"+ k\omega") if r"- k" in \
            rows[wrong] else rows[wrong].replace(r"+ k\omega", r"- k\omega")
    return rows


LAYOUTS = {
    # Markdown $$ aligned $$, a ```math fence of aligned, LaTeX equation + split-like rows,
    # gathered, rows without an environment, two on a line
    "dollars.md": lambda rows: "<!-- symkin: mecanum ik delta=0 k=L+W -->\n$$\n"
    "\\begin{aligned}\n" + " \\\\\n".join(f"v_{i + 1} &= {r}" for i, r in enumerate(rows))
    + "\n\\end{aligned}\n$$\n",
    "fence.md": lambda rows: "<!-- symkin: mecanum ik delta=0 k=L+W -->\n```math\n"
    "\\begin{aligned}\n" + " \\\\\n".join(f"v_{i + 1} &= {r}" for i, r in enumerate(rows))
    + "\n\\end{aligned}\n```\n",
    "equation.tex": lambda rows: "% symkin: mecanum ik delta=0 k=L+W\n\\begin{equation}\n"
    "\\begin{aligned}\n" + " \\\\\n".join(f"v_{i + 1} &= {r}" for i, r in enumerate(rows))
    + "\n\\end{aligned}\n\\end{equation}\n",
    "gathered.tex": lambda rows: "%% symkin: mecanum ik delta=0 k=L+W\n\\[\\begin{gathered}\n"
    + " \\\\\n".join(f"v_{i + 1} = {r}" for i, r in enumerate(rows))
    + "\n\\end{gathered}\\]\n",
    "rows.md": lambda rows: "<!-- symkin: mecanum ik delta=0 k=L+W -->\n$$\n"
    + " \\\\\n".join(f"v_{i + 1} = {r}" for i, r in enumerate(rows)) + "\n$$\n",
    "quad.md": lambda rows: "<!-- symkin: mecanum ik delta=0 k=L+W -->\n$$\n"
    f"v_1 = {rows[0]}, \\quad v_2 = {rows[1]},\n\\\\\nv_3 = {rows[2]} \\qquad v_4 = {rows[3]}"
    "\n$$\n",
}


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_every_row_of_a_block_is_checked_and_an_error_found_on_its_line(tmp_path, name):
    text = LAYOUTS[name](_rows())
    results, _ = verify(tmp_path, text, name)
    assert [r.status for r in results] == ["ok"] * 4, statuses(results)
    for wrong in range(4):
        text = LAYOUTS[name](_rows(wrong))
        results, _ = verify(tmp_path, text, name)
        bad = [r for r in results if r.status != "ok"]
        assert [r.status for r in bad] == ["mismatch"], statuses(results)
        line = text.splitlines()[bad[0].line - 1]
        assert f"v_{wrong + 1} " in line, (name, wrong, line)


def test_two_equations_joined_by_quad_are_two_not_one(tmp_path):
    """The left side of one is never compared with the right side of the other."""
    text = ("% symkin: diffdrive fk_global delta=0\n"
            "\\[ \\dot{x} = \\frac{v_R + v_L}{2}\\cos\\theta, \\quad "
            "\\dot{y} = \\frac{v_R + v_L}{2}\\sin\\theta, \\qquad "
            "\\dot{\\theta} = \\frac{v_R - v_L}{L} \\]\n")
    results, _ = verify(tmp_path, text)
    assert [(r.line, r.status) for r in results] == [(2, "ok")] * 3, statuses(results)


def test_marker_spellings_work_and_a_near_marker_is_warned(tmp_path, capsys):
    """'%%' (what --help shows), '%' and '%%%' all mark; a document that mixes them checks
    every row; a line that almost is a marker is warned, not skipped silently."""
    text = ("%% symkin: mecanum ik delta=0 k=L+W\n"
            f"\\[ v_1 = {MECANUM_ROWS[0]} \\]\n"
            "% symkin: mecanum ik delta=0 k=L+W\n"
            f"\\[ v_2 = {MECANUM_ROWS[1]} \\]\n"
            "%%% symkin: mecanum ik delta=0 k=L+W\n"
            f"\\[ v_3 = {MECANUM_ROWS[3]} \\]\n"   # wrong: wheel 4's row
            "% symkin mecanum ik delta=0\n"
            f"\\[ v_4 = {MECANUM_ROWS[3]} \\]\n")
    results, unmarked = verify(tmp_path, text)
    assert [(r.line, r.status) for r in results] == [
        (7, "warning"), (2, "ok"), (4, "ok"), (6, "mismatch")]
    report, passed = format_report(tmp_path / "doc.tex", results, unmarked, False, None)
    assert not passed
    assert report.splitlines()[0] == (
        f"{tmp_path / 'doc.tex'}:7: warning: not a marker (no ':' after 'symkin'): write "
        "'% symkin: ROBOT KIND [OPTIONS]'")


def test_reading_is_linear_in_the_document(tmp_path):
    """200,000 unmarked equations (3.8 MB) are scanned, and a 20 kB equation of nested
    parentheses is refused, each far within the guard (measured: 3.4 s and 0.2 s CPU; the
    guard is against the quadratic time of before, over 100 s and 31 s)."""
    import time

    many = tmp_path / "many.md"
    many.write_text("".join(f"$x_{{{i}}} = {i}$ and $$y = {i}$$\n" for i in range(100_000)),
                    encoding="utf-8")
    start = time.process_time()
    results, unmarked = verify_document(many, load_robot, derive)
    assert results == [] and len(unmarked) == 200_000
    assert unmarked[-1].line == 100_000 and unmarked[-1].text == "y = 99999"
    assert time.process_time() - start < 30
    nested = ("% symkin: diffdrive fk_global delta=0\n\\[ \\dot\\theta = "
              + "(" * 9980 + "v_R" + ")" * 9980 + " \\]\n")
    start = time.process_time()
    results, _ = verify(tmp_path, nested)
    assert [(r.status, r.detail) for r in results] == [
        ("unreadable", "braces or parentheses nested deeper than 60 levels")]
    assert time.process_time() - start < 5
