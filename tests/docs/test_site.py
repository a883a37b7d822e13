"""The documentation builds without a warning (``make docs``), and in a real browser every
formula is typeset and every link leads somewhere.

The site is built once (``sphinx-build -W``, as ``make docs``) into a temporary folder, served
on 127.0.0.1 and rendered page by page by headless Chromium (the system's; skipped without it
on a user's machine, failing in CI): every page with math; the others are checked as
written. A last test breaks a copy of a page on purpose and sees the checks catch each fault.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from symkin import list_presets
from tests.conftest import ROOT, require_module, require_tool
from tests.docs import browser


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Path:
    """The documentation built as ``make docs`` builds it (warnings are errors)."""
    for module in ("sphinx", "myst_parser", "furo"):
        require_module(module)
    out = tmp_path_factory.mktemp("docs")
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html",
         "-d", str(out / "doctrees"), str(ROOT / "docs"), str(out / "html")],
        cwd=ROOT, capture_output=True, text=True, timeout=900)
    print(f"sphinx-build: {time.perf_counter() - start:.1f} s")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-6000:]
    assert "WARNING" not in result.stderr, result.stderr[-6000:]
    return out / "html"


def _pages(site: Path) -> list[str]:
    return sorted(str(p.relative_to(site)) for p in site.rglob("*.html")
                  if "_static" not in p.parts)


@pytest.fixture(scope="session")
def rendered(site) -> dict[str, str]:
    """``{page: DOM after MathJax}`` of every page of the site (a page without math as
    Sphinx wrote it: its scripts change nothing that is checked), and no request
    unanswered."""
    chromium = require_tool("chromium")
    pages = _pages(site)
    text = {page: (site / page).read_text(encoding="utf-8") for page in pages}
    with_math = [page for page in pages if 'class="math' in text[page]]
    start = time.perf_counter()
    with browser.serve(site) as (base, missing):
        doms = browser.dump_doms(chromium, [base + p for p in with_math])
    print(f"chromium: {len(with_math)} of {len(pages)} pages in "
          f"{time.perf_counter() - start:.1f} s")
    assert not missing, f"requests the site could not answer: {sorted(set(missing))}"
    return {page: doms.get(base + page, text[page]) for page in pages}


def test_the_documentation_builds_without_warnings(site):
    assert (site / "index.html").is_file()
    for page in ("guide/install.html", "guide/quickstart.html", "guide/conventions.html",
                 "guide/commands.html", "guide/check.html", "guide/model.html", "api.html",
                 "presets/index.html"):
        assert (site / page).is_file(), page
    assert list((site / "_images").glob("*.svg")), "the conventions' figures"


def test_every_preset_has_a_page_with_typeset_math(site, rendered):
    for robot in list_presets():
        page = f"presets/{robot}.html"
        assert page in rendered, f"no page for preset {robot}"
        parsed = browser.parse(rendered[page])
        assert len(parsed.math) >= 3, f"{page}: {len(parsed.math)} formulas"
        assert all(m.typeset for m in parsed.math), browser.math_problems(parsed)
        figures = [url for tag, _, url in parsed.links if tag == "img"]
        assert any(url.endswith(f"/{robot}.svg") for url in figures), \
            f"{page}: no figure of the robot's layout ({figures})"


def test_every_formula_renders(rendered):
    problems = {page: browser.math_problems(browser.parse(dom))
                for page, dom in rendered.items()}
    problems = {page: found for page, found in problems.items() if found}
    assert not problems, problems
    assert sum(len(browser.parse(dom).math) for dom in rendered.values()) > 50


def test_every_link_resolves(site, rendered):
    ids = {page: browser.parse(dom).ids for page, dom in rendered.items()}

    def ids_of(path: str) -> set[str]:
        return ids.get(path) or browser.parse((site / path).read_text(encoding="utf-8")).ids

    problems, external = {}, set()
    for page, dom in rendered.items():
        found, links = browser.link_problems(site, page, browser.parse(dom), ids_of)
        if found:
            problems[page] = found
        external.update(links)
    assert not problems, problems
    print("external links (not fetched):", *sorted(external), sep="\n  ")


def test_a_wide_matrix_scrolls_in_the_column_and_every_fraction_is_full_size(site):
    """In a desktop window, skid6's J#(delta) is wider than the text column: every display
    formula stays inside the column in a box that scrolls sideways, all of it reachable and
    nothing cut at its top or bottom. Every fraction of the page (in a matrix, a table, the
    prose) is set at its formula's size, larger than the prose's letters: TeX sets a
    matrix's or an inline \\frac at 71 % (conf.py makes it \\dfrac)."""
    chromium = require_tool("chromium")
    with browser.serve(site, inject=browser.MEASURE) as (base, missing):
        found = browser.measure_math(chromium, base + "presets/skid6.html")
    assert not missing, missing
    left, right = found["column"]
    displays = found["displays"]
    wide = [d for d in displays if d["content"] > right - left + 1]
    assert wide, f"no formula is wider than the column ({right - left:.0f} px): none measured"
    for d in displays:
        where = f"{d['scroller']}: {d['tex'].strip()[:70]!r}"
        assert d["overflowX"] in ("auto", "scroll"), f"no sideways scroller: {where}"
        assert left - 1 <= d["left"] and d["right"] <= right + 1, f"past the column: {where}"
        assert d["scrollWidth"] >= d["content"] - 1, f"cut at the right: {where}"
        assert d["scrollHeight"] <= d["clientHeight"] + 1, f"cut at the bottom: {where}"
    assert all(d["scrollWidth"] > d["clientWidth"] for d in wide)
    fractions = found["fractions"]
    assert len(fractions) > 50, len(fractions)
    small = [f for f in fractions if min(f["numerator"], f["denominator"]) < f["size"] - 0.01
             or f["numerator"] < found["prose"]]
    assert not small, f"{len(small)} of {len(fractions)} fractions set small: {small[:3]}"


BROKEN = r"""
<p><a href="no-such-page.html">gone</a> <a href="index.html#no-such-section">nowhere</a>
<img src="_static/no-such-figure.svg" alt="missing"></p>
<p><span class="math notranslate nohighlight">\(\frac{1}{\undefinedcommand}\)</span></p>
<p><span class="math notranslate nohighlight">x_{never}</span></p>
<p>$$ y = \sin x $$</p>
"""


def test_the_checks_catch_a_broken_link_and_broken_math(site, tmp_path):
    chromium = require_tool("chromium")
    copy = tmp_path / "site"
    shutil.copytree(site, copy)
    page = copy / "guide" / "conventions.html"  # a page with math: MathJax loads
    html = page.read_text(encoding="utf-8")
    end = "</article>" if "</article>" in html else "</body>"
    page.write_text(html.replace(end, BROKEN.replace("index.html", "../index.html") + end, 1),
                    encoding="utf-8")
    with browser.serve(copy) as (base, missing):
        dom = browser.dump_dom(chromium, base + "guide/conventions.html")
    parsed = browser.parse(dom)
    links, _ = browser.link_problems(
        copy, "guide/conventions.html", parsed,
        lambda path: browser.parse((copy / path).read_text(encoding="utf-8")).ids)
    assert any("no-such-page.html" in p for p in links), links
    assert any("no-such-section" in p for p in links), links
    assert any("no-such-figure.svg" in p for p in links), links
    assert "/guide/_static/no-such-figure.svg" in missing or \
        any("no-such-figure" in m for m in missing), missing
    math = browser.math_problems(parsed)
    assert any(p.startswith("MathJax error") for p in math), math
    assert any(p.startswith("math not typeset") and "x_{never}" in p for p in math), math
    assert any(p.startswith("TeX left in the text") and "$$ y = " in p for p in math), math
    # the page as built has none of these
    with browser.serve(site) as (base, missing):
        clean = browser.parse(browser.dump_dom(chromium, base + "guide/conventions.html"))
    assert not browser.math_problems(clean) and not missing
