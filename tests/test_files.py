"""Output sets (symkin.files): all or nothing, no temporary file, the user's path in errors,
concurrent writers never mix their files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from symkin import files
from symkin.files import write_set


def _listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_set_is_written_whole_with_text_and_bytes(tmp_path):
    paths = write_set([(tmp_path / "a" / "x.txt", "x\n"), (tmp_path / "a" / "y.bin", b"\x00y")])
    assert paths == [tmp_path / "a" / "x.txt", tmp_path / "a" / "y.bin"]
    assert (tmp_path / "a" / "x.txt").read_text() == "x\n"
    assert (tmp_path / "a" / "y.bin").read_bytes() == b"\x00y"
    assert oct((tmp_path / "a" / "x.txt").stat().st_mode & 0o777) == "0o644"
    assert _listing(tmp_path) == ["a", "a/x.txt", "a/y.bin"]


def test_a_destination_that_is_a_folder_fails_before_anything_is_written(tmp_path):
    (tmp_path / "old.txt").write_text("old")
    (tmp_path / "robot.h").mkdir()
    with pytest.raises(IsADirectoryError) as info:
        write_set([(tmp_path / "old.txt", "new"), (tmp_path / "new" / "n.txt", "n"),
                   (tmp_path / "robot.h", "header")])
    assert info.value.filename == str(tmp_path / "robot.h")
    assert (tmp_path / "old.txt").read_text() == "old"
    assert _listing(tmp_path) == ["old.txt", "robot.h"]


def test_a_failure_during_the_renames_restores_every_file(tmp_path, monkeypatch):
    (tmp_path / "a.txt").write_text("old a")
    (tmp_path / "b.txt").write_text("old b")
    real_replace = os.replace
    calls = []

    def failing_replace(src, dst):
        calls.append(dst)
        if Path(dst).name == "c.txt":
            raise OSError(28, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(files.os, "replace", failing_replace)
    with pytest.raises(OSError) as info:
        write_set([(tmp_path / "a.txt", "new a"), (tmp_path / "b.txt", "new b"),
                   (tmp_path / "c.txt", "new c")])
    assert info.value.filename == str(tmp_path / "c.txt")
    monkeypatch.setattr(files.os, "replace", real_replace)
    assert (tmp_path / "a.txt").read_text() == "old a"
    assert (tmp_path / "b.txt").read_text() == "old b"
    assert _listing(tmp_path) == ["a.txt", "b.txt"]  # no temporary or backup file


def test_folders_a_failed_set_created_are_removed(tmp_path):
    (tmp_path / "blocker").write_text("a file where a folder would go")
    with pytest.raises(NotADirectoryError):
        write_set([(tmp_path / "new" / "deep" / "x.txt", "x"),
                   (tmp_path / "blocker" / "y.txt", "y")])
    assert _listing(tmp_path) == ["blocker"]


def test_a_path_twice_is_refused(tmp_path):
    with pytest.raises(ValueError):
        write_set([(tmp_path / "x", "1"), (tmp_path / "x", "2")])


WRITER = """
import sys
from pathlib import Path
from symkin.files import write_set
folder, tag = Path(sys.argv[1]), sys.argv[2]
for i in range(60):
    write_set([(folder / f"part{k}.txt", f"{tag} {i}\\n" * 2000) for k in range(4)])
"""


def test_concurrent_writers_never_leave_a_mixed_set(tmp_path):
    """Two processes write 4-file sets to one folder 60 times each: whenever the folder is
    read between sets, and at the end, all four files come from the same set."""
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), tag])
             for tag in ("A", "B")]
    for proc in procs:
        assert proc.wait(timeout=120) == 0
    contents = {(tmp_path / f"part{k}.txt").read_text() for k in range(4)}
    assert len(contents) == 1
    assert _listing(tmp_path) == [f"part{k}.txt" for k in range(4)]


def test_a_signal_swallowed_by_a_finalizer_is_delivered_again():
    """SIGTERM arriving while a weakref callback runs: Python only prints "Exception ignored"
    (CI saw a paper run carry on that way); the hook sends the signal again."""
    import subprocess
    import sys

    code = """
import signal, time, weakref
from symkin.files import Terminated, raise_terminated, redeliver_swallowed_signals
signal.signal(signal.SIGTERM, raise_terminated)
redeliver_swallowed_signals()
class A: pass
a = A()
def callback(ref):
    raise Terminated(15)  # as the handler does when SIGTERM arrives inside a callback
keep = weakref.ref(a, callback)
try:
    del a
    time.sleep(5)
    print("carried on")
except Terminated:
    print("terminated")
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout.strip() == "terminated" and "Exception ignored" not in result.stderr


def test_destinations_that_can_be_written_pass_and_nothing_is_created(tmp_path):
    from symkin.files import check_destinations

    (tmp_path / "old.csv").write_text("x")
    check_destinations(files={"--csv": str(tmp_path / "old.csv"),
                              "--plot": str(tmp_path / "new" / "deeper" / "fig.png"),
                              "--out": None},
                       folders={"--dir": str(tmp_path / "gen" / "sub"), "--here": "."})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.csv"]


@pytest.mark.parametrize(("files", "folders", "message"), [
    ({"--csv": " "}, {}, "--csv ' ': an empty path (name a file)"),
    ({}, {"--out": ""}, "--out '': an empty path (name a folder)"),
    ({"--csv": "d"}, {}, "--csv d: is a folder, not a file"),
    ({"--csv": "d/.."}, {}, "--csv d/..: names a folder, not a file"),
    ({}, {"--out": "f"}, "--out f: is a file, not a folder"),
    ({}, {"--out": "f/a/b"}, "--out f/a/b: {tmp}/f is a file, not a folder"),
    ({"--a": "x.csv", "--b": "d/../x.csv"}, {}, "--a and --b name the same file 'd/../x.csv'"),
])
def test_destinations_that_cannot_be_written_are_refused_in_one_line(tmp_path, monkeypatch,
                                                                     files, folders, message):
    from symkin.errors import SymkinError
    from symkin.files import check_destinations

    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("x")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SymkinError) as info:
        check_destinations(files=files, folders=folders)
    assert str(info.value) == message.format(tmp=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_is_refused(tmp_path):
    from symkin.errors import SymkinError
    from symkin.files import check_destinations

    (tmp_path / "ro").mkdir(mode=0o555)
    try:
        with pytest.raises(SymkinError, match="ro is not writable"):
            check_destinations(files={"--csv": str(tmp_path / "ro" / "new" / "x.csv")})
    finally:
        (tmp_path / "ro").chmod(0o755)
