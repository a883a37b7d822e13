"""``symkin.sweep.cluster``: tasks on a local dask cluster come back in order, a transient
failure is retried, a lasting one is reported naming its task, at most ``in_flight`` tasks are
out at a time, and the progress callback counts every task."""

import os
import signal
import threading

import pytest

from symkin.errors import SymkinError
from symkin.sweep import cluster
from tests.sweep import tasks


def test_results_come_back_in_the_tasks_order_with_progress(client):
    seen = []
    results = cluster.run_tasks(client, tasks.square, list(range(25)), lambda i: f"task {i}",
                                lambda done, total: seen.append((done, total)))
    assert results == [i * i for i in range(25)]
    assert seen == [(k, 25) for k in range(1, 26)]
    assert cluster.worker_count(client) == 2


def test_a_transient_failure_is_retried(client, tmp_path):
    marker = tmp_path / "first-try"
    assert cluster.run_tasks(client, tasks.fail_once, [str(marker)], str) == ["second try"]
    assert marker.exists()  # the first try did fail


def test_a_lasting_failure_is_reported_naming_its_task(client):
    with pytest.raises(SymkinError, match=r"^sample 3 failed after 2 retries: ValueError: "
                                          r"bad sample 3$"):
        cluster.run_tasks(client, tasks.always_fail, [3], lambda i: f"sample {i + 3}")


class Counting:
    """A client that records how many of its futures were unfinished at each submission."""

    def __init__(self, client):
        self.client, self.futures, self.out = client, [], []

    def submit(self, *args, **kwargs):
        future = self.client.submit(*args, **kwargs)
        self.futures.append(future)
        self.out.append(sum(not f.done() for f in self.futures))
        return future

    def __getattr__(self, name):
        return getattr(self.client, name)


def test_at_most_in_flight_tasks_are_out_at_a_time(client):
    counting = Counting(client)
    results = cluster.run_tasks(counting, tasks.square, list(range(12)), str, in_flight=3)
    assert results == [i * i for i in range(12)]
    assert len(counting.out) == 12 and max(counting.out) <= 3


def test_no_cluster_options_that_cannot_work():
    with pytest.raises(SymkinError, match="--workers must be at least 1, got 0"):
        with cluster.open_cluster(workers=0):
            pass
    with pytest.raises(SymkinError, match=r"^--scheduler tcp://127.0.0.1:9: cannot connect"):
        with cluster.open_cluster(scheduler="tcp://127.0.0.1:9", timeout=1):
            pass


def test_a_signal_its_handler_lets_pass_leaves_no_partial_results(client):
    """SIGINT is held while dask waits, then given to the caller's handler; one that does not
    raise still stops the run, with an error instead of a list with holes."""
    seen = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    try:
        timer.start()
        with pytest.raises(SymkinError, match=r"^stopped by SIGINT with \d+ of 12 tasks not run$"):
            cluster.run_tasks(client, tasks.slow, list(range(12)), str)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert seen == [signal.SIGINT]  # the caller's handler ran, once
