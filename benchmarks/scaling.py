"""Scaling study: an n-omniwheel robot, n = 3 ... 16, every wheel with its own misalignment.

The wheels sit evenly on a circle of radius L (alpha_k = 2 pi k / n), each tangential to it
(beta = pi) with Swedish 90-degree rollers (gamma = 0), as in the omni3 / omni4 presets; the
loader gives every wheel its misalignment parameter delta_wk. The description is written as
TOML into a temporary folder and loaded with ``symkin.load_robot(path)``.

Per n: derivation time (``symkin.derive``), emission time of each target
(``symkin.targets.render_targets``: c, numpy, casadi, latex), the C operation counts of J#
(``jacobian_fk``) and df/dq (``symkin.targets.c.operation_counts``), and the memory peak of
deriving and emitting the four targets (tracemalloc peak, and the process's peak resident
memory, in a new process per n). Growth exponents are least-squares slopes of log(cost)
against log(n), over all n and over the upper half of the range (n >= 10, where constant
offsets matter least).

The wheels' constants cos(2 pi k / n) depend on n's arithmetic: SymPy writes them as
radicals of sqrt(5) for n = 5, 10, 15 (nested, with sqrt(3), for 15) and as nested square
roots for n = 16, keeps cos(2 pi / 7) and the like as functions, and the radicals make these n
costlier than their neighbours; the fits run through that scatter.

Beyond the fit, the LaTeX document of the 40-wheel robot (the stress robot omni40 of
tests/targets/test_latex.py, wheels at k pi / 20): its emission time, wall and CPU
(``time.process_time``), best of 2 with the caches cleared (issue 22's goal: under 1 s of CPU
on a quiet machine), in the same run as the table.

``python -m benchmarks.scaling --memory N`` is the per-n memory process (prints JSON).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from sympy.core.cache import clear_cache

N_VALUES = tuple(range(3, 17))
UPPER_FROM = 10  # the upper half of 3 ... 16
STRESS_N = 40  # the LaTeX of the 40-wheel robot, timed beyond the fit
TARGETS = ("c", "numpy", "casadi", "latex")
PNG = Path(__file__).resolve().parent / "scaling.png"


def description(n: int) -> str:
    """The TOML description of the n-omniwheel robot."""
    if n < 3:
        raise ValueError(f"n = {n}: a holonomic omniwheel platform needs at least 3 wheels")
    lines = [
        "[robot]",
        f'name = "omni{n}_ring"',
        f'title = "{n}-omniwheel platform (scaling study)"',
        f'summary = "{n} omniwheels (gamma = 0) evenly on a circle, each with its own '
        'misalignment."',
        "",
        "[parameters.r]", "value = 0.05", 'unit = "m"', 'latex = "r"',
        'description = "wheel radius"', "",
        "[parameters.L]", "value = 0.20", 'unit = "m"', 'latex = "L"',
        'description = "distance from the centre to each wheel contact point"',
    ]
    for k in range(n):
        lines += ["", "[[wheels]]", f'name = "w{k + 1}"', f'label = "{k + 1}"',
                  'type = "swedish"', f'alpha = "{2 * k}*pi/{n}"', 'l = "L"', 'beta = "pi"',
                  "gamma = 0", 'radius = "r"', "driven = true"]
    return "\n".join(lines) + "\n"


def write_description(n: int, folder: Path) -> Path:
    path = Path(folder) / f"omni{n}_ring.toml"
    path.write_text(description(n))
    return path


def load(n: int, folder: Path):
    from symkin import load_robot

    return load_robot(write_description(n, folder))


def clear_caches() -> None:
    """SymPy's expression cache and symkin's own memo tables (the lru_caches of
    symkin.derivation.simplify and floats, and the printers' term order): every timed run
    starts as cold as in a new process."""
    from symkin.derivation import floats, simplify
    from symkin.printing import code_printing

    clear_cache()
    for module in (simplify, floats, code_printing):
        for obj in vars(module).values():
            if callable(getattr(obj, "cache_clear", None)):
                obj.cache_clear()


def _warm_up(folder: Path) -> None:
    """Imports, templates and first-call caches, so that n = 3 is not charged for them."""
    from symkin import derive
    from symkin.targets import render_targets

    render_targets(derive(load(3, folder)), list(TARGETS))
    clear_caches()


def measure(n: int, folder: Path, repeat: int = 2) -> dict:
    """Times (s, best of ``repeat``) and operation counts of the n-wheel robot.

    Each emission is timed on a model derived just before it with the caches cleared first
    (the model memoises the lowered functions the C, NumPy and CasADi targets share), as
    ``symkin derive --emit TARGET`` does it in a new process, minus the imports; every such
    derivation is a sample of the derivation time."""
    from symkin import derive
    from symkin.targets import render_targets
    from symkin.targets.c import operation_counts

    robot = load(n, folder)
    derive_times: list[float] = []
    emit_times: dict[str, list[float]] = {t: [] for t in TARGETS}
    for _ in range(repeat):
        for target in TARGETS:
            clear_caches()
            start = time.perf_counter()
            model = derive(robot)
            derive_times.append(time.perf_counter() - start)
            start = time.perf_counter()
            render_targets(model, [target])
            emit_times[target].append(time.perf_counter() - start)
    ops = operation_counts(model)
    return {"n": n, "derive": min(derive_times), **{t: min(v) for t, v in emit_times.items()},
            "ops_jsharp": ops["jacobian_fk"], "ops_dfdq": ops["dfdq"]}


def latex_stress(folder: Path, n: int = STRESS_N, repeat: int = 2) -> dict:
    """The LaTeX emission of the n-wheel robot: wall and CPU seconds, best of ``repeat``,
    each on a model derived just before it (untimed) with the caches cleared first."""
    from symkin import derive
    from symkin.targets import render_targets

    robot = load(n, folder)
    wall, cpu = [], []
    for _ in range(repeat):
        clear_caches()
        model = derive(robot)
        start, start_cpu = time.perf_counter(), time.process_time()
        render_targets(model, ["latex"])
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return {"n": n, "latex": min(wall), "latex_cpu": min(cpu)}


def memory_peak(n: int) -> dict:
    """Memory of deriving and emitting the four targets (in this process: call it in a new
    one). tracemalloc traces from after the imports and a warm-up; the high-water mark is the
    whole process's, imports included."""
    from symkin import derive
    from symkin.targets import render_targets

    with tempfile.TemporaryDirectory() as tmp:
        _warm_up(Path(tmp))
        robot = load(n, Path(tmp))
        tracemalloc.start()
        render_targets(derive(robot), list(TARGETS))
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    return {"n": n, "tracemalloc_mib": peak / 2**20, "hwm_mib": _high_water_mib()}


def _high_water_mib() -> float:
    """This process's peak resident memory (MiB), imports included: VmHWM on Linux, which
    belongs to the process's own address space (ru_maxrss is not: Linux carries it over
    fork and exec, so a child of a large parent reports the parent's peak)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 2**10  # kB
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10


def memory_in_subprocess(n: int) -> dict:
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-m", "benchmarks.scaling", "--memory", str(n)],
                         check=True, capture_output=True, text=True, cwd=root).stdout
    return json.loads(out.strip().splitlines()[-1])


def exponent(ns, values, lower: int | None = None) -> float:
    """Least-squares slope of log(value) against log(n) (over n >= ``lower`` if given)."""
    ns, values = np.asarray(ns, float), np.asarray(values, float)
    keep = ns >= lower if lower is not None else np.ones(len(ns), bool)
    slope, _ = np.polyfit(np.log(ns[keep]), np.log(values[keep]), 1)
    return float(slope)


STAGES = ("derive", *TARGETS, "ops_jsharp", "ops_dfdq", "tracemalloc_mib")
TIMED = ("derive", *TARGETS)  # the stages the quadratic target is about


def study(ns=N_VALUES, repeat: int = 2, memory: bool = True, png: Path | None = PNG) -> dict:
    """Every n's row, the exponents per stage (all n, upper half), and the PNG.

    The timings run first, one n after the other; then the memory processes (tracing slows
    them about 5x), two at a time: they measure memory, not time."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        _warm_up(Path(tmp))
        for n in ns:
            rows.append(measure(n, Path(tmp), repeat))
        stress = latex_stress(Path(tmp), repeat=repeat)
    if memory:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=2) as pool:
            for row, peak in zip(rows, pool.map(memory_in_subprocess, ns)):
                row.update({k: v for k, v in peak.items() if k != "n"})
    stages = [s for s in STAGES if s in rows[0]]
    ns = [r["n"] for r in rows]
    upper = UPPER_FROM if sum(n >= UPPER_FROM for n in ns) >= 2 else None
    exponents = {s: {"all": exponent(ns, [r[s] for r in rows]),
                     "upper": exponent(ns, [r[s] for r in rows], upper)} for s in stages}
    if png is not None:
        plot(rows, exponents, png)
    return {"rows": rows, "exponents": exponents, "upper_from": upper, "png": png,
            "latex_stress": stress}


def plot(rows: list[dict], exponents: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    ns = np.array([r["n"] for r in rows], float)
    fig, (ax_t, ax_c) = plt.subplots(1, 2, figsize=(12, 5))
    labels = {"derive": "derive", "c": "emit C", "numpy": "emit NumPy",
              "casadi": "emit CasADi", "latex": "emit LaTeX", "ops_jsharp": "ops of J#",
              "ops_dfdq": "ops of df/dq", "tracemalloc_mib": "memory peak (MiB)"}
    for ax, stages in ((ax_t, TIMED), (ax_c, ("ops_jsharp", "ops_dfdq", "tracemalloc_mib"))):
        for stage in stages:
            if stage not in rows[0]:
                continue
            e = exponents[stage]
            ax.loglog(ns, [r[stage] for r in rows], "o-", ms=4,
                      label=f"{labels[stage]}: n^{e['all']:.2f} (n>={UPPER_FROM}: "
                            f"n^{e['upper']:.2f})")
    # reference slopes from the lowest first point: linear and quadratic
    t0 = min(rows[0][s] for s in TIMED)
    ax_t.loglog(ns, t0 * (ns / ns[0]), "k:", lw=1, label="n^1")
    ax_t.loglog(ns, t0 * (ns / ns[0]) ** 2, "k--", lw=1, label="n^2")
    for ax in (ax_t, ax_c):
        ax.set_xlabel("wheels n")
        ax.xaxis.set_major_locator(FixedLocator([3, 4, 5, 6, 8, 10, 12, 16]))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    ax_t.set_ylabel("seconds (best of repeats)")
    ax_t.set_title("derivation and emission time")
    ax_c.set_ylabel("operations after CSE / MiB")
    ax_c.set_title("C operation counts and memory peak")
    fig.suptitle("symkin scaling: n-omniwheel robot, every wheel misaligned (fitted growth "
                 "exponents in the legend)\nn = 5, 10, 15, 16: the constants cos(2 pi k / n) are "
                 "(nested) radicals, longer than the other n's")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--memory", type=int, metavar="N",
                        help="print the memory peak of the N-wheel robot as JSON")
    args = parser.parse_args(argv)
    if args.memory is not None:
        print(json.dumps(memory_peak(args.memory)))
        return 0
    result = study()
    for row in result["rows"]:
        print(row)
    print(json.dumps(result["exponents"], indent=1))
    print(result["latex_stress"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
