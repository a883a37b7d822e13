"""Tasks on ``dask.distributed``: a local cluster of worker processes or an existing cluster.

``open_cluster`` gives a ``distributed.Client``: with ``scheduler`` ("tcp://HOST:PORT", or any
address dask accepts) one connected to that cluster, else a ``LocalCluster`` of ``workers``
single-threaded worker processes (default: the machine's cores) on 127.0.0.1, closed when the
block ends (also on an interrupt). ``run_tasks`` maps a function over tasks on it:

- at most ``in_flight`` tasks are submitted at a time (default twice the workers), so the
  scheduler and the client hold a bounded number of tasks and results, however many samples;
- a task that raises is retried (``RETRIES`` times; dask also reschedules the tasks of a
  worker that died), then reported in one line naming the task: no result is dropped;
- the results come back in the tasks' order, whatever the worker that computed each;
- ``progress(done, total)`` is called as each finishes; an interrupt cancels the rest.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from types import ModuleType
from typing import Any, TypeVar

from symkin.errors import SymkinError, optional_module

__all__ = ["RETRIES", "CONNECT_TIMEOUT", "distributed_module", "check_options", "where",
           "open_cluster", "run_tasks", "worker_count", "ProgressBar"]

RETRIES = 2  # times a task that raised is run again before it is reported
CONNECT_TIMEOUT = 30  # s to reach an external scheduler
T = TypeVar("T")
R = TypeVar("R")


def distributed_module() -> ModuleType:
    """``distributed``, or a SymkinError that says how to install it."""
    return optional_module("distributed", "the physics Monte Carlo and sweeps run on "
                           "dask.distributed, which is not installed: pip install "
                           "'symkin[distributed]'")


def check_options(workers: int | None, scheduler: str | None) -> None:
    """Refuse ``--workers`` with ``--scheduler``, and fewer than one worker (SymkinError)."""
    if workers is not None and scheduler is not None:
        raise SymkinError("give --workers (a local cluster) or --scheduler (an existing "
                          "cluster), not both")
    if workers is not None and workers < 1:
        raise SymkinError(f"--workers must be at least 1, got {workers}")


def where(workers: int | None, scheduler: str | None) -> str:
    """The cluster ``open_cluster`` opens, in words."""
    if scheduler:
        return f"the dask cluster at {scheduler}"
    size = f"{workers} processes" if workers else "one process per core"
    return f"a local dask cluster of {size}"


@contextlib.contextmanager
def open_cluster(workers: int | None = None, scheduler: str | None = None,
                 timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A ``distributed.Client`` on a local cluster of ``workers`` processes (default the
    machine's cores) or, with ``scheduler``, on that cluster (reached within ``timeout``
    s); closed (the local cluster shut down) when the block ends."""
    distributed = distributed_module()
    check_options(workers, scheduler)
    if scheduler is not None:
        try:
            client = distributed.Client(scheduler, timeout=timeout,
                                        set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SymkinError(f"--scheduler {scheduler}: cannot connect: "
                              f"{_first_line(exc)}") from None
        try:
            yield client
        finally:
            client.close()
        return
    # the workers' log lines (startup, shutdown, and the error a worker logs when its
    # heartbeat meets the scheduler already closed by an interrupt) are not the run's
    # output: a task's failure reaches the client through its future (run_tasks names it).
    # They start with SIGINT ignored (a disposition a new process inherits), so that a
    # Ctrl-C, which the terminal sends to the whole process group, reaches the client alone:
    # it cancels the tasks and closes the cluster, instead of every worker printing a
    # traceback (and without the statistical profiler, which samples every task's stack:
    # 10 % of a MuJoCo run's time)
    import dask

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = distributed.LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                processes=True, host="127.0.0.1",
                dashboard_address="127.0.0.1:0",  # a free port, not 8787's
                silence_logs=logging.CRITICAL)
    finally:
        signal.signal(signal.SIGINT, previous)
    try:
        client = distributed.Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def worker_count(client: Any) -> int:
    """The cluster's workers now (at least 1: tasks wait for a worker to join)."""
    return max(1, len(client.scheduler_info().get("workers", {})))


def run_tasks(client: Any, function: Callable[[T], R], tasks: Sequence[T],
              label: Callable[[int], str], progress: Callable[[int, int], None] | None = None,
              in_flight: int | None = None) -> list[R]:
    """``[function(t) for t in tasks]`` on the cluster (see the module docstring); ``label(i)``
    names task i in the error that reports it. ``function`` must be importable by the
    workers (a module-level function of symkin). SIGINT and SIGTERM are held while dask
    works and delivered between its calls (an exception raised inside them leaves dask's
    event loop printing tracebacks): the tasks are cancelled, then the caller's handler
    runs."""
    distributed = distributed_module()
    limit = in_flight or 2 * worker_count(client)
    run = uuid.uuid4().hex[:12]  # keys unique to this call: nothing reused from another run
    results: list[Any] = [None] * len(tasks)
    waiting = iter(range(len(tasks)))
    index: dict[Any, int] = {}  # future -> its task
    finished = distributed.as_completed(loop=client.loop)

    def submit() -> None:
        i = next(waiting, None)
        if i is not None:
            future = client.submit(function, tasks[i], key=f"symkin-{run}-{i}", pure=False,
                                   retries=RETRIES)
            index[future] = i
            finished.add(future)

    done = 0
    with _held_signals() as received:
        try:
            for _ in range(limit):
                submit()
            while index and not received:
                batch = finished.next_batch(block=False)
                if not batch:
                    time.sleep(_POLL)
                for future in batch:
                    i = index.pop(future)
                    if future.status != "finished":
                        exc = future.exception()
                        raise SymkinError(f"{label(i)} failed after {RETRIES} retries: "
                                          f"{type(exc).__name__}: {_first_line(exc)}")
                    results[i] = future.result()
                    future.release()
                    done += 1
                    if progress is not None:
                        progress(done, len(tasks))
                    submit()
        finally:
            if index:  # an error or a signal: nothing left running
                client.cancel(list(index))
    if received:  # the caller's handler let the signal pass: never a partial set of results
        raise SymkinError(f"stopped by {signal.Signals(received[0]).name} with "
                          f"{len(tasks) - done} of {len(tasks)} tasks not run")
    return results


_POLL = 0.05  # s between looks at the finished tasks


@contextlib.contextmanager
def _held_signals() -> Iterator[list[int]]:
    """SIGINT and SIGTERM recorded (in the list yielded) instead of handled; when the block
    ends, the handlers are restored and a recorded signal is raised again, to them. Outside
    the main thread (no signal handlers there), nothing is held."""
    import threading

    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return
    # a signal the process ignores (a background job's SIGINT) stays ignored
    previous = {s: h for s in (signal.SIGINT, signal.SIGTERM)
                if (h := signal.getsignal(s)) is not signal.SIG_IGN and h is not None}

    def record(signum: int, frame: object) -> None:
        received.append(signum)

    for s in previous:
        signal.signal(s, record)
    try:
        yield received
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if received:
            signal.raise_signal(received[0])


class ProgressBar:
    """``progress(done, total)`` as a bar on stderr: redrawn in place on a terminal, else a
    line at every tenth of the work; ``what`` names the units (e.g. "physics runs")."""

    WIDTH = 30

    def __init__(self, what: str, quiet: bool = False) -> None:
        self.what, self.quiet = what, quiet
        self.start = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.shown = -1  # the last tenth written (not a terminal)

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        tenth = done * 10 // total
        if not self.tty and tenth == self.shown:
            return
        self.shown = tenth
        elapsed = time.perf_counter() - self.start
        full = done * self.WIDTH // total
        bar = "#" * full + "." * (self.WIDTH - full)
        left = elapsed * (total - done) / done
        line = (f"  {self.what} [{bar}] {done:,}/{total:,}, {elapsed:.1f} s, "
                f"about {left:.0f} s left")
        end = "\n" if not self.tty or done == total else ""
        print(("\r" if self.tty else "") + line, end=end, file=sys.stderr, flush=True)
