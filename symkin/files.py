"""Writing output files as one set: everything is rendered first, then committed together.

``write_set`` writes each file to a temporary sibling, then renames them all into place. If
anything fails (a destination that is a folder, a full disk), every file of the set is
restored to what it was before (new files removed, replaced files put back, folders this run
created removed) and no temporary file is left. SIGINT and SIGTERM that arrive while a set is
written are held until the set is complete (or rolled back after a failure), then delivered:
an interrupt leaves the previous files (it came before ``write_set``) or the complete new set
(it came during it), never a mix (tests/test_interrupts.py, with slowed renames). Writers of
one folder take an exclusive lock on it for the commit, so two concurrent runs never leave a
mix of their files.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import shutil
import signal
import sys
import tempfile
import threading
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from symkin.errors import SymkinError

__all__ = ["write_set", "write_atomic", "write_files", "check_destinations", "deferred_signals",
           "temporary_folder", "Terminated", "raise_terminated", "redeliver_swallowed_signals"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt is for SIGINT so that cleanup code runs."""


def raise_terminated(signum: int, frame: object) -> None:
    """A SIGTERM handler: unwind the stack (temporary folders and files are removed)."""
    raise Terminated(signum)


def redeliver_swallowed_signals() -> None:
    """Install a ``sys.unraisablehook`` that delivers a signal again when its exception was
    raised where Python cannot propagate it (a finalizer or a weakref callback runs when the
    signal arrives: Python prints "Exception ignored in ..." and carries on). The signal is
    sent again a moment later from another thread, so that its handler runs in ordinary
    code (sent at once, it would run inside this hook, where it is ignored again)."""
    previous = sys.unraisablehook
    if getattr(previous, "redelivers_signals", False):
        return  # installed already (main() called again in one process)

    def hook(unraisable: Any) -> None:
        signum = (signal.SIGTERM if isinstance(unraisable.exc_value, Terminated) else
                  signal.SIGINT if isinstance(unraisable.exc_value, KeyboardInterrupt) else None)
        if signum is None:
            previous(unraisable)
            return
        threading.Timer(0.01, os.kill, (os.getpid(), signum)).start()

    hook.redelivers_signals = True  # type: ignore[attr-defined]
    sys.unraisablehook = hook


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM while the block runs, then deliver what arrived.

    Only the main thread can install handlers; elsewhere the block runs unprotected.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []
    previous = {s: signal.getsignal(s) for s in _SIGNALS}
    for s in _SIGNALS:
        signal.signal(s, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if received:
            signum = received[0]
            handler = previous[signum]
            if callable(handler):
                handler(signum, None)
            elif handler == signal.SIG_DFL:
                if signum == signal.SIGINT:
                    raise KeyboardInterrupt
                signal.raise_signal(signum)


@contextlib.contextmanager
def temporary_folder(prefix: str) -> Iterator[Path]:
    """A temporary folder, removed on exit, also when SIGINT or SIGTERM ends the run: its
    creation and its removal are never interrupted halfway (the signals wait for them)."""
    path: Path | None = None
    try:
        with deferred_signals():
            path = Path(tempfile.mkdtemp(prefix=prefix))
        yield path
    finally:
        if path is not None:
            with deferred_signals():
                shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def _locked(folders: list[Path]) -> Iterator[None]:
    """Exclusive advisory locks (flock) on the folders, taken in a fixed order."""
    fds = []
    try:
        for folder in sorted(set(folders)):
            fd = os.open(folder, os.O_RDONLY)
            fds.append(fd)
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        for fd in reversed(fds):
            os.close(fd)  # closing releases the lock


def _make_parents(folder: Path, created: list[Path]) -> None:
    missing = []
    probe = folder
    while not probe.exists():
        missing.append(probe)
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(probe))
    for path in reversed(missing):
        path.mkdir()
        created.append(path)


def _write_temporary(path: Path, data: str | bytes) -> Path:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data.encode("utf-8") if isinstance(data, str) else data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


def _backup(path: Path) -> Path:
    """A hard link (or copy) of an existing file beside it, to restore on rollback."""
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".old", dir=path.parent)
    os.close(fd)
    backup = Path(name)
    try:
        backup.unlink()
        os.link(path, backup)
    except OSError:
        shutil.copy2(path, backup)
    return backup


def write_set(files: Sequence[tuple[Path, str | bytes]]) -> list[Path]:
    """Write every (path, text or bytes) pair, all or nothing; returns the paths.

    Text is written as UTF-8 with the newlines it has. Errors are OSError naming the user's
    path (never a temporary file).
    """
    paths = [Path(p) for p, _ in files]
    if len(set(paths)) != len(paths):
        raise ValueError("a path appears twice in one set")
    for path in paths:
        if path.exists() and not path.is_file():
            raise IsADirectoryError(errno.EISDIR, "exists and is not a file", str(path))
    created: list[Path] = []
    temporaries: dict[Path, Path] = {}
    backups: dict[Path, Path] = {}
    committed: list[Path] = []
    with deferred_signals():
        try:
            for path in paths:
                _make_parents(path.parent, created)
            for path, (_, data) in zip(paths, files):
                try:
                    temporaries[path] = _write_temporary(path, data)
                except OSError as exc:
                    raise type(exc)(exc.errno, exc.strerror, str(path)) from None
            with _locked([p.parent for p in paths]):
                for path in paths:
                    try:
                        if path.exists():
                            backups[path] = _backup(path)
                        os.replace(temporaries[path], path)
                        del temporaries[path]
                    except OSError as exc:
                        raise type(exc)(exc.errno, exc.strerror, str(path)) from None
                    committed.append(path)
        except BaseException:
            for path in reversed(committed):
                with contextlib.suppress(OSError):
                    if path in backups:
                        os.replace(backups.pop(path), path)
                    else:
                        path.unlink()
            for leftover in [*temporaries.values(), *backups.values()]:
                leftover.unlink(missing_ok=True)
            for folder in reversed(created):
                with contextlib.suppress(OSError):
                    folder.rmdir()
            raise
        for backup in backups.values():
            backup.unlink(missing_ok=True)
    return paths


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write one file atomically (see ``write_set``)."""
    write_set([(path, text)])


def write_files(folder: Path, files: Sequence[tuple[str, str | bytes]]) -> list[Path]:
    """Write [(file name, text)] into ``folder`` as one set; returns the paths written."""
    return write_set([(Path(folder) / name, text) for name, text in files])


def check_destinations(files: Mapping[str, str | None] | None = None,
                       folders: Mapping[str, str | None] | None = None) -> None:
    """Refuse, before any work, destinations a command could not write: ``files`` and
    ``folders`` map an option (``"--csv"``) to the path it was given (None: not given).

    Refused, as a SymkinError of one line naming the option and the path: an empty path, a
    folder where a file is needed and a file where a folder is needed, a path whose nearest
    existing ancestor is a file or a folder this process cannot write (or on a read-only file
    system), and two file options naming the same file. Nothing is created.
    """
    seen: dict[Path, str] = {}
    for kind, given in (("file", files or {}), ("folder", folders or {})):
        for option, text in given.items():
            if text is None:
                continue
            problem = _destination_problem(str(text), kind)
            if problem:
                shown = text if text.strip() else repr(text)
                raise SymkinError(f"{option} {shown}: {problem}")
            if kind == "file":
                resolved = Path(text).resolve()
                if resolved in seen:
                    raise SymkinError(f"{seen[resolved]} and {option} name the same file "
                                      f"{text!r}")
                seen[resolved] = option


def _destination_problem(text: str, kind: str) -> str | None:
    """What keeps ``text`` from being written as a ``kind`` ("file" or "folder"), or None."""
    if not text.strip():
        return f"an empty path (name a {kind})"
    path = Path(text)
    if kind == "file" and (text.endswith(os.sep) or path.name in ("", ".", "..")):
        return "names a folder, not a file"
    if path.exists():
        if kind == "file" and path.is_dir():
            return "is a folder, not a file"
        if kind == "folder" and not path.is_dir():
            return "is a file, not a folder"
    # the folder that receives the new entry: the file's folder, or the folder itself
    folder = path if kind == "folder" else path.parent
    probe = folder.absolute()
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is a file, not a folder"
    if not os.access(probe, os.W_OK | os.X_OK) or _read_only(probe):
        return f"{probe} is not writable"
    return None


def _read_only(folder: Path) -> bool:
    """True if ``folder`` is on a file system mounted read-only (root may write anywhere
    else, so os.access alone does not tell)."""
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except OSError:
        return False
