"""Monte Carlo tolerance analysis in chunks: deterministic for a seed, independent of the chunk
size, bounded memory, and final errors, RMSEs and statistics that match independent
computations."""

import cmath
import math
import re
import tracemalloc
from types import SimpleNamespace

import mpmath
import numpy as np
import pytest
import sympy as sp

from symkin import SymkinError
from symkin.cli import main
from symkin.sim import integrators, study
from symkin.sim.primitives import Primitive
from symkin.sim.trajectories import circle
from tests.conftest import model_of

SPREAD = math.radians(2.0)


def _forward(numpy_of, robot="diffdrive"):
    model, mod = model_of(robot), numpy_of(robot)
    return model, mod, study.primitive(model, mod, "forward")


def test_results_do_not_depend_on_the_chunk_size(numpy_of):
    model, mod = model_of("diffdrive"), numpy_of("diffdrive")
    trajectory = circle(duration=2.0)
    runs = [study.monte_carlo(model, mod, SPREAD, 50, seed=5, trajectory=trajectory,
                              chunk=chunk) for chunk in (1, 7, 50, 1000)]
    for other in runs[1:]:
        assert np.array_equal(runs[0], other)  # bit for bit
    assert study.error_statistics(runs[0]) == study.error_statistics(runs[1])
    # the same seed gives the same robots, another seed others
    again = study.monte_carlo(model, mod, SPREAD, 50, seed=5, trajectory=trajectory)
    assert np.array_equal(runs[0], again)
    other_seed = study.monte_carlo(model, mod, SPREAD, 50, seed=6, trajectory=trajectory)
    assert not np.allclose(runs[0], other_seed)


def test_chunks_draw_the_same_stream_as_one_draw(numpy_of):
    """The draws (sample, wheel) of consecutive chunks are the rows of one big draw."""
    model = model_of("mecanum")
    whole = study.misalignment_draws(model, SPREAD, 10, seed=3)
    rng = np.random.default_rng(3)
    rows = np.vstack([rng.normal(0.0, SPREAD, (n, 4)) for n in (3, 1, 6)])
    assert [model.robot.parameter(name).misalignment_of for name in whole] == [
        w.name for w in model.robot.wheels]  # columns: the wheels in the description's order
    assert np.array_equal(np.column_stack(list(whole.values())), rows)


def _peak(function) -> int:
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_does_not_grow_with_samples_or_steps_beyond_the_final_errors(numpy_of):
    """Memory: the final errors (8 bytes a sample) plus the poses of two blocks of steps of
    one chunk (integrators._BLOCK steps: the block being integrated and the one the caller
    still holds a pose of), whatever the number of samples or steps."""
    model, mod, prim = _forward(numpy_of)
    block = integrators._BLOCK

    def run(samples, steps):
        return lambda: study.monte_carlo(model, mod, SPREAD, samples, prim=prim,
                                         duration=steps * 0.01, chunk=200)

    _peak(run(200, 10))  # warm up (imports, caches)
    _peak(run(1_000, 10))  # and NumPy's own caches for the batch shapes measured
    small, large = _peak(run(1_000, 50)), _peak(run(41_000, 50))
    assert large - small <= 1.05 * 8 * 40_000  # the 40,000 more float64 final errors
    short, long = _peak(run(1_000, 3 * block)), _peak(run(1_000, 8 * block))
    assert abs(long - short) <= 0.01 * short
    # and in absolute terms: a pose array (block, chunk, 3) is 1.2 MB; a few of them
    assert long < 8 * 1_000 + 6 * block * 200 * 3 * 8


def test_more_samples_than_memory_is_refused(numpy_of, monkeypatch):
    model, mod, prim = _forward(numpy_of)
    monkeypatch.setattr(study, "available_memory", lambda: 2**20)
    with pytest.raises(SymkinError, match=r"^100,000 Monte Carlo samples need 0\.00149 GiB for "
                                          r"their final errors, 0\.000977 GiB are available$"):
        study.monte_carlo(model, mod, SPREAD, 100_000, prim=prim)
    assert study.monte_carlo(model, mod, SPREAD, 1000, prim=prim, duration=0.1).shape == (1000,)


def _percentile(values: list[float], q: float) -> float:
    """Linear interpolation between closest ranks (NumPy's default), from sorted values."""
    ordered = sorted(values)
    rank = q / 100 * (len(ordered) - 1)
    low = math.floor(rank)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (rank - low) * (ordered[high] - ordered[low])


def _independent_final_errors(samples: int, seed: int, spread: float, duration: float,
                              dt: float) -> list[float]:
    """Differential drive, primitive 'forward' (v_L = v_R = 0.5 m/s): each robot's body twist
    from the symbolic model at its misalignments (30 digits), then explicit Euler with that
    constant twist in closed form: p_K = dt (vx + i vy) sum_k e^{i k omega dt}."""
    model = model_of("diffdrive")
    draws = np.random.default_rng(seed).normal(0.0, spread, (samples, 2))
    values = {s: v for s, v in model.robot.nominal().items()}
    values.update(dict(zip(model.speeds, (0.5, 0.5))))
    steps = round(duration / dt)
    reference = 0.5 * duration  # the nominal robot drives straight along x
    errors = []
    for d_left, d_right in draws:
        values.update({sp.Symbol("delta_left", real=True): float(d_left),
                       sp.Symbol("delta_right", real=True): float(d_right)})
        vx, vy, omega = (float(v) for v in model.fk.evaluate(values))
        phi = omega * dt
        total = steps if abs(phi) < 1e-15 else (1 - cmath.exp(1j * steps * phi)) / (
            1 - cmath.exp(1j * phi))
        end = dt * complex(vx, vy) * total
        errors.append(abs(end - reference))
    return errors


def test_cli_statistics_match_an_independent_computation(capsys):
    code = main(["simulate", "diffdrive", "--primitive", "forward", "--T", "2",
                 "--misalign-spread", "2deg", "--samples", "40", "--seed", "3", "-q"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    printed = dict((k, float(v)) for k, v in re.findall(r"(\w+) ([0-9.e+-]+) m", out))
    errors = _independent_final_errors(40, 3, math.radians(2.0), 2.0, 0.01)
    mean = sum(errors) / len(errors)
    expected = {
        "mean": mean,
        "std": math.sqrt(sum((e - mean) ** 2 for e in errors) / len(errors)),
        "median": _percentile(errors, 50), "p90": _percentile(errors, 90),
        "p95": _percentile(errors, 95), "p99": _percentile(errors, 99), "max": max(errors),
    }
    assert set(printed) == set(expected)
    for key, value in expected.items():
        assert printed[key] == pytest.approx(value, rel=1e-4), key  # printed to 5 digits
    assert "40 robots" in out and "sigma 2 deg" in out


def test_cli_prints_a_progress_line_per_chunk_and_none_with_quiet(capsys, monkeypatch):
    monkeypatch.setattr(study, "CHUNK", 10)
    argv = ["simulate", "diffdrive", "--trajectory", "circle", "--T", "1",
            "--misalign-spread", "1deg", "--samples", "25"]
    assert main(argv) == 0
    _, err = capsys.readouterr()
    lines = err.splitlines()
    assert lines[0] == "  25 rollouts with delta ~ N(0, (1 deg)^2), 10 at a time"
    assert [re.match(r"  rollouts ([0-9,]+/[0-9,]+):", line)[1] for line in lines[1:]] == [
        "10/25", "20/25", "25/25"]
    assert main([*argv, "-q"]) == 0
    assert capsys.readouterr().err == ""


def test_cli_refuses_only_what_cannot_be_done(capsys):
    code = main(["simulate", "diffdrive", "--trajectory", "circle", "--misalign-spread", "1deg",
                 "--samples", str(10**15), "-q"])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1
    assert re.fullmatch(r"symkin: error: 1,000,000,000,000,000 Monte Carlo samples need "
                        r"1\.49e\+07 GiB for their final errors, [0-9.e+]+ GiB are "
                        r"available\n", err)


def _independent_errors(samples: int, seed: int, spread: float, duration: float,
                        dt: float) -> tuple[list[float], list[float]]:
    """As ``_independent_final_errors``, the final errors and the RMSEs over all steps
    k = 0..K of |p_k - (0.5 k dt, 0)|, with p_k = dt (vx + i vy) sum_{j<k} e^{i j phi} in
    closed form, in 30-digit arithmetic (the error is 1e-4 of the distance: float64 loses
    digits in the closed form)."""
    model = model_of("diffdrive")
    draws = np.random.default_rng(seed).normal(0.0, spread, (samples, 2))
    values = {s: v for s, v in model.robot.nominal().items()}
    values.update(dict(zip(model.speeds, (0.5, 0.5))))
    steps = round(duration / dt)
    finals, rmses = [], []
    with mpmath.workdps(30):
        step = mpmath.mpf(dt)
        for d_left, d_right in draws:
            values.update({sp.Symbol("delta_left", real=True): float(d_left),
                           sp.Symbol("delta_right", real=True): float(d_right)})
            vx, vy, omega = (mpmath.mpf(str(sp.Float(v, 30))) for v in
                             model.fk.evaluate(values, 30))
            phi = omega * step
            total = mpmath.mpf(0)
            for k in range(steps + 1):
                sums = k if phi == 0 else (1 - mpmath.expj(k * phi)) / (1 - mpmath.expj(phi))
                error = abs(step * mpmath.mpc(vx, vy) * sums - mpmath.mpf(0.5) * k * step)
                total += error**2
            finals.append(float(error))
            rmses.append(float(mpmath.sqrt(total / (steps + 1))))
    return finals, rmses


def test_rmse_matches_an_independent_computation(numpy_of):
    model, mod, prim = _forward(numpy_of)
    errors = study.monte_carlo_errors(model, mod, SPREAD, 30, seed=3, prim=prim, duration=2.0,
                                      chunk=7)
    finals, rmses = _independent_errors(30, 3, SPREAD, 2.0, 0.01)
    assert errors.rmse == pytest.approx(rmses, rel=1e-9)
    assert errors.final == pytest.approx(finals, rel=1e-7)
    # the same robots and final errors as monte_carlo, bit for bit, whatever the chunk
    final = study.monte_carlo(model, mod, SPREAD, 30, seed=3, prim=prim, duration=2.0)
    assert np.array_equal(errors.final, final)
    again = study.monte_carlo_errors(model, mod, SPREAD, 30, seed=3, prim=prim, duration=2.0,
                                     chunk=30)
    assert np.array_equal(errors.rmse, again.rmse)


def _drifting(name: str = "delta_left"):
    """A stand-in generated module: inputs are the body twist, and the robot drifts sideways
    (body y) at a constant speed equal to its parameter ``name`` (m/s)."""
    def fk_global(q, u, params=None):
        q, u = np.asarray(q, dtype=float), np.asarray(u, dtype=float)
        drift = 0.0 if not params else np.asarray(params[name], dtype=float)
        c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
        vx, vy, omega = u[..., 0], u[..., 1] + drift, u[..., 2]
        return np.stack(np.broadcast_arrays(c * vx - s * vy, s * vx + c * vy, omega), axis=-1)

    def fk_local(u, params=None):
        u = np.asarray(u, dtype=float)
        drift = 0.0 if not params else np.asarray(params[name], dtype=float)
        return np.stack(np.broadcast_arrays(u[..., 0], u[..., 1] + drift, u[..., 2]), axis=-1)

    return SimpleNamespace(fk_global=fk_global, fk_local=fk_local)


def test_a_constant_sideways_drift_on_a_closed_circle_keeps_its_rmse():
    """Once round a circle (omega T = 2 pi) with a sideways drift d: Euler's drift term is
    dt d i sum_{j<k} e^{i j omega dt}, which is 0 again at k = K; its RMSE over k = 0..K is
    dt |d| / |1 - e^{i omega dt}| sqrt(2 K / (K + 1))."""
    model = model_of("diffdrive")  # for its misalignment names: delta_left, delta_right
    dt, duration = 0.01, 10.0
    omega = 2 * math.pi / duration
    prim = Primitive("a", "circle", "once round", u=(0.5, 0.0, omega))
    errors = study.monte_carlo_errors(model, _drifting(), 0.02, 50, seed=4, prim=prim, dt=dt,
                                      duration=duration)
    drift = np.abs(study.misalignment_draws(model, 0.02, 50, seed=4)["delta_left"])
    steps = round(duration / dt)
    expected = dt * drift / abs(1 - cmath.exp(1j * omega * dt)) * math.sqrt(
        2 * steps / (steps + 1))
    assert errors.rmse == pytest.approx(expected, rel=1e-9)
    assert np.max(errors.final) < 1e-12  # the final error alone: no drift at all
    assert np.median(errors.rmse) > 1e-3  # about |d| / omega sqrt(2): 1.6 mm at 1 cm/s
    # the same drift on a straight line grows: |d| t, RMSE |d| dt sqrt(sum k^2 / (K + 1))
    straight = Primitive("b", "forward", "straight", u=(0.5, 0.0, 0.0))
    errors = study.monte_carlo_errors(model, _drifting(), 0.02, 50, seed=4, prim=straight,
                                      dt=dt, duration=duration)
    assert errors.final == pytest.approx(drift * duration, rel=1e-9)
    assert errors.rmse == pytest.approx(
        drift * dt * math.sqrt(steps * (2 * steps + 1) / 6), rel=1e-9)


def test_rmse_memory_does_not_grow_with_steps(numpy_of):
    """As for the final errors: the RMSEs' 8 bytes a sample more, and two blocks of steps of a
    chunk's poses, whatever the number of steps (a primitive, and along a trajectory)."""
    model, mod, prim = _forward(numpy_of)
    block = integrators._BLOCK

    def run(samples, steps):
        return lambda: study.monte_carlo_errors(model, mod, SPREAD, samples, prim=prim,
                                                duration=steps * 0.01, chunk=200)

    _peak(run(200, 10))  # warm up
    _peak(run(1_000, 10))  # and NumPy's own caches for the batch shapes measured
    small, large = _peak(run(1_000, 50)), _peak(run(41_000, 50))
    assert large - small <= 1.05 * 2 * 8 * 40_000  # final errors and RMSEs of 40,000 more
    short, long = _peak(run(1_000, 3 * block)), _peak(run(1_000, 8 * block))
    assert abs(long - short) <= 0.01 * short

    def along(steps):
        return lambda: study.monte_carlo_errors(model, mod, SPREAD, 500, chunk=100,
                                                trajectory=circle(duration=steps * 0.01))

    _peak(along(20))  # warm up
    short, long = _peak(along(3 * block)), _peak(along(8 * block))
    assert abs(long - short) <= 0.01 * short


def test_trajectory_rmse_is_the_runs_rmse_of_each_robot(numpy_of):
    """Row i of the draws, simulated alone with run_trajectory (commands from the nominal
    IK), has the Monte Carlo's final error and RMSE (Run.metrics: the same K samples)."""
    model, mod = model_of("mecanum"), numpy_of("mecanum")
    trajectory = circle(duration=2.0)
    errors = study.monte_carlo_errors(model, mod, SPREAD, 5, seed=2, trajectory=trajectory,
                                      chunk=2)
    draws = study.misalignment_draws(model, SPREAD, 5, seed=2)
    for i in range(5):
        run = study.run_trajectory(model, mod, trajectory, params={
            name: float(values[i]) for name, values in draws.items()}, command_params={})
        metrics = run.metrics()
        assert errors.rmse[i] == pytest.approx(float(metrics["rmse"]), rel=1e-12)
        assert errors.final[i] == pytest.approx(float(metrics["final"]), rel=1e-12)
