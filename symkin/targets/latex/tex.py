r"""LaTeX target: ``<robot>.tex``, a standalone document of the derived model.

The content is ``symkin.printing.document``'s (shared with the Markdown target): nominal forms
(delta = 0) simplified per entry as a paper would print them, misaligned forms through named
intermediate terms with a shared denominator in front (``J^{\#}(\delta) = \frac{1}{\Delta}
[...]``). Every display follows a ``% symkin: ROBOT KIND [OPTIONS]`` marker line (the contract
with ``symkin verify-doc``, see ``document``), so each entry can be parsed back and compared
with the model. Parameter values are printed as the description wrote them (``0.0895``,
``30^\circ``) and text fields through ``escape_text`` (T1 fonts, UTF-8 input).
"""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.targets.latex.document import content, equations
from symkin.targets.latex.printer import escape_text
from symkin.targets.render import provenance, render_template

__all__ = ["render", "equations"]


def render(model: KinematicModel) -> list[tuple[str, str]]:
    info = provenance(model)
    return [render_template(
        "latex", "ROBOT.tex.jinja", model.robot.name, info=info,
        source=escape_text(info["source"]),
        **content(model, escape_text, lambda exponent: r"\textsuperscript{%s}" % exponent),
    )]
