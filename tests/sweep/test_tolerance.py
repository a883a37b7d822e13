"""The physics Monte Carlo (``symkin.sweep.tolerance``): sample i is the robot misaligned by
its own generator's draws, run in MuJoCo one by one; the statistics are the same on a local
cluster of one or two workers and on an external cluster started as ``dask scheduler`` and
``dask worker`` processes; a sample that fails is reported, never dropped."""

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from symkin.cli import main
from symkin.errors import SymkinError
from symkin.physics.engine import Simulator
from symkin.runtime import numpy_module
from symkin.sim import study
from symkin.sim.trajectories import circle, lemniscate
from symkin.sweep import cluster, runs, tolerance
from tests.conftest import ROOT, model_of

SPREAD, SEED, SAMPLES = np.radians(1.0), 7, 4
CLI = ["simulate", "diffdrive", "--engine", "mujoco", "--trajectory", "circle",
       "--misalign-spread", "1deg", "--samples", str(SAMPLES), "--seed", str(SEED), "-q"]


@pytest.fixture(scope="module")
def local(client):
    """The samples on the module's cluster of two workers."""
    return tolerance.physics_monte_carlo(client, model_of("diffdrive"), SPREAD, SAMPLES, SEED,
                                         circle())


def test_every_sample_is_its_own_misaligned_robot_run_in_mujoco(local):
    model = model_of("diffdrive")
    module = numpy_module(model, None)
    for i in range(SAMPLES):
        # the seed of sample i, drawn here without symkin: one N(0, spread^2) per wheel
        left, right = np.random.default_rng((SEED, i)).normal(0.0, SPREAD, 2)
        run = study.run_trajectory_in(Simulator, model, module, circle(), 0.01,
                                      {"delta_left": left, "delta_right": right}, {})
        assert local.metrics["rmse"][i] == float(run.metrics()["rmse"])
        assert local.metrics["final"][i] == float(run.metrics()["final"])
        assert local.metrics["cross_track"][i] == float(run.path_metrics()["cross_track"])
    assert len(set(local.metrics["final"])) == SAMPLES  # four different robots
    assert local.failures == []


@contextlib.contextmanager
def external_cluster(folder: Path):
    """``dask scheduler`` and ``dask worker`` (two processes) on 127.0.0.1, as a user would
    start them; yields the scheduler's address."""
    dask = Path(sys.executable).with_name("dask")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # the workers import this symkin
    file = folder / "scheduler.json"
    scheduler = subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--no-dashboard", "--scheduler-file", str(file)],
                                 env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)  # the file is complete
        address = json.loads(file.read_text())["address"]
        worker = subprocess.Popen([str(dask), "worker", "--scheduler-file", str(file),
                                   "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                                  env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        yield address
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
                process.wait(60)


def test_the_statistics_are_the_same_on_an_external_cluster_and_on_one_worker(
        local, tmp_path, capsys):
    with external_cluster(tmp_path) as address:
        with cluster.open_cluster(scheduler=address) as client:
            client.wait_for_workers(2, timeout=60)
            external = tolerance.physics_monte_carlo(client, model_of("diffdrive"), SPREAD,
                                                     SAMPLES, SEED, circle())
        assert main([*CLI, "--scheduler", address]) == 0
        on_scheduler = capsys.readouterr().out
    for metric in runs.METRICS:
        assert np.array_equal(external.metrics[metric], local.metrics[metric]), metric
    assert main([*CLI, "--workers", "1"]) == 0
    on_one = capsys.readouterr().out
    assert on_scheduler == on_one
    stats = local.statistics("final")
    lines = on_one.splitlines()
    assert lines[0] == ("diffdrive: final position error of 4 robots in MuJoCo with random "
                        "mounting errors (sigma 1 deg per wheel, not modelled), started at rest:")
    assert lines[1] == "  " + ", ".join(f"{k} {v:.4e} m" for k, v in stats.items())
    assert lines[2].startswith(f"  position RMSE: mean {local.metrics['rmse'].mean():.4e} m")
    assert lines[3].startswith("  cross-track RMS: mean "
                               f"{local.metrics['cross_track'].mean():.4e} m")


def test_a_sample_that_fails_is_reported_not_dropped(client):
    model = model_of("car4")  # its steering cannot follow the lemniscate (35 deg limit)
    result = tolerance.physics_monte_carlo(client, model, SPREAD, 2, SEED, lemniscate())
    assert [i for i, _, _ in result.failures] == [0, 1]
    assert all("lemniscate is infeasible for car4" in m for _, _, m in result.failures)
    assert np.isnan(result.metrics["rmse"]).all()
    with pytest.raises(SymkinError, match="all 2 physics samples failed: lemniscate is "
                                          "infeasible for car4"):
        result.statistics()
