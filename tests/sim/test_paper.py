"""`symkin paper`: every table filled (but the physics columns), every figure written."""

import re
from pathlib import Path

import numpy as np
import pytest

from symkin.sim import paper
from symkin.sim.paper import PHYSICS, PaperSettings, write_paper

WRITES: list[list[Path]] = []  # the paths of every write_set call of the module's paper run


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    real = paper.write_set

    def recording(files):
        WRITES.append([Path(path) for path, _ in files])
        return real(files)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(paper, "write_set", recording)
        path = write_paper(out, PaperSettings(monte_carlo_samples=100))
    return out, path.read_text()


def test_every_output_is_written_in_one_set_at_the_end(report):
    out, text = report
    assert len(WRITES) == 1
    written = WRITES[0]
    assert written[-1] == out / "report.md"
    assert sorted(written) == sorted(out.iterdir())  # nothing else, nothing temporary
    referenced = set(re.findall(r"\((fig[^)]+\.png)\)", text)) | set(
        re.findall(r"`(fig[^`]+\.csv)`", text))
    assert {p.name for p in written} == referenced | {"report.md"}


def test_report_has_tables_1_to_6_filled(report):
    _, text = report
    for n in range(1, 7):
        assert f"**Table {n}.**" in text
    assert "nan" not in text.lower().replace("nanos", "")
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(rows) > 40
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert all(cells), line  # no empty cell
    # the physics columns are marked, not faked
    table5 = text.split("**Table 5.**")[1].split("\n\n")[1]
    assert table5.count(PHYSICS) == 2 * 4


def test_figures_and_their_data_exist(report):
    out, text = report
    images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
    assert {"fig08_diffdrive_primitives.png", "fig09_ackermann_primitives.png",
            "fig10_omni3_primitives.png", "fig11_mecanum_primitives.png", "fig13_circle.png",
            "fig14_lemniscate.png", "fig15_misalignment.png"} <= set(images)
    for name in images:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, name
    circle = np.genfromtxt(out / "fig13_circle.csv", delimiter=",", names=True)
    assert len(circle) == 1001 and abs(circle["ideal_y"].max() - 2.0) < 1e-3


def test_misalignment_table_shows_the_papers_finding(report):
    _, text = report
    table6 = text.split("**Table 6.**")[1]
    values = dict(re.findall(r"\| (misalignment [^|]*?|nominal mounting) \| ([0-9.e+-]+) \|",
                             table6))
    modelled = float(values["misalignment modelled in the IK"])
    neglected = float(values["misalignment present, neglected in the IK"])
    assert modelled == pytest.approx(float(values["nominal mounting"]), rel=1e-6)
    assert neglected > 5 * modelled


def test_primitive_tables_match_their_motions(report):
    _, text = report
    assert "| (c) | lateral, to the left | (-0.5, 0.5, 0.5, -0.5) | 0.0000 | 5.0000 | 0.0000 |" \
        in text
    assert "| (a) | forward translation | (0.5, 0.5) | 5.0000 | 0.0000 | 0.0000 |" in text
