"""The equations of one math block as people lay them out: environments unwrapped, rows,
alignment columns, several equations on a line, continued rows; each at its offset."""

import pytest

from symkin.verify.doc_rows import body_equations


def texts(body):
    return [text for _, text in body_equations(body)]


@pytest.mark.parametrize("body, expected", [
    # aligned, split, gathered, alignedat: rows at \\ (\\[2pt] too), & removed
    ("\\begin{aligned}\n v_1 &= a + b \\\\\n v_2 &= c \\\\[2pt]\n\\end{aligned}",
     ["v_1 = a + b", "v_2 = c"]),
    ("\\begin{split} v &= a \\\\ &= b \\end{split}", ["v = a = b"]),
    ("\\begin{gathered} x = 1 \\\\ y = 2 \\end{gathered}", ["x = 1", "y = 2"]),
    ("\\begin{alignedat}{2} x &= 1 & y &= 2 \\end{alignedat}", ["x = 1", "y = 2"]),
    # rows without an environment; a right side broken over rows continues its equation
    ("x = 1 \\\\ y = 2", ["x = 1", "y = 2"]),
    ("v &= a \\\\ &\\quad - b \\\\ w &= c", ["v = a - b", "w = c"]),
    # eqnarray's three columns
    ("a & = & b \\\\ c & = & d", ["a = b", "c = d"]),
    # several on one line
    ("a = b, \\quad c = d", ["a = b", "c = d"]),
    ("a = b \\qquad c = d", ["a = b", "c = d"]),
    ("a = b,\\; c = d", ["a = b", "c = d"]),
    ("a = b \\text{ and } c = d", ["a = b", "c = d"]),
    # spacing that joins nothing stays
    ("v = \\frac{1}{r}(a,\\; b) \\quad (\\text{m/s})", ["v = \\frac{1}{r}(a,\\; b) (\\text{m/s})"]),
    # a system in braces, or cases
    ("\\left\\{ \\begin{aligned} x &= 1 \\\\ y &= 2 \\end{aligned} \\right.", ["x = 1", "y = 2"]),
    ("\\begin{cases} \\dot x = v \\\\ \\dot y = w \\end{cases}", ["\\dot x = v", "\\dot y = w"]),
    # matrices keep their rows and columns
    ("J = \\begin{bmatrix} 1 & 2 \\\\ 3 & 4 \\end{bmatrix},\\; K = 2",
     ["J = \\begin{bmatrix} 1 & 2 \\\\ 3 & 4 \\end{bmatrix}", "K = 2"]),
    # numbering
    ("x = 1 \\label{eq:x} \\nonumber \\\\ y = 2 \\tag{3}", ["x = 1", "y = 2"]),
])
def test_layouts(body, expected):
    assert texts(body) == expected


def test_each_equation_keeps_its_offset():
    body = "\\begin{aligned}\n  v_1 &= a \\\\\n  v_2 &= b, \\quad v_3 = c\n\\end{aligned}"
    found = body_equations(body)
    assert [body.count("\n", 0, offset) for offset, _ in found] == [1, 2, 2]
    assert [body[offset:offset + 3] for offset, _ in found] == ["v_1", "v_2", "v_3"]
