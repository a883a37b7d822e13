"""Sphinx configuration of symkin's documentation (``make docs``).

Pages are MyST Markdown. ``_ext/symkin_docs.py`` writes what is generated at build time: the
Markdown derivation of every preset (``presets/``), the CLI reference from argparse and the
figures of the conventions (``_generated/``). The pages' examples are rendered as written: the
tests run each of them once (``tests/docs/test_pages.py``). MathJax is served from the build
itself when Debian's libjs-mathjax is installed (no network needed), from Sphinx's default CDN
otherwise. ``_static/symkin.css`` lets a wide formula scroll sideways; the TeX macros below set
every fraction at full size (``tests/docs/test_site.py`` measures both in the browser).
"""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
if str(ROOT) not in sys.path:
    sys.path.insert(1, str(ROOT))  # a checkout without the project installed

import symkin  # noqa: E402

project = "symkin"
author = "the symkin authors"
copyright = "2026, the symkin authors"  # noqa: A001 - Sphinx's name
release = version = symkin.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "symkin_docs",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# _generated/ holds pieces the pages include, not pages of their own
exclude_patterns = ["_build", "_generated", "_ext", "README.md"]
templates_path: list[str] = []

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
# the generated derivations write display math as GitHub does, in ```math fences
myst_fence_as_directive = ["math"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}

html_theme = "furo"
html_title = f"symkin {release}"
html_static_path = ["_static"]
html_css_files = ["symkin.css"]  # display math scrolls sideways (see the file)
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None

# Every fraction at full size: TeX sets \frac in a matrix or in inline math in text style,
# its numerator and denominator at 71 % (smaller than the prose around them); \dfrac sets
# them at the formula's size. The generated pages write \frac (the markdown target).
TEX_MACROS = {"frac": ["\\dfrac{#1}{#2}", 2]}

# MathJax offline: Debian's libjs-mathjax (MathJax 2.7) copied into the build's _static/
MATHJAX_SYSTEM = Path("/usr/share/javascript/mathjax")
if (MATHJAX_SYSTEM / "MathJax.js").is_file():
    mathjax_path = "mathjax/MathJax.js?config=TeX-AMS_CHTML"
    mathjax2_config = {
        "tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                    "processEscapes": True, "processClass": "math|output_area",
                    "ignoreClass": "document"},
        "CommonHTML": {"linebreaks": {"automatic": True}},
        # a TeX error shows as an error (merror), not as its source: the browser check
        # (tests/docs) finds it
        "TeX": {"noErrors": {"disabled": True}, "noUndefined": {"disabled": True},
                "Macros": TEX_MACROS},
        "messageStyle": "none",
        "menuSettings": {"zoom": "None"},
    }
    symkin_mathjax_source = str(MATHJAX_SYSTEM)
    # full-size fractions in a matrix's rows would touch: 0.6 em between the rows, not 4 pt
    # (MathJax 2's matrix environments, redefined before the first formula is read)
    MATRIX_ROWS = """MathJax.Hub.Register.StartupHook("TeX Jax Ready", function () {
  var environment = MathJax.InputJax.TeX.Definitions.environment;
  ["matrix", "pmatrix", "bmatrix", "Bmatrix", "vmatrix", "Vmatrix"].forEach(function (name) {
    var definition = environment[name];  // ["Array", null, open, close, align]
    if (definition && definition[0] === "Array")
      environment[name] = definition.slice(0, 5).concat([null, "0.6em"]);
  });
});"""

    def setup(app):
        app.add_js_file(None, type="text/x-mathjax-config", body=MATRIX_ROWS)
else:  # Sphinx's default, MathJax 3 from its CDN
    mathjax3_config = {"tex": {"macros": TEX_MACROS}}
