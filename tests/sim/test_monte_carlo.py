"""Monte Carlo tolerance analysis in chunks: deterministic for a seed, independent of the chunk
size, bounded memory, and statistics that match an independent computation."""

import cmath
import math
import re
import tracemalloc

import numpy as np
import pytest
import sympy as sp

from symkin import SymkinError
from symkin.cli import main
from symkin.sim import study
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
    model, mod, prim = _forward(numpy_of)

    def run(samples, duration):
        return lambda: study.monte_carlo(model, mod, SPREAD, samples, prim=prim,
                                         duration=duration, chunk=200)

    _peak(run(200, 0.1))  # warm up (imports, caches)
    small, large = _peak(run(1_000, 0.5)), _peak(run(9_000, 0.5))
    assert large - small <= 8 * 8_000 + 4096  # the 8,000 more float64 final errors
    short, long = _peak(run(1_000, 0.1)), _peak(run(1_000, 2.0))  # 10 vs 200 steps
    assert abs(long - short) <= 4096
    # and in absolute terms: the final errors plus a few chunks of (200, 3) poses
    assert large < 8 * 9_000 + 400_000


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
