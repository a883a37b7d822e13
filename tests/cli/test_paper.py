"""``symkin paper``: its options reach the report."""

import pytest

from tests.cli.conftest import assert_refused, run


def test_paper_model_option_reaches_the_monte_carlo_and_is_stated(capsys, monkeypatch,
                                                                  tmp_path):
    from symkin import paper

    seen = []

    def fake(out, settings, progress):
        seen.append(settings)
        return out / "report.md"

    monkeypatch.setattr(paper, "write_paper", fake)
    code, out, err = run(capsys, "paper", "--out", str(tmp_path), "--model", "contact")
    assert code == 0 and out == f"{tmp_path / 'report.md'}\n"
    assert seen[-1].model == "contact" and seen[-1].monte_carlo_model() == "contact model"
    assert "Table 6 under the paper and the contact model, the Monte Carlo analysis under " \
        "the contact model" in err
    code, _, err = run(capsys, "paper", "--out", str(tmp_path))
    assert code == 0 and seen[-1].model is None and "analysis under the paper model" in err
    code, _, err = run(capsys, "paper", "--out", str(tmp_path), "-q")
    assert code == 0 and err == ""


@pytest.mark.parametrize(("out", "message"), [
    ("", "--out '': an empty path (name a folder)"),
    ("afile", "--out afile: is a file, not a folder"),
    ("afile/report", "--out afile/report: {tmp}/afile is a file, not a folder"),
    ("ro/report", "--out ro/report: {tmp}/ro is not writable"),
])
def test_a_bad_output_folder_is_refused_before_any_work(capsys, places, no_work, out, message):
    """It used to run for 30 s and then fail (a file), or write into the current folder
    (an empty path)."""
    assert_refused(capsys, places, ["paper", "--out", out], message)
