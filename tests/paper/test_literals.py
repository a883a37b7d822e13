"""No setting is written into the report as a literal: no string of symkin/paper holds a
number with a unit (the values come from the settings and the runs), and a section rendered
with other settings says those."""

import ast
import math
import re

from symkin.paper import misalignment, variants
from symkin.paper.settings import PaperSettings
from symkin.runtime import numpy_module
from symkin.sim.trajectories import circle
from tests.conftest import ROOT, model_of, require_module

QUANTITY = re.compile(r"(?<![\w.])[-+]?\d+(\.\d+)?\s?(deg|s|ms|mm|m|kg|rollers|%|N m)(?!\w)")


def _strings(path):
    """Every string constant of a module that is not a docstring (the parts of f-strings
    outside their braces included), with its line."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef))
                  and ast.get_docstring(node) is not None}
    return [(node.lineno, node.value) for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str)
            and id(node) not in docstrings]


def test_no_string_of_the_report_holds_a_quantity():
    found = [f"{path.name}:{line}: {match.group(0)!r}"
             for path in sorted((ROOT / "symkin" / "paper").glob("*.py"))
             for line, text in _strings(path) for match in QUANTITY.finditer(text)]
    assert found == []


def test_the_checker_finds_a_quantity(tmp_path):
    module = tmp_path / "m.py"
    module.write_text('"""12 rollers in a docstring are fine."""\nx = f"{a} with 12 rollers"\n'
                      'y = "settles for 0.3 s"\nz = "Table 5"\n')
    assert sorted(m.group(0) for _, t in _strings(module) for m in QUANTITY.finditer(t)) == \
        ["0.3 s", "12 rollers"]


def test_the_misalignment_section_says_the_misalignment_it_ran():
    require_module("mujoco")
    model = model_of("diffdrive")
    module = numpy_module(model, None)
    settings = PaperSettings(misalignment=(math.radians(-3.0), math.radians(1.0)),
                             start="moving")
    contact = variants.variant(model, "contact", "rolling")
    md = "\n".join(misalignment.section({"diffdrive": model}, {"diffdrive": module}, circle(),
                                        settings, {},
                                        contact=(contact, numpy_module(contact, None))))
    assert "delta_L = -3 deg and delta_R = 1 deg" in md
    assert "with delta_L = -3 deg and delta_R = +1 deg the left wheel points to the right of " \
        "straight ahead and the right one to the left of it" in md
    assert "(wheels at -3 and +1 deg)" in md
    assert "physics columns of the runs started moving" in md or "started moving" in md
    for literal in ("+5", "+2 deg", "5 deg", "2 deg"):
        assert literal not in md, literal

