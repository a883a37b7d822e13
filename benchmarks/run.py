"""`make bench`: derivation and emission times, operation counts, NumPy evaluation speed,
SymForce measured side by side, the scaling study.

``python -m benchmarks.run --only persample,c,mc`` runs some parts alone (SECTIONS; printed,
and written to ``--results PATH`` if given).

All ratios are measured in this one run (the machine is small and noisy: compare ratios,
not absolute times). Timings are the best of several repeats. Every table is printed and
recorded; at the end the record is written to benchmarks/results.md (``RESULTS``: a list of
(title, header, rows) in the order printed, then ``write_results``).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.core.cache import clear_cache

from benchmarks.machine import machine_facts
from symkin import derive, list_presets, load_robot
from symkin.files import write_files
from symkin.printing.steps import lowered_functions
from symkin.runtime import load_module
from symkin.targets import latex as latex_target
from symkin.targets import numpy as numpy_target

BATCH = 100_000
RESULTS_MD = Path(__file__).resolve().parent / "results.md"
# every table printed, in order: (title, header, rows); write_results renders it
RESULTS: list[tuple[str, list[str], list[list[str]]]] = []
# issue 11's targets as they are measured: (what, limit, ratio, why when missed)
TARGETS: list[tuple[str, str, float, str]] = []


def clear_caches() -> None:
    """SymPy's expression cache and symkin's memo tables (symkin.derivation.simplify)."""
    from symkin.derivation import simplify

    clear_cache()
    for obj in vars(simplify).values():
        if callable(getattr(obj, "cache_clear", None)):
            obj.cache_clear()


def best(fn, repeat: int = 3) -> float:
    """Best of ``repeat`` cold runs (SymPy's cache and symkin's memo tables cleared before
    each)."""
    times = []
    for _ in range(repeat):
        clear_caches()
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def per_call(fn, number: int = 20, repeat: int = 5) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def table(title: str, header: list[str], rows: list[list[str]]) -> None:
    """Print a table and record it for results.md."""
    rows = [[str(c) for c in r] for r in rows]
    RESULTS.append((title, list(header), rows))
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    print(f"\n{title}")
    print("  ".join(h.rjust(w) if i else h.ljust(w)
                    for i, (h, w) in enumerate(zip(header, widths))))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print("  ".join(str(c).rjust(w) if i else str(c).ljust(w)
                        for i, (c, w) in enumerate(zip(row, widths))))


def best_render(robot, render, repeat: int = 3) -> float:
    """Best of ``repeat`` renderings, each of a model derived just before it (untimed) from
    cleared caches: the model memoises its lowered functions, so rendering the same model
    again would time the templates only."""
    times = []
    for _ in range(repeat):
        clear_caches()
        model = derive(robot)
        start = time.perf_counter()
        render(model)
        times.append(time.perf_counter() - start)
    return min(times)


def derivation_table() -> None:
    rows, functions = [], []  # functions: every preset's, in the order they first appear
    for name in list_presets():
        robot = load_robot(name)
        t_derive = best(lambda r=robot: derive(r))
        t_numpy = best_render(robot, numpy_target.render)
        t_latex = best_render(robot, latex_target.render, repeat=1)
        ops = {fn.spec.name: str(fn.ops) for fn in lowered_functions(derive(robot))}
        functions += [f for f in ops if f not in functions]
        rows.append(([name, f"{t_derive:.3f}", f"{t_numpy:.3f}", f"{t_derive + t_numpy:.3f}",
                      f"{t_latex:.2f}"], ops))
    # a function a preset does not have (wheel_angles without coupled steering): "-"
    table("Derivation and emission per preset (s; best of 3 cold runs, each emission of a "
          "freshly derived model) and CSE operation counts",
          ["robot", "derive", "numpy", "derive+numpy", "latex", *functions],
          [cells + [ops.get(f, "-") for f in functions] for cells, ops in rows])


def cold_table() -> None:
    """``symkin derive ROBOT --emit all`` in a fresh process per preset (imports included):
    what a user waits for. Best of 3."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in list_presets():
            times = []
            for _ in range(3):
                start = time.perf_counter()
                subprocess.run([sys.executable, "-m", "symkin", "derive", name, "--emit", "all",
                                "--out", tmp, "--quiet"], check=True, capture_output=True)
                times.append(time.perf_counter() - start)
            rows.append([name, f"{min(times):.2f}"])
    table("Cold start: symkin derive ROBOT --emit all in a new process (s, best of 3)",
          ["robot", "seconds"], rows)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def write_results(path: Path = RESULTS_MD, facts: dict[str, str] | None = None) -> Path:
    """Every recorded table as Markdown, under a header with the date and the machine."""
    facts = facts or machine_facts()
    lines = ["# symkin benchmarks: results", "",
             "Written by `make bench` (`python -m benchmarks.run`); every number below was "
             "measured in that one run. The machine is small and noisy: compare the ratios, "
             "not the absolute times.", ""]
    lines += [f"- {key}: {value}" for key, value in facts.items()]
    for title, header, rows in RESULTS:
        lines += ["", f"## {_cell(title)}", "",
                  "| " + " | ".join(_cell(h) for h in header) + " |",
                  "|" + "|".join(":---" if i == 0 else "---:" for i in range(len(header))) + "|"]
        lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _symforce_missing() -> str | None:
    try:
        import symforce  # noqa: F401
    except ImportError as exc:
        return f"SymForce is not installed ({exc}): pip install -e '.[bench]'"
    return None


def symforce_table() -> None:
    """SymForce measured in this run on the same eight functions of the misaligned mecanum:
    operation counts (both row forms), cold generation, compiled ns/call."""
    missing = _symforce_missing()
    if missing:
        table("SymForce comparison", ["skipped"], [[missing]])
        return
    from benchmarks import symforce_reference as ref
    from benchmarks.c_vs_casadi import CALLS, CFLAGS

    counts = ref.op_counts()
    rows = []
    for name, c in counts.items():
        rows.append([name, c["symkin"], c["symforce_symkin"], c["symforce_natural"],
                     f"{c['symkin'] / c['symforce_symkin']:.2f}",
                     f"{c['symkin'] / c['symforce_natural']:.2f}"])
    jsharp = counts["jacobian_fk"]
    TARGETS.append(("op count of the misaligned mecanum J#, symkin / SymForce (same rows)",
                    "<= 1.0", jsharp["symkin"] / jsharp["symforce_symkin"], ""))
    met = "met" if jsharp["symkin"] <= jsharp["symforce_symkin"] else (
        f"missed by {jsharp['symkin'] - jsharp['symforce_symkin']} ops")
    table("Misaligned mecanum, operations after CSE: symkin's C (operation_counts) vs "
          "SymForce's own count (\"Total ops\" in its generated C++), symkin's rows and the "
          f"natural rows; target J# (jacobian_fk) <= SymForce with the same rows: {met}",
          ["function", "symkin", "symforce, symkin rows", "symforce, natural rows",
           "ratio (same rows)", "ratio (natural)"], rows)

    cold = ref.cold_generation(repeat=5)
    base = cold["symforce (symkin rows), C++"]
    target = cold["symkin --emit c,numpy,latex"] / base
    TARGETS.append(("cold derive mecanum --emit c,numpy,latex / SymForce's cold generation "
                    "(paired whole processes)", "<= 1.0", target, ""))
    rows = [[label, f"{t:.2f}", f"{t / base:.2f}"] for label, t in cold.items()]
    table("Cold generation, whole process (s, best of 5, the commands alternating): SymForce "
          "importing itself, building the eight functions and generating C++, vs symkin "
          "derive mecanum; ratio to SymForce (symkin rows); target symkin --emit "
          f"c,numpy,latex <= 1.0x: {'met' if target <= 1.0 else f'missed, {target:.2f}x'}",
          ["process", "seconds", "ratio"], rows)

    rows = []
    for r in ref.c_comparison():
        for real in ("double", "float"):
            ns = {impl: r[f"{impl}_ns_{real}"] for impl in ref.C_IMPLEMENTATIONS}
            worst = max(r[f"{impl}_diff_{real}"] for impl in ref.C_IMPLEMENTATIONS)
            tolerance = 1e-12 if real == "double" else 1e-5
            assert worst < tolerance, f"{r['function']} ({real}): implementations disagree"
            rows.append([r["function"], real, *(f"{ns[i]:.1f}" for i in ref.C_IMPLEMENTATIONS),
                         *(f"{ns['symkin'] / ns[i]:.2f}" for i in ref.C_IMPLEMENTATIONS[1:]),
                         f"{worst:.1e}"])
    table(f"C, misaligned mecanum: ns/call (-O2 as in CFLAGS {' '.join(CFLAGS)}; C++17 for "
          f"SymForce's templates), {CALLS:,} calls over random inputs; each implementation in "
          "its own translation unit behind one call; CasADi's C from symkin's staged graph; "
          "ratio = symkin / other (< 1: symkin faster); max rel. difference to symkin's C",
          ["function", "real", "symkin", "casadi", "symforce (symkin rows)",
           "symforce (natural)", "vs casadi", "vs symforce (symkin rows)",
           "vs symforce (natural)", "max diff"], rows)


def scaling_table() -> None:
    """The n-omniwheel scaling study (benchmarks/scaling.py): a few minutes."""
    from benchmarks import scaling

    result = scaling.study()
    rows = []
    for r in result["rows"]:
        rows.append([r["n"], *(f"{r[s]:.3f}" for s in scaling.TIMED), r["ops_jsharp"],
                     r["ops_dfdq"], f"{r['tracemalloc_mib']:.1f}", f"{r['hwm_mib']:.0f}"])
    table("Scaling: n-omniwheel robot (wheels evenly on a circle, every wheel misaligned): "
          "derivation and emission per target (s, best of 2, caches cleared), C operation "
          "counts, memory peak of derive + all four targets (tracemalloc, MiB; the process's "
          "peak resident memory VmHWM, imports included, MiB)",
          ["n", "derive", "c", "numpy", "casadi", "latex", "ops J#", "ops dfdq",
           "peak MiB", "VmHWM MiB"], rows)
    rows = []
    for stage, e in result["exponents"].items():
        verdict = ""
        if stage in scaling.TIMED:
            worst = max(e["all"], e["upper"])
            verdict = "met" if worst <= 2.0 else f"missed ({worst:.2f})"
            TARGETS.append((f"growth exponent of {stage} in the number of wheels, n <= 16 "
                            "(worst of both fits)", "<= 2", worst, ""))
        rows.append([stage, f"{e['all']:.2f}", f"{e['upper']:.2f}", verdict])
    table(f"Scaling: growth exponents (least-squares slope of log cost vs log n), n = 3..16 and "
          f"n = {result['upper_from']}..16; target for derivation and emission <= 2 "
          f"(plot: {Path(result['png']).name})",
          ["stage", "n = 3..16", f"n = {result['upper_from']}..16", "target <= 2"], rows)
    stress = result["latex_stress"]
    table(f"Scaling: the LaTeX of the {stress['n']}-wheel robot (tests' omni40), s, best of 2, "
          "caches cleared; issue 22's goal: under 1 s CPU on a quiet machine",
          ["n", "latex (wall)", "latex (CPU)"],
          [[stress["n"], f"{stress['latex']:.3f}", f"{stress['latex_cpu']:.3f}"]])


def hand_fk(u, L=0.2, W=0.225):
    """The paper's eq. (93) typed by hand: what a user would write without symkin."""
    k = L + W
    u1, u2, u3, u4 = u[..., 0], u[..., 1], u[..., 2], u[..., 3]
    return np.stack([(u1 + u2 + u3 + u4) / 4, (-u1 + u2 + u3 - u4) / 4,
                     (-u1 + u2 - u3 + u4) / (4 * k)], axis=-1)


def numpy_table() -> None:
    model = derive(load_robot("mecanum"))
    folder = Path(tempfile.mkdtemp(prefix="symkin-bench-"))
    (path,) = write_files(folder, numpy_target.render(model))
    mod = load_module(path)
    rng = np.random.default_rng(0)
    u = rng.normal(size=(BATCH, 4))
    pose = rng.normal(size=(BATCH, 3))
    misaligned = {"delta_front_left": 0.01, "delta_front_right": -0.02,
                  "delta_rear_left": 0.015, "delta_rear_right": 0.005}
    per_sample_deltas = {k: rng.uniform(-0.03, 0.03, BATCH) for k in misaligned}

    # lambdify (SymPy's own route) on the same misaligned model, with CSE
    params = [p.symbol for p in model.robot.parameters]
    expr = model.fk.expanded()
    t0 = time.perf_counter()
    lam = sp.lambdify([list(model.speeds), params], list(expr), modules="numpy", cse=True)
    t_lambdify_build = time.perf_counter() - t0
    values = [mod.DEFAULT_PARAMS[p.name] if p.name not in misaligned else misaligned[p.name]
              for p in model.robot.parameters]
    cols = [u[:, i] for i in range(4)]

    def lambdified():
        return np.stack(np.broadcast_arrays(*lam(cols, values)), axis=-1)

    assert np.allclose(lambdified(), mod.fk_local(u, misaligned), atol=1e-12)
    assert np.allclose(hand_fk(u), mod.fk_local(u), atol=1e-12)
    t_hand = per_call(lambda: hand_fk(u))
    cases = [
        ("hand-written eq. (93), nominal", t_hand),
        ("symkin fk_local, misaligned (scalar params)",
         per_call(lambda: mod.fk_local(u, misaligned))),
        ("symkin fk_local, per-sample misalignments",
         per_call(lambda: mod.fk_local(u, per_sample_deltas), number=5)),
        ("lambdify(cse=True), misaligned (scalar params)", per_call(lambdified, number=5)),
        ("symkin ik_local, misaligned", per_call(lambda: mod.ik_local(pose, misaligned))),
        ("symkin fk_global, misaligned", per_call(lambda: mod.fk_global(pose, u, misaligned))),
        ("symkin dfdu, misaligned", per_call(lambda: mod.dfdu(pose, u, misaligned))),
    ]
    rows = [[name, f"{t * 1e3:.3f}", f"{t / BATCH * 1e9:.1f}", f"{t / t_hand:.2f}"]
            for name, t in cases]
    table(f"Mecanum NumPy evaluation, batch of {BATCH:,} (ratio to the hand-written nominal "
          f"form; lambdify build {t_lambdify_build:.2f} s)",
          ["function", "ms/call", "ns/sample", "ratio"], rows)


def casadi_table() -> None:
    import casadi as ca

    from symkin.targets import casadi as casadi_target

    model = derive(load_robot("mecanum"))
    folder = Path(tempfile.mkdtemp(prefix="symkin-bench-casadi-"))
    (np_path,) = write_files(folder, numpy_target.render(model))
    (ca_path,) = write_files(folder, casadi_target.render(model))
    mod, cmod = load_module(np_path), load_module(ca_path)
    rng = np.random.default_rng(0)
    pose, u = rng.normal(size=(BATCH, 3)), rng.normal(size=(BATCH, 4))
    misaligned = {"delta_front_left": 0.01, "delta_rear_right": -0.02}
    pv = cmod.params_vector(misaligned)
    rows = []
    for name in ("fk_global", "dfdu"):
        np_fn, ca_fn = getattr(mod, name), getattr(cmod, name)
        mapped = ca_fn.map(BATCH, "serial")
        pose_t, u_t, pv_rep = ca.DM(pose.T), ca.DM(u.T), ca.repmat(pv, 1, BATCH)
        out = np.array(mapped(pose_t, u_t, pv_rep))
        ref = np_fn(pose, u, misaligned)
        assert np.allclose(out.T.reshape(ref.shape) if name == "fk_global" else
                           out.reshape(3, BATCH, 4).transpose(1, 0, 2), ref, atol=1e-12)
        t_np = per_call(lambda f=np_fn: f(pose, u, misaligned), number=5)
        t_map = per_call(lambda m=mapped, a=pose_t, b=u_t, c=pv_rep: m(a, b, c), number=3,
                         repeat=3)
        t_np1 = per_call(lambda f=np_fn: f(pose[0], u[0], misaligned), number=2000)
        t_ca1 = per_call(lambda f=ca_fn: f(pose[0], u[0], pv), number=2000)
        rows.append([name, f"{t_np * 1e3:.2f}", f"{t_map * 1e3:.2f}", f"{t_map / t_np:.2f}",
                     f"{t_np1 * 1e6:.1f}", f"{t_ca1 * 1e6:.1f}", f"{t_ca1 / t_np1:.2f}"])
    table(f"Mecanum, NumPy module vs CasADi functions (SX): batch of {BATCH:,} "
          "(CasADi Function.map) and one sample",
          ["function", "numpy ms", "casadi map ms", "ratio", "numpy 1 call us",
           "casadi 1 call us", "ratio"], rows)


def simulation_table() -> None:
    from symkin.sim import study
    from symkin.sim.integrators import integrate
    from symkin.sim.trajectories import circle

    steps, batch, loop_rollouts = 100, 10_000, 40
    rows = []
    for name in ("diffdrive", "mecanum"):
        model = derive(load_robot(name))
        folder = Path(tempfile.mkdtemp(prefix="symkin-bench-sim-"))
        (path,) = write_files(folder, numpy_target.render(model))
        mod = load_module(path)
        trajectory = circle(duration=10.0)
        commands = study.open_loop_commands(mod, trajectory, {})
        deltas = study.misalignment_draws(model, np.radians(1.0), batch, seed=0)
        dt = trajectory.duration / steps

        def batched(mod=mod, commands=commands, dt=dt, deltas=deltas):
            return integrate(mod, np.zeros(3), commands, dt, 10.0, "euler", deltas)

        def python_loop(mod=mod, commands=commands, dt=dt, deltas=deltas):
            finals = []
            for i in range(loop_rollouts):
                p = {k: float(v[i]) for k, v in deltas.items()}
                q = np.zeros(3)
                for k in range(steps):
                    q = q + dt * mod.fk_global(q, commands(k * dt), p)
                finals.append(q)
            return finals

        t_batch = best(batched, repeat=3)
        t_loop = best(python_loop, repeat=2)
        rate_batch = batch * steps / t_batch
        rate_loop = loop_rollouts * steps / t_loop
        rows.append([name, f"{rate_batch:,.0f}", f"{rate_loop:,.0f}",
                     f"{rate_batch / rate_loop:.0f}"])
    table(f"Simulation throughput, Euler on the circle with per-robot misalignments "
          f"(robot-steps per second): one batched computation of {batch:,} rollouts vs a "
          f"plain Python loop over rollouts and steps",
          ["robot", "batched", "python loop", "speed-up"], rows)


def physics_table() -> None:
    """MuJoCo: simulated seconds per wall second of the paper's trajectories (one core)."""
    from symkin.physics import engine
    from symkin.sim import study
    from symkin.sim.trajectories import circle, lemniscate

    rows = []
    for name in ("diffdrive", "ackermann", "omni3", "mecanum"):
        model = derive(load_robot(name))
        folder = Path(tempfile.mkdtemp(prefix="symkin-bench-physics-"))
        (path,) = write_files(folder, numpy_target.render(model))
        mod = load_module(path)
        sim = engine.Simulator(model)
        cells = [name, f"{sim.timestep * 1000:g}", str(sim.mj.ngeom)]
        for trajectory in (circle(), lemniscate()):
            seconds = best(lambda m=model, mod=mod, tr=trajectory: study.run_trajectory_in(
                engine.Simulator, m, mod, tr), repeat=2)
            cells += [f"{seconds:.2f}", f"{trajectory.duration / seconds:.0f}"]
        rows.append(cells)
    table(f"Physics (MuJoCo {engine.mujoco_version()}), open-loop trajectories: wall time "
          "and simulated seconds per wall second",
          ["robot", "step ms", "geoms", "circle s", "x realtime", "lemniscate s",
           "x realtime"], rows)


PHYSICS_SAMPLES = 16  # physics Monte Carlo samples per measurement


def physics_samples_table() -> None:
    """The physics Monte Carlo on dask.distributed: samples per second on a local cluster of
    one and of two workers, against the same runs in a plain loop in this process."""
    import math
    import time

    from symkin.physics import engine
    from symkin.runtime import numpy_module
    from symkin.sim import study
    from symkin.sim.trajectories import circle
    from symkin.sweep import cluster, tolerance

    model = derive(load_robot("diffdrive"))
    mod = numpy_module(model, None)
    spread, n = math.radians(1.0), PHYSICS_SAMPLES
    start = time.perf_counter()
    for i in range(n):
        study.run_trajectory_in(engine.Simulator, model, mod, circle(), 0.01,
                                tolerance.sample_misalignments(model, spread, 0, i), {})
    rates = {"loop": n / (time.perf_counter() - start)}
    for workers in (1, 2):
        with cluster.open_cluster(workers=workers) as client:
            # every worker derives its module once: warm them up, then time
            tolerance.physics_monte_carlo(client, model, spread, 2 * workers, 1, circle())
            start = time.perf_counter()
            tolerance.physics_monte_carlo(client, model, spread, n, 0, circle())
            rates[workers] = n / (time.perf_counter() - start)
    rows = [["plain loop, this process", f"{rates['loop']:.2f}", "1.00"]]
    rows += [[f"dask, {w} worker{'s' * (w > 1)}", f"{rates[w]:.2f}",
              f"{rates[w] / rates['loop']:.2f}"] for w in (1, 2)]
    table(f"Physics Monte Carlo on dask.distributed: {n} misaligned diffdrive robots on the "
          "circle in MuJoCo (samples per second; ratio to the plain loop, one run)",
          ["engine", "samples/s", "ratio"], rows)


def c_table() -> None:
    """symkin's C against CasADi's (every function of every preset, double and float, direct
    and prepared) and against today's header: benchmarks/c_vs_casadi.py."""
    from benchmarks.c_vs_casadi import c_tables

    c_tables(table, TARGETS)


def persample_table() -> None:
    """NumPy with per-sample misalignments against lambdify and a hand-written form:
    benchmarks/persample.py."""
    from benchmarks.persample import persample_table as measure

    measure(table, TARGETS)


def monte_carlo_table() -> None:
    """Kinematic Monte Carlo rollouts per second against issue 28's baseline:
    benchmarks/monte_carlo.py."""
    from benchmarks.monte_carlo import mc_table

    mc_table(table, TARGETS)


_PREPARED_PER_SAMPLE = "symkin fk_global, prepare(per-sample misalignments)"


def prepared_numpy_table() -> None:
    from benchmarks import prepared

    result = prepared.numpy_rows()
    ns = result["ns"]
    hand = ns["hand-written eq. (93) rotated, nominal"]
    lam = ns["lambdify(cse=True), per-sample misalignments"]
    floor = ns[prepared.TRIG_IN_PLACE]
    chosen = "symkin fk_global, prepare(nominal)"
    ours = ns[chosen]
    rows = [[name, f"{v:.1f}", f"{v / hand:.2f}", f"{v / lam:.2f}", f"{v / floor:.2f}",
             *((f"<= {prepared.FLOOR_GOAL}", "met" if v / floor <= prepared.FLOOR_GOAL
                else "missed") if name == chosen else ("", ""))] for name, v in ns.items()]
    table(f"NumPy, mecanum fk_global at a batch of {result['batch']:,}: ns/sample (best of "
          "rounds, the implementations alternating); ratios to the hand-written nominal form, "
          "to lambdify(cse=True) with per-sample misalignments and to the trigonometric floor "
          "(np.cos and np.sin of the same theta, in place); issue 28's goal: prepare(nominal) "
          f"<= {prepared.FLOOR_GOAL}x the floor",
          ["implementation", "ns/sample", "vs hand-written", "vs lambdify", "vs floor", "goal",
           "met"], rows)
    TARGETS.append((f"NumPy prepared fk_global at {result['batch']:,} / the trigonometric floor "
                    "(np.cos and np.sin of theta in place)", f"<= {prepared.FLOOR_GOAL}",
                    ours / floor,
                    f"the floor allocating its two outputs is {ns[prepared.TRIG] / floor:.2f}x "
                    "the floor in place; the rest is the 3 x 4 product (one tensordot), the "
                    "rotation's four products and two sums (a new array each) and the stack of "
                    "the output"))
    trig = ns[prepared.TRIG] / hand
    TARGETS.append((
        "NumPy fk_global, prepare(nominal) / hand-written nominal closed form", "<= 0.5",
        ours / hand,
        f"np.cos and np.sin of theta alone take {trig:.2f}x the hand-written form's time; both "
        "compute them per sample, so no implementation gets below that floor plus the 3 x 4 "
        "product and the output (the prepared fk_local, without the rotation, is one BLAS "
        "product)"))
    TARGETS.append((
        "NumPy fk_global, per-sample misalignments / lambdify(cse=True)", "<= 1.0",
        ns["symkin fk_global, per-sample misalignments"] / lam,
        "the same expression graph (no per-sample matrix is assembled); the difference is what "
        "the module checks and lambdify does not: every per-sample parameter array tested "
        "for finite values, the result tested for the SingularWarning; prepare() on the same "
        f"per-sample parameters is {ns[_PREPARED_PER_SAMPLE] / lam:.2f}x lambdify"))


def prepared_casadi_table() -> None:
    from benchmarks import prepared

    table("CasADi, mecanum: the direct Function and its _prepared variant (what an MPC with "
          "fixed parameters evaluates at each shooting node): instructions, us per call, and "
          "ns per sample of map over 10,000",
          ["function", "instructions", "prepared", "us/call", "prepared", "ratio",
           "map ns/sample", "prepared", "ratio"], prepared.casadi_rows())


def targets_table() -> None:
    """Every target (issues 11, 13 and 28) with the ratio this run measured; a limit reads
    "<= x" (a ratio at most x) or ">= x" (at least x)."""
    rows = []
    for what, target, value, why in TARGETS:
        limit = float(target.split()[-1])
        at_least = target.startswith(">=")
        met = value >= limit if at_least else value <= limit
        short = limit / value if at_least else value / limit
        verdict = "met" if met else f"missed by {short:.2f}x"
        rows.append([what, target, f"{value:.2f}", verdict, "" if met else why])
    table("Targets (issues 11, 13 and 28), each a ratio measured in this run; where one is "
          "missed, why",
          ["target", "limit", "ratio", "verdict", "why"], rows)


def calibration_tables() -> None:
    """The calibration's speed and fits: benchmarks/calibration.py."""
    from benchmarks import calibration

    calibration.speed_table(table, TARGETS)
    calibration.fits_table(table)


# every part of the run, in the order results.md lists them (``--only`` picks some)
SECTIONS = {"derivation": derivation_table, "cold": cold_table, "symforce": symforce_table,
            "numpy": numpy_table, "persample": persample_table, "casadi": casadi_table,
            "simulation": simulation_table, "mc": monte_carlo_table, "physics": physics_table,
            "physics_samples": physics_samples_table, "c": c_table,
            "prepared": prepared_numpy_table, "prepared_casadi": prepared_casadi_table,
            "scaling": scaling_table, "calibration": calibration_tables}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.run",
        description="make bench: every benchmark, its tables written to benchmarks/results.md")
    parser.add_argument("--only", type=lambda text: text.split(","), metavar="A,B,...",
                        help=f"run only these parts, of: {', '.join(SECTIONS)} (the targets "
                        "table of what they measured follows)")
    parser.add_argument("--results", type=Path, metavar="PATH",
                        help="write the tables there (default: benchmarks/results.md for a "
                        "whole run, nowhere with --only)")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.only or ()) - set(SECTIONS))
    if unknown:
        parser.error(f"unknown part(s) {', '.join(unknown)}; known: {', '.join(SECTIONS)}")
    facts = machine_facts()
    print("symkin benchmarks (" + ", ".join(f"{k} {v}" for k, v in facts.items()) + ")")
    for name, section in SECTIONS.items():
        if args.only is None or name in args.only:
            section()
    if TARGETS:
        targets_table()
    results = args.results or (RESULTS_MD if args.only is None else None)
    if results is not None:
        print(f"\nresults: {write_results(results, facts)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
