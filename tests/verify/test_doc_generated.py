"""Every document symkin writes verifies: each preset's LaTeX document (and its Markdown
derivation), every marked equation ok, nothing left unmarked that states a model quantity."""

from __future__ import annotations

import pytest

from symkin import derive, load_robot
from symkin.files import write_files
from symkin.targets import render_targets
from symkin.verify.doc_check import verify_document
from tests.conftest import PRESETS, model_of

DOCUMENTS = ["latex", "markdown"]


@pytest.mark.parametrize("target", DOCUMENTS)
@pytest.mark.parametrize("name", PRESETS)
def test_every_emitted_document_verifies(tmp_path, name, target):
    model = model_of(name)
    files = render_targets(model, [target])
    write_files(tmp_path, files)
    ((file_name, _),) = files
    results, _ = verify_document(tmp_path / file_name, load_robot,
                                 lambda robot: model if robot.name == name else derive(robot))
    bad = [(r.line, r.marker.label, r.detail) for r in results if r.status != "ok"]
    assert bad == []
    kinds = {r.marker.kind for r in results}
    # every model quantity the document states was checked
    assert {"J", "jsharp", "fk_global", "ik_global", "dfdq", "dfdu"} <= kinds
    checked = [r for r in results if r.marker.kind != "define"]
    assert len(checked) >= 9
