"""A marker's conventions and symbol maps: transcriptions of published sources checked as
their authors wrote them (their wheel speeds, wheel order, twist order, rotation and names),
and options refused in one line."""

from pathlib import Path

import pytest

from symkin.derivation import derive
from symkin.description import load_robot
from symkin.verify.doc_check import verify_document

# Lynch & Park, Modern Robotics (2017), eq. (13.10): a mecanum base, wheels 1-4 front-left,
# front-right, rear-right, rear-left; u the wheels' driving speeds (rad/s); V_b = (omega_bz,
# v_bx, v_by); l and w the half-length and half-width
MODERN_ROBOTICS = r"""# Mecanum kinematics (Modern Robotics, eq. 13.10)

<!-- symkin: mecanum J delta=0 speeds=rad/s twist=omega,vx,vy
     order=front_left,front_right,rear_right,rear_left \ell=L w=W H=J -->
$$H(0) = \frac{1}{r}\begin{bmatrix} -\ell - w & 1 & -1 \\ \ell + w & 1 & 1 \\
\ell + w & 1 & -1 \\ -\ell - w & 1 & 1 \end{bmatrix}$$

<!-- symkin: mecanum ik delta=0 speeds=rad/s twist=omega,vx,vy
     order=front_left,front_right,rear_right,rear_left \ell=L w=W H=J
     \mathcal{V}_b=twist \omega_{bz}=omega v_{bx}=vx v_{by}=vy -->
$$
u = H(0)\,\mathcal{V}_b = \frac{1}{r}\begin{bmatrix}
-\ell - w & 1 & -1 \\
\ell + w & 1 & 1 \\
\ell + w & 1 & -1 \\
-\ell - w & 1 & 1
\end{bmatrix}
\begin{bmatrix} \omega_{bz} \\ v_{bx} \\ v_{by} \end{bmatrix}
$$
"""

# Siegwart, Nourbakhsh & Scaramuzza, Introduction to Autonomous Mobile Robots (2011),
# eq. (3.9)-(3.11): a differential drive, wheel 1 the right one, l from the centre to each
# wheel, R(theta) world to robot, wheel speeds phi-dot in rad/s
SIEGWART = (r"""\documentclass{article}
\begin{document}
%% symkin: diffdrive fk_global delta=0 rotation=world_to_body speeds=rad/s order=right,left """
            r"""\dot\xi_I=pose_dot \dot\varphi=u l=L/2
\begin{equation}
\dot{\xi}_I = R(\theta)^{-1}
\begin{bmatrix}
\frac{r\dot\varphi_1}{2} + \frac{r\dot\varphi_2}{2} \\
0 \\
\frac{r\dot\varphi_1}{2l} - \frac{r\dot\varphi_2}{2l}
\end{bmatrix}
\end{equation}
\end{document}
""")


def check(tmp_path: Path, text: str, name: str):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    results, _ = verify_document(path, load_robot, derive)
    return results


@pytest.mark.parametrize("text, name", [(MODERN_ROBOTICS, "mr.md"), (SIEGWART, "amr.tex")])
def test_published_forms_pass_in_their_own_conventions(tmp_path, text, name):
    results = check(tmp_path, text, name)
    assert [(r.status, r.detail) for r in results] == ([
        ("ok", "symbolic"), ("ok", "4 entries, numeric at 5 points")]
        if name == "mr.md" else [("ok", "3 entries, numeric at 5 points")])


@pytest.mark.parametrize("drop, says", [
    ("speeds=rad/s ", "add speeds=rad/s to the marker and it holds: the document's wheel "
     "speeds are in rad/s (angular: the rim speed over the radius)"),
    ("rotation=world_to_body ", "add rotation=world_to_body to the marker and it holds: its "
     "R(theta) maps world to body (the transpose of symkin's)"),
    ("order=right,left ", "add order=right,left to the marker and it holds: its wheels are "
     "in the order right, left"),
    ("rotation=world_to_body speeds=rad/s ", "add speeds=rad/s rotation=world_to_body to the "
     "marker and it holds"),
])
def test_a_convention_left_out_is_named_in_the_hint(tmp_path, drop, says):
    text = SIEGWART.replace(drop, "")
    assert text != SIEGWART
    (result,) = check(tmp_path, text, "amr.tex")
    assert result.status == "mismatch" and result.line == 5, result
    assert says in result.detail, result.detail


def test_modern_robotics_without_its_conventions_gets_them_named(tmp_path):
    """H(0) needs all three; u = H(0) V_b = ... is the same in any twist order."""
    text = MODERN_ROBOTICS.replace("speeds=rad/s twist=omega,vx,vy\n     order=front_left,"
                                   "front_right,rear_right,rear_left ", "")
    assert text.count("order=") == 0
    matrix, product = check(tmp_path, text, "mr.md")
    assert (matrix.status, product.status) == ("mismatch", "mismatch")
    assert ("add speeds=rad/s twist=omega,vx,vy order=front_left,front_right,rear_right,"
            "rear_left to the marker and it holds") in matrix.detail, matrix.detail
    assert ("add speeds=rad/s order=front_left,front_right,rear_right,rear_left to the "
            "marker and it holds") in product.detail, product.detail


def test_an_error_in_a_source_is_still_found_on_its_line(tmp_path):
    at = MODERN_ROBOTICS.index("<!-- symkin: mecanum ik")
    text = MODERN_ROBOTICS[:at] + MODERN_ROBOTICS[at:].replace(r"\ell + w & 1 & -1 \\",
                                                               r"\ell + w & 1 & 1 \\")
    results = check(tmp_path, text, "mr.md")
    assert [(r.line, r.status) for r in results] == [(5, "ok"), (15, "mismatch")]  # row 3's line
    assert results[1].detail.startswith("row 3: ")


@pytest.mark.parametrize("option, says", [
    ("L=-1", "option 'L=-1': L "),
    ("order=left,left", "option 'order=left,left': name each of the 2 driven wheels once"),
    ("order=left,middle", "no driven wheel 'middle' (the driven wheels: left, right)"),
    ("speeds=rpm", "option 'speeds=rpm': rad/s (angular speeds) or m/s (rim speeds)"),
    ("twist=vx,vy", "option 'twist=vx,vy': an order of vx, vy, omega"),
    ("rotation=left", "world_to_body (R(theta) maps world to body"),
    ("speeds=rad/s speeds=m/s", "speeds is given twice"),
])
def test_bad_options_are_refused_in_one_line(tmp_path, option, says):
    text = f"% symkin: diffdrive J {option}\n\\[ J = 1 \\]\n"
    (result,) = check(tmp_path, text, "a.tex")
    assert result.status == "unreadable" and says in result.detail, result.detail
    assert "\n" not in result.detail
