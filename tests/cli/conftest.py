"""Helpers of the command-line tests: ``run`` a command, and refused destinations (``places``,
``no_work``, ``assert_refused``)."""

import os
from pathlib import Path

import pytest

from symkin.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def places(tmp_path, monkeypatch):
    """The current folder is ``tmp_path`` with ``afile`` (a file), ``adir`` (a folder) and
    ``ro`` (a folder nobody may write: mode 0555, and for root, who writes anyway, refused by
    ``os.access`` too)."""
    (tmp_path / "afile").write_text("a file\n")
    (tmp_path / "adir").mkdir()
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    if os.geteuid() == 0:
        access = os.access
        monkeypatch.setattr(os, "access", lambda path, mode, **kw: Path(path) != ro and
                            access(path, mode, **kw))
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    ro.chmod(0o755)


@pytest.fixture
def no_work(monkeypatch):
    """Deriving, importing a URDF, writing the paper or calibrating fails the test: a refused
    destination is refused before any of them (at once, whatever the work would cost)."""
    import symkin.calibration
    import symkin.derivation
    import symkin.paper
    import symkin.urdf

    def work(*args, **kwargs):
        raise AssertionError("work was done before the destinations were checked")

    for module, name in ((symkin.derivation, "derive"), (symkin.urdf, "load_urdf"),
                         (symkin.paper, "write_paper"), (symkin.calibration, "calibrate")):
        monkeypatch.setattr(module, name, work)


def assert_refused(capsys, folder: Path, argv: list[str], message: str) -> None:
    """``argv`` exits 2 with ``symkin: error: MESSAGE`` as its only output (``{tmp}`` in
    ``message``: ``folder``), and nothing is created in ``folder``."""
    before = sorted(folder.rglob("*"))
    code, out, err = run(capsys, *argv)
    assert (code, out, err) == (2, "", f"symkin: error: {message.format(tmp=folder)}\n")
    assert sorted(folder.rglob("*")) == before
