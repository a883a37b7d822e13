"""SIGINT and SIGTERM during ``symkin derive``, ``check``, ``simulate --csv --plot`` and
``paper --out``: the exit code says so (130, 143), and what is left is either nothing or the
complete set, never a temporary file (in the output folder or in $TMPDIR, where ``check``
compiles and renders).

Each run is the CLI in a fresh interpreter, which says when ``symkin.cli`` is imported (the
signal handlers are installed when ``main`` starts); the signal follows after a delay, so runs
are interrupted while deriving, simulating, rendering, or writing. The runs of one test go in
parallel to keep the tests fast.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tests.conftest import require_module

READY = "symkin-test: ready"
COMMIT = "symkin-test: fsync"
# SIGINT as in a terminal, even if the test runner was started with SIGINT ignored (a background
# job of a non-interactive shell), which Python would inherit
DRIVER = f"""
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
from symkin.cli import main
sys.stderr.write({READY!r} + "\\n")
sys.stderr.flush()
code = main(sys.argv[1:])
# symkin is done: a signal that comes later is not the test's (the interpreter's exit)
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
raise SystemExit(code)
"""
# every file of a set is fsync'ed before the renames: slow that down for the files in out/ (not
# the generated module that simulate writes to a temporary folder) to signal inside the commit
SLOW_COMMIT = f"""
import os, sys, time
_fsync = os.fsync
def _slow_fsync(fd):
    if "/out/" in os.readlink(f"/proc/self/fd/{{fd}}"):
        sys.stderr.write({COMMIT!r} + "\\n")
        sys.stderr.flush()
        time.sleep(0.2)
    _fsync(fd)
os.fsync = _slow_fsync
""" + DRIVER
EXIT = {signal.SIGINT: (130, "symkin: interrupted"), signal.SIGTERM: (143, "symkin: terminated")}
PAPER_FILES = {
    "report.md", "fig13_circle.csv", "fig13_circle.png", "fig14_lemniscate.csv",
    "fig14_lemniscate.png", "fig15_misalignment.csv", "fig15_misalignment.png",
    "fig12_robots.png", "fig12b_layouts.png", "fig16_sensitivity.png",
    *{f"fig{n:02d}_{robot}_primitives.{ext}"
      for n, robot in ((8, "diffdrive"), (9, "ackermann"), (10, "omni3"), (11, "mecanum"))
      for ext in ("csv", "png")},
}


@dataclass
class Outcome:
    returncode: int
    stderr: str
    folder: Path  # the run's own folder (its working directory; $TMPDIR is folder/tmp)


def _run(folder: Path, argv: list[str], signum: int, after: str, delay: float,
         driver: str = DRIVER) -> Outcome:
    """Start the CLI in ``folder``, wait for the line ``after`` on stderr, then ``delay`` s,
    then send ``signum``; returns when the process has ended."""
    (folder / "tmp").mkdir(parents=True)
    env = {**os.environ, "TMPDIR": str(folder / "tmp")}
    process = subprocess.Popen([sys.executable, "-c", driver, *argv], cwd=folder, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lines = []
    for line in process.stderr:
        lines.append(line)
        if line.strip() == after:
            break
    stopped = threading.Event()
    timer = threading.Timer(delay, lambda: stopped.is_set() or process.send_signal(signum))
    timer.start()
    rest = process.stderr.read()
    process.wait()
    stopped.set()
    timer.cancel()
    return Outcome(process.returncode, "".join(lines) + rest, folder)


def _in_parallel(cases: list[tuple]) -> list[Outcome]:
    results: list = [None] * len(cases)

    def work(i: int) -> None:
        results[i] = _run(*cases[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(cases))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(120)
    assert all(r is not None for r in results), "a run did not end"
    return results


def _temporary_files(outcome: Outcome) -> list[str]:
    """Temporary files or folders of symkin: dot-files (.NAME.*.tmp/.old) anywhere in the
    run's folder, and anything symkin-* in its $TMPDIR."""
    found = [str(p) for p in outcome.folder.rglob(".*")]
    found += [str(p) for p in (outcome.folder / "tmp").iterdir() if p.name.startswith("symkin")]
    return found


def _check_signal_outcome(outcome: Outcome, signum: int) -> bool:
    """True if the signal interrupted the run (else it had finished: exit 0)."""
    assert "Traceback" not in outcome.stderr, outcome.stderr
    assert _temporary_files(outcome) == []
    if outcome.returncode == 0:
        return False
    code, message = EXIT[signum]
    assert outcome.returncode == code, outcome.stderr
    assert outcome.stderr.rstrip().endswith(message), outcome.stderr
    return True


SIMULATE = ["simulate", "diffdrive", "--trajectory", "circle", "--csv", "out/run.csv",
            "--plot", "out/run.png", "-q"]


def _simulate_set(folder: Path) -> bool:
    """True if the complete set was written, False if nothing; fails on a partial set."""
    csv, png = folder / "out" / "run.csv", folder / "out" / "run.png"
    assert csv.exists() == png.exists(), "a partial set"
    if not csv.exists():
        assert not (folder / "out").exists()  # the folder the run would have created
        return False
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert len(data) == 1001 and data["t"][-1] == 10.0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return True


def test_simulate_interrupted_at_any_time_leaves_nothing_or_everything(tmp_path):
    cases = [(tmp_path / f"{signum.name}-{delay}", SIMULATE, signum, READY, delay)
             for signum, delay in ((signal.SIGINT, 0.05), (signal.SIGTERM, 0.1),
                                   (signal.SIGINT, 0.5), (signal.SIGTERM, 0.9))]
    # and inside the commit: the signal is held until the set is complete, then delivered
    cases += [(tmp_path / f"{signum.name}-commit", SIMULATE, signum, COMMIT, 0.05, SLOW_COMMIT)
              for signum in (signal.SIGINT, signal.SIGTERM)]
    outcomes = _in_parallel(cases)
    interrupted = []
    for case, outcome in zip(cases, outcomes):
        interrupted.append(_check_signal_outcome(outcome, case[2]))
        complete = _simulate_set(outcome.folder)
        if outcome.returncode == 0:
            assert complete  # finished before the signal
    assert interrupted[0] and interrupted[1]  # the early signals did interrupt
    for outcome in outcomes[-2:]:  # signalled during the commit: complete, then the signal
        assert outcome.returncode in (130, 143) and _simulate_set(outcome.folder)


def test_paper_interrupted_midway_leaves_no_partial_set(tmp_path):
    cases = [(tmp_path / name, ["paper", "--out", "out", "-q"], signum, READY, delay)
             for name, signum, delay in (("int", signal.SIGINT, 0.5),
                                         ("term", signal.SIGTERM, 1.5))]
    for case, outcome in zip(cases, _in_parallel(cases)):
        assert _check_signal_outcome(outcome, case[2])  # the paper takes longer than that
        out = outcome.folder / "out"
        assert not out.exists() or {p.name for p in out.iterdir()} == PAPER_FILES


DERIVE = ["derive", "mecanum", "--emit", "all", "--out", "out", "-q"]
DERIVED = {"mecanum.h", "mecanum_numpy.py", "mecanum_casadi.py", "mecanum.tex", "mecanum.md",
           "mecanum.xml", "mecanum_ros2_controllers.yaml"}


def _derived_set(folder: Path, reference: dict[str, bytes]) -> bool:
    """True if the complete set was written (byte-identical to an uninterrupted run), False
    if nothing; fails on a partial set."""
    robot = folder / "out" / "mecanum"
    if not (folder / "out").exists():
        return False
    assert {p.name for p in robot.iterdir()} == DERIVED, "a partial set"
    assert {p.name: p.read_bytes() for p in robot.iterdir()} == reference
    return True


def test_derive_interrupted_at_any_time_leaves_nothing_or_everything(tmp_path):
    done = _run(tmp_path / "reference", DERIVE, signal.SIGINT, READY, 600.0)
    assert done.returncode == 0, done.stderr
    reference = {p.name: p.read_bytes() for p in (done.folder / "out" / "mecanum").iterdir()}
    cases = [(tmp_path / f"{signum.name}-{delay}", DERIVE, signum, READY, delay)
             for signum, delay in ((signal.SIGINT, 0.05), (signal.SIGTERM, 0.3),
                                   (signal.SIGINT, 1.0), (signal.SIGTERM, 2.0))]
    cases += [(tmp_path / f"{signum.name}-commit", DERIVE, signum, COMMIT, 0.05, SLOW_COMMIT)
              for signum in (signal.SIGINT, signal.SIGTERM)]
    outcomes = _in_parallel(cases)
    for case, outcome in zip(cases, outcomes):
        interrupted = _check_signal_outcome(outcome, case[2])
        complete = _derived_set(outcome.folder, reference)
        assert complete or interrupted
    assert outcomes[0].returncode == 130 and not _derived_set(outcomes[0].folder, reference)
    for outcome in outcomes[-2:]:  # signalled during the commit: complete, then the signal
        assert outcome.returncode in (130, 143) and _derived_set(outcome.folder, reference)


def test_check_interrupted_leaves_no_temporary_folder(tmp_path):
    """check renders and compiles in $TMPDIR/symkin-check-*: an interrupted run removes it."""
    argv = ["check", "mecanum", "-q"]
    cases = [(tmp_path / f"{signum.name}-{delay}", argv, signum, READY, delay)
             for signum, delay in ((signal.SIGINT, 0.8), (signal.SIGTERM, 1.6),
                                   (signal.SIGINT, 2.5), (signal.SIGTERM, 3.5))]
    for case, outcome in zip(cases, _in_parallel(cases)):
        _check_signal_outcome(outcome, case[2])


RENAME = "symkin-test: rename"
# every rename into out/ (a file of the set taking its place) slowed down, announced first: a
# signal sent after the first one arrives while the set is half renamed into place
SLOW_RENAME = f"""
import os, sys, time
_replace = os.replace
def _slow_replace(src, dst, **kw):
    if os.path.abspath(dst).startswith(os.path.abspath("out") + os.sep) and \\
            str(src).endswith(".tmp"):
        sys.stderr.write({RENAME!r} + "\\n")
        sys.stderr.flush()
        time.sleep(0.3)
    _replace(src, dst, **kw)
os.replace = _slow_replace
""" + DRIVER


def test_an_interrupt_leaves_the_previous_set_or_the_complete_new_one(tmp_path):
    """The promise of docs/guide/commands.md over files that were there before: a signal
    before the renames leaves the previous files byte for byte; a signal while the set is
    renamed into place (slowed to 0.3 s a file) is held until the whole new set is in, then
    ends the run (130, 143): never a mix of old and new files."""
    done = _run(tmp_path / "reference", DERIVE, signal.SIGINT, READY, 600.0)
    assert done.returncode == 0, done.stderr
    new = {p.name: p.read_bytes() for p in (done.folder / "out" / "mecanum").iterdir()}
    old = {name: f"the previous {name}\n".encode() for name in new}
    cases = [(tmp_path / f"{signum.name}-{when}", DERIVE, signum, after, delay, SLOW_RENAME)
             for signum in (signal.SIGINT, signal.SIGTERM)
             for when, after, delay in (("before", READY, 0.05), ("renaming", RENAME, 0.05))]
    for folder, *_ in cases:
        (folder / "out" / "mecanum").mkdir(parents=True)
        for name, data in old.items():
            (folder / "out" / "mecanum" / name).write_bytes(data)
    for case, outcome in zip(cases, _in_parallel(cases)):
        assert _check_signal_outcome(outcome, case[2]), outcome.stderr  # it did interrupt
        robot = outcome.folder / "out" / "mecanum"
        left = {p.name: p.read_bytes() for p in robot.iterdir()}
        renaming = case[3] == RENAME
        assert left == (new if renaming else old), (case[0].name, sorted(
            name for name in left if left[name] == new[name]))
        assert outcome.stderr.count(RENAME) == (len(new) if renaming else 0)


def _descendants_of_run(marker: str) -> list[int]:
    """Processes still alive whose environment carries ``marker`` (the run and anything it
    started: the dask workers)."""
    found = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and marker.encode() in (proc / "environ").read_bytes():
                found.append(int(proc.name))
        except OSError:  # gone, or not ours to read
            continue
    return found


def test_physics_monte_carlo_interrupted_from_the_terminal_stops_every_worker(tmp_path):
    """Ctrl-C in a terminal signals the whole process group: the client exits 130 with one
    line, the dask workers print nothing and are gone."""
    require_module("distributed")
    marker = f"SYMKIN_TEST_RUN={tmp_path.name}"
    env = {**os.environ, "SYMKIN_TEST_RUN": tmp_path.name}
    argv = ["simulate", "diffdrive", "--engine", "mujoco", "--trajectory", "circle",
            "--misalign-spread", "1deg", "--samples", "40", "--workers", "2"]
    process = subprocess.Popen([sys.executable, "-c", DRIVER, *argv], cwd=tmp_path, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)  # its own group, as a terminal's job
    lines = []
    for line in process.stderr:  # the first finished sample: the workers are busy
        lines.append(line)
        if "physics runs [" in line:
            break
    os.killpg(process.pid, signal.SIGINT)
    rest = process.stderr.read()
    assert process.wait(60) == 130
    stderr = "".join(lines) + rest
    assert "Traceback" not in stderr and stderr.rstrip().endswith("symkin: interrupted"), stderr
    deadline = time.monotonic() + 20
    while _descendants_of_run(marker) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _descendants_of_run(marker) == []
