"""Hints on a mismatch (a factor, a sign, another wheel's row, a convention) and a wrong
definition reported at the definition, not at every equation that uses it."""

from pathlib import Path

import pytest

from symkin.derivation import derive
from symkin.description import load_robot
from symkin.verify.doc_check import verify_document


def check(tmp_path: Path, text: str, name: str = "a.tex"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    results, _ = verify_document(path, load_robot, derive)
    return results


@pytest.mark.parametrize("right, says", [
    (r"\frac{v_R - v_L}{2L}", "the left side is 2 times the right"),
    (r"\frac{v_L - v_R}{L}", "the sides differ in sign"),
    (r"\frac{v_R - v_L}{L r}", "the left side is r times the right"),
])
def test_a_factor_between_the_sides_is_named(tmp_path, right, says):
    text = f"% symkin: diffdrive fk_global delta=0\n\\[ \\dot{{\\theta}} = {right} \\]\n"
    (result,) = check(tmp_path, text)
    assert result.status == "mismatch" and result.detail.endswith(f"({says})"), result.detail


def test_another_wheels_row_is_named(tmp_path):
    text = ("% symkin: mecanum ik delta=0 k=L+W\n"
            "\\[ v_3 = v_x - v_y + k\\omega \\]\n")   # wheel 4's row
    (result,) = check(tmp_path, text)
    assert result.status == "mismatch"
    assert "(it is wheel rear_right's equation, written for wheel rear_left" in result.detail


def test_rows_of_a_matrix_in_another_wheel_order_name_the_order(tmp_path):
    text = ("% symkin: mecanum J delta=0\n\\[ J = \\begin{bmatrix} 1 & 1 & L + W \\\\ "
            "1 & -1 & -(L + W) \\\\ 1 & 1 & -(L + W) \\\\ 1 & -1 & L + W \\end{bmatrix} \\]\n")
    (result,) = check(tmp_path, text)
    assert result.status == "mismatch"
    assert ("add order=front_right,front_left,rear_left,rear_right to the marker and it "
            "holds") in result.detail, result.detail


DEFINED = ("% symkin: mecanum define\n"                         # 1
           "\\[ k = {k} \\]\n"                                  # 2
           "% symkin: mecanum ik delta=0\n"                     # 3
           "\\begin{{align}}\n"                                 # 4
           "v_1 &= v_x - v_y - k\\omega \\\\\n"                 # 5
           "v_2 &= v_x + v_y + k\\omega \\\\\n"                 # 6
           "v_3 &= v_x + v_y - k\\omega \\\\\n"                 # 7
           "v_4 &= v_x - v_y + k\\omega\n"                      # 8
           "\\end{{align}}\n")


def test_a_wrong_definition_is_reported_at_the_definition(tmp_path):
    results = check(tmp_path, DEFINED.format(k="L - W"))
    assert [(r.line, r.status) for r in results] == [
        (2, "mismatch"), (5, "ok"), (6, "ok"), (7, "ok"), (8, "ok")]
    assert results[0].detail.startswith("k = ")
    assert "but the equations at lines 5, 6, 7, 8 hold with k = " in results[0].detail
    assert "L = " in results[0].detail and "W = " in results[0].detail
    assert results[1].detail == ("holds with k as the equations need (its definition at "
                                 "line 2 mismatches)")
    assert [r.status for r in check(tmp_path, DEFINED.format(k="L + W"))] == ["ok"] * 5


def test_one_wrong_equation_is_not_blamed_on_its_definition(tmp_path):
    """The rows that hold with k show that k's definition is right."""
    text = DEFINED.format(k="L + W").replace("v_x - v_y + k\\omega\n", "v_x - v_y - k\\omega\n")
    results = check(tmp_path, text)
    assert [(r.line, r.status) for r in results] == [
        (2, "ok"), (5, "ok"), (6, "ok"), (7, "ok"), (8, "mismatch")]
