"""beta is said one way: the angle from the line (body origin to wheel centre) to the wheel's
axle, as the rolling row [sin(alpha + beta), -cos(alpha + beta), -l cos beta] measures it.

The conventions page defines it once; every page, template, docstring, comment, message and
generated file calls it the axle angle, never the "wheel-plane angle" (90 degrees off). The
one allowed mention is the conventions page's note that the paper and Siegwart et al. use that
name for the same value. The conventions figure draws beta from that line to the axle.
"""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import pytest

from tests.conftest import ROOT, require_module

CONVENTIONS = ROOT / "docs" / "guide" / "conventions.md"
DEFINITION = (r"$\beta$ is the angle from the line (body origin → wheel centre) to the wheel's "
              r"axle, counter-clockwise, in rad.")
WHEEL_PLANE = r"the wheel plane (its rolling direction) is at $\psi - \pi/2$"
# the one allowed "wheel-plane angle": the conventions page's note on the sources' wording
NOTE = (r'The paper and Siegwart et al. call $\beta$ "the wheel-plane angle", but their '
        r"formulas measure the axle, as these do: their values carry over unchanged.")

_S = r"""[\s"'#*/_-]+"""  # between two words: spaces, line breaks, comment and string marks
FORBIDDEN = {name: re.compile(pattern.replace(" ", _S), re.I) for name, pattern in {
    "plane angle": r"plane angle",  # "wheel-plane angle", "plane angle psi", plane_angle
    "wheel plane at": r"(wheel|wheel's|its) plane (is )?at\b",  # "Wheel plane at $\beta$"
    "plane at beta": r"\bplane (is )?at (\$|\\|\{|beta|β|psi|ψ|alpha|α)",
    "angle of the wheel plane": r"angle of the wheel plane",
}.items()}


def _scanned() -> list[Path]:
    """README.md, the hand-written pages (not the build's preset pages and figures, which the
    templates and docs/_ext write), the docs' extensions, the templates, the package and
    generated/."""
    docs = ROOT / "docs"
    built = (docs / "presets", docs / "_generated", docs / "_build")
    files = [ROOT / "README.md",
             *(p for p in docs.rglob("*.md") if not any(p.is_relative_to(b) for b in built)),
             *(docs / "_ext").glob("*.py"),
             *(ROOT / "symkin").rglob("*.py"),
             *(p for folder in ("templates", "generated") for p in (ROOT / folder).rglob("*"))]
    return sorted(p for p in files if p.is_file() and "__pycache__" not in p.parts)


def _flat(text: str) -> str:
    return " ".join(text.split())


def _span(text: str, sentence: str) -> re.Match | None:
    """Where ``sentence`` is in ``text``, its line breaks aside."""
    return re.search(r"\s+".join(map(re.escape, sentence.split())), text)


def test_the_conventions_page_defines_beta_as_the_axle_angle():
    text = _flat(CONVENTIONS.read_text(encoding="utf-8"))
    assert DEFINITION in text, DEFINITION
    assert WHEEL_PLANE in text, WHEEL_PLANE
    assert NOTE in text, NOTE


def test_beta_is_defined_on_the_conventions_page_only():
    others = [p for p in _scanned() if p.suffix == ".md" and p != CONVENTIONS
              and not p.is_relative_to(ROOT / "generated")]
    assert others
    twice = [p.relative_to(ROOT).as_posix() for p in others
             if "is the angle from the line (body origin" in _flat(p.read_text("utf-8"))]
    assert not twice, twice


@pytest.mark.parametrize("name", FORBIDDEN)
def test_nothing_calls_beta_or_psi_a_plane_angle(name):
    pattern = FORBIDDEN[name]
    found = []
    for path in _scanned():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        allowed = _span(text, NOTE) if path == CONVENTIONS else None
        for m in pattern.finditer(text):
            if allowed and allowed.start() <= m.start() < allowed.end():
                continue
            line = text.count("\n", 0, m.start()) + 1
            found.append(f"{path.relative_to(ROOT).as_posix()}:{line}: {m.group(0)!r}")
    assert not found, "\n".join(found)


def test_the_patterns_catch_the_old_wording():
    old = ["Wheel plane at $\\beta$ from the line to the wheel",
           'beta is the wheel-plane angle relative to the line',
           "psi: float  # plane angle with misalignment",
           '"drives the robot backward (plane at {_deg(g.psi)})"',
           "(beta is then the absolute angle of the wheel plane)",
           "the wheel plane is at\n$\\beta + \\beta_s + \\delta$",
           " * wheel plane at beta + angle + delta, the misalignment",
           "from symkin.wheels import plane_angle",
           "at its contact point and plane\n    angle;"]
    missed = [text for text in old if not any(p.search(text) for p in FORBIDDEN.values())]
    assert not missed, missed


def test_the_figure_draws_beta_from_the_line_to_the_axle(monkeypatch):
    """In wheel.svg the arc labelled beta starts on the line from the body origin through the
    wheel centre and ends on the axle; the wheel rolls (u > 0) at the axle's angle - pi/2."""
    require_module("matplotlib")
    spec = importlib.util.spec_from_file_location(
        "conventions_figures", ROOT / "docs" / "_ext" / "conventions_figures.py")
    figures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figures)
    arcs, arrows = {}, {}
    angle, arrow = figures._angle, figures._arrow

    def spy_angle(ax, centre, radius, start, end, label, **kwargs):
        arcs[label] = (centre, start, end)
        return angle(ax, centre, radius, start, end, label, **kwargs)

    def spy_arrow(ax, start, end, color, *args, label=None, **kwargs):
        if label:
            arrows[label] = (start, end)
        return arrow(ax, start, end, color, *args, label=label, **kwargs)

    monkeypatch.setattr(figures, "_angle", spy_angle)
    monkeypatch.setattr(figures, "_arrow", spy_arrow)
    assert figures.wheel().lstrip().startswith(b"<?xml")

    def direction(start, end) -> float:
        return math.atan2(end[1] - start[1], end[0] - start[0])

    def same(a: float, b: float) -> bool:
        return abs(math.remainder(a - b, 2 * math.pi)) < 1e-9

    centre, start, end = arcs[r"$\beta$"]
    axle_from, axle_to = arrows["axle"]
    roll_from, roll_to = arrows[r"$u > 0$"]
    assert centre == axle_from == roll_from
    assert same(start, direction((0.0, 0.0), centre)), "beta starts off the line to the wheel"
    assert same(end, direction(axle_from, axle_to)), "beta ends off the axle"
    assert same(direction(roll_from, roll_to), end - math.pi / 2)
