"""User text in comments (issue 22, point 1): hostile strings in every text field of a
description reach every target's comments and docstrings, and every file still compiles,
imports, parses, loads or typesets, with the text kept (escaped where the language needs it).
One description carries all the strings (each field a different rotation of them, so each
string also ends a field, where a trailing '-' or '??/' matters); it is derived once."""

from __future__ import annotations

import json
import re
import subprocess

import defusedxml.ElementTree as DET
import defusedxml.minidom
import pytest
import yaml

from symkin.cli import main
from symkin.runtime import load_module
from symkin.targets.c.printer import comment_text
from symkin.targets.c.runner import STRICT_C_FLAGS
from symkin.targets.markdown.text import escape_markdown
from tests.conftest import require_module, require_tool

# what ends, nests or continues a comment or a string in some target's language (C /* */ and
# trigraphs, XML <!-- -->, Python docstrings and # comments, LaTeX %, YAML #, Markdown)
HOSTILE = ["/*", "*/", "/*/", "--", "-->", "<!--", "//", "??/", "??=", "'''", "%", "#",
           "&amp; <b>", "-"]


def rotation(k: int) -> str:
    return " x ".join(HOSTILE[k:] + HOSTILE[:k])


FIELDS = {  # each text field's rotation of HOSTILE: it ends with HOSTILE[index - 1]
    "title": 0, "summary": 8, "reference": 12, "r.description": 11, "L.description": 1,
    "W.description": 3, "steering.description": 5, "calibration.source": 9,
}
TEXT = {field: rotation(k) for field, k in FIELDS.items()}
UNITS = {"r": "m /* x", "L": "m */ x", "W": "m -- x -"}  # what a unit may hold


def _toml(value: str) -> str:
    return json.dumps(value)  # a JSON string is a TOML basic string


DESCRIPTION = f"""
[robot]
name = "hostile"
title = {_toml(TEXT["title"])}
summary = {_toml(TEXT["summary"])}
reference = {_toml(TEXT["reference"])}
forward = "mean"

[parameters.r]
value = 0.15
unit = {_toml(UNITS["r"])}
description = {_toml(TEXT["r.description"])}

[parameters.L]
value = 0.40
unit = {_toml(UNITS["L"])}
description = {_toml(TEXT["L.description"])}

[parameters.W]
value = 0.60
unit = {_toml(UNITS["W"])}
description = {_toml(TEXT["W.description"])}

[steering.steer]
x = "W"
y = 0
limit = "40deg"
description = {_toml(TEXT["steering.description"])}

[[wheels]]
name = "rear_left"
type = "fixed"
alpha = "pi/2"
l = "L/2"
beta = 0
radius = "r"
driven = true

[[wheels]]
name = "rear_right"
type = "fixed"
alpha = "-pi/2"
l = "L/2"
beta = "pi"
radius = "r"
driven = true

[[wheels]]
name = "front"
type = "steered"
x = "W"
y = 0
beta = "pi/2"
radius = "r"
driven = false
steer_angle = "steer"

[calibration]
source = {_toml(TEXT["calibration.source"])}
r = 0.151
"""


@pytest.fixture(scope="module")
def derived(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    path = folder / "hostile.toml"
    path.write_text(DESCRIPTION, encoding="utf-8")
    assert main(["derive", str(path), "--emit", "all", "--out", str(folder / "out"),
                 "--quiet"]) == 0
    return path, folder / "out" / "hostile"


def test_every_text_field_holds_every_hostile_string():
    for text in TEXT.values():
        assert all(h in text for h in HOSTILE) and len(text) <= 300
    assert {text.rsplit(" x ", 1)[1] for text in TEXT.values()} >= {"-", "??/", "#", "%"}


def test_c_comment_text_parts_what_would_end_or_nest_a_comment():
    assert comment_text("m /* x */ y /*/ z ??/ ??=") == "m / * x * / y / * / z ? ?/ ? ?="
    assert comment_text("a\nb\\") == "a b"
    assert comment_text("plain 1/2 * 3? yes") == "plain 1/2 * 3? yes"


@pytest.mark.parametrize("language", ["c99", "c++17"])
def test_c_header_compiles_strict_and_keeps_the_text(derived, tmp_path, language):
    _, out = derived
    header = out / "hostile.h"
    text = header.read_text(encoding="utf-8")
    for field in ("title", "r.description", "calibration.source"):
        assert comment_text(TEXT[field]) in text, field
    assert "[m / * x]" in text and "[m * / x]" in text
    # every comment closes where the template closes it: nothing the user wrote opens one
    assert not re.search(r"/\*[^\n]*/\*", text.replace("/**", "/*"))
    compiler = require_tool("gcc" if language == "c99" else "g++")
    flags = [f for f in STRICT_C_FLAGS if not f.startswith("-std=")]
    program = tmp_path / ("main.c" if language == "c99" else "main.cpp")
    # bicycle: vx = the rear speeds' mean, omega = vx tan(steer) / W (tangential speeds)
    program.write_text('#include <math.h>\n#include "hostile.h"\n'
                       "int main(void) {\n"
                       "    hostile_params_t p; double u[3] = {0.2, 0.2, 0.3}, xi[3];\n"
                       "    hostile_params_default(&p);\n"
                       "    return hostile_fk_local(&p, u, xi) == HOSTILE_OK"
                       " && fabs(xi[0] - 0.2) < 1e-15"
                       " && fabs(xi[2] - 0.2 * tan(0.3) / 0.6) < 1e-15 ? 0 : 1;\n}\n")
    subprocess.run([compiler, f"-std={language}", *flags, "-Wcomment", "-Wtrigraphs",
                    "-I", str(out), str(program), "-o", str(tmp_path / "main"), "-lm"],
                   check=True, capture_output=True, text=True)
    assert subprocess.run([str(tmp_path / "main")]).returncode == 0


@pytest.mark.parametrize("module", ["hostile_numpy.py", "hostile_casadi.py"])
def test_python_modules_import_and_keep_the_text(derived, module):
    if "casadi" in module:
        require_module("casadi")
    _, out = derived
    loaded = load_module(out / module)
    doc = loaded.__doc__
    assert doc.startswith(TEXT["title"] + ":")
    assert TEXT["r.description"] in doc and TEXT["calibration.source"] in doc
    source = (out / module).read_text(encoding="utf-8")
    assert f"# calibrated from {TEXT['calibration.source']} (nominal 0.15)" in source


def test_mjcf_parses_keeps_the_text_and_loads(derived):
    _, out = derived
    path = out / "hostile.xml"
    DET.parse(path)  # well-formed, nothing entity-like expanded
    comment = next(n for n in defusedxml.minidom.parse(str(path)).childNodes
                   if n.nodeType == n.COMMENT_NODE).data
    assert "--" not in comment and not comment.endswith("-")
    # the text as written, a space parting each pair of dashes
    assert TEXT["title"].replace("--", "- -").rstrip("-") in comment
    mujoco = require_module("mujoco")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nbody > 1


def test_ros2_yaml_parses_and_keeps_the_text(derived):
    _, out = derived
    text = (out / "hostile_ros2_controllers.yaml").read_text(encoding="utf-8")
    assert isinstance(yaml.safe_load(text), dict)
    assert text.startswith(f"# {TEXT['title']}: parameters of the ROS 2")
    flat = " ".join(line.removeprefix("#").strip() for line in text.splitlines()
                    if line.startswith("#"))
    assert f"Calibrated from {TEXT['calibration.source']}." in flat


def test_markdown_comment_closes_where_it_should(derived):
    _, out = derived
    text = (out / "hostile.md").read_text(encoding="utf-8")
    head, _, body = text.partition("-->")
    assert head.startswith("<!--") and "--" not in head[4:]
    assert f"\n# {escape_markdown(TEXT['title'])}: kinematic model\n" in body


def test_latex_compiles(derived, tmp_path):
    pdflatex = require_tool("pdflatex")
    _, out = derived
    tex = (out / "hostile.tex").read_text(encoding="utf-8")
    (tmp_path / "hostile.tex").write_text(tex, encoding="utf-8")
    run = subprocess.run([pdflatex, "-interaction=nonstopmode", "-halt-on-error",
                          "hostile.tex"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stdout[-2000:]
    assert (tmp_path / "hostile.pdf").stat().st_size > 0


def test_check_passes_on_the_hostile_files(derived, capsys):
    path, out = derived
    assert main(["check", str(path), "--generated", str(out.parent)]) == 0
    assert "checks pass" in capsys.readouterr().out


@pytest.mark.parametrize(("text", "code"), [
    ('a \\"quoted\\" title', "U+0022"), ("back\\\\slash", "U+005C"), ("two\\nlines", "U+000A"),
    ("a `tick`", "U+0060"),
])
def test_what_no_escape_can_carry_is_refused_at_load(tmp_path, capsys, text, code):
    """A double quote, a backslash, a line break or a backtick would end a string or a
    comment in generated code: one line naming the field, nothing written."""
    path = tmp_path / "bad.toml"
    path.write_text(DESCRIPTION.replace(f"title = {_toml(TEXT['title'])}",
                                        f'title = "{text}"'), encoding="utf-8")
    status = main(["derive", str(path), "--emit", "all", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1
    assert err.startswith(f"symkin: error: {path}: robot.title: character ")
    assert f"({code}) is not allowed" in err
    assert not (tmp_path / "out").exists()
