"""symkin's C against the C that CasADi generates for the same functions, timed in one program.

For every preset, every function of its header (``function_specs`` and ``euler_step``), in
double and in float, one timing program times, in rounds alternating between them:

* ``symkin``: ``<robot>_<function>`` of the header (the parameters read at every call);
* ``casadi``: CasADi's C of the same rows: the model's own staged expression graph (our named
  terms, the most favourable starting point) with CasADi's CSE, by ``casadi.CodeGenerator``;
* ``symkin prepared``: ``<robot>_<function>_prepared`` with the values ``<robot>_prepare``
  computed once per parameter set (untimed: parameters are constant between control ticks);
* ``casadi prepared``: CasADi's C of the same prepared rows (the CasADi target's
  ``<function>_prepared`` Function, with CasADi's CSE) with the CasADi target's prepared vector;
* for the mecanum, ``baseline``: the same function of benchmarks/baseline/mecanum.h (the header
  of commit a642d81, issue 28's "today's header"), and for its fk_local ``hand-written``: the
  rows [c_i, s_i, x_i s_i - y_i c_i] (c_i, s_i: cos and sin of gamma_i + delta_i over
  cos gamma_i) and xi = adj(J^T J) (J^T u) / det(J^T J), J# never formed.

Every implementation is compiled in its own translation unit with the same flags and called
through one non-inlined call taking the parameter set's index, so no call is inlined into the
timing loop. Before timing, every implementation's output is compared with symkin's on all
parameter sets, and (double) symkin's on the first few with the model evaluated with 30 digits.
"""

from __future__ import annotations

import math
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.functions import function_specs
from symkin.printing.spec import FunctionSpec
from symkin.runtime import casadi_module
from symkin.targets import c as c_target
from symkin.verify.reference import call_args, draw_samples, reference_output, relative_error

CFLAGS = ["-O2", "-std=c99"]
SETS = 256
CALLS = 200_000
ROUNDS = 10
WARM_UP = 0.2  # s of busy loop before the first measurement
CHECKED_SETS = 4  # checked against the 30-digit model (double)
AGREEMENT = {"double": 1e-12, "float": 1e-4}  # norm-wise relative, to symkin's output
BASELINE = Path(__file__).resolve().parent / "baseline" / "mecanum.h"
# the frozen header's mecanum_params_t fields
BASELINE_PARAMS = ("r", "L", "W", "delta_front_left", "delta_front_right", "delta_rear_left",
                   "delta_rear_right")
IMPLEMENTATIONS = ("symkin", "casadi", "symkin prepared", "casadi prepared", "baseline",
                   "hand-written")
_ARITHMETIC_EXCLUDED = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}


def to_casadi(expr: sp.Expr, env: dict, cache: dict) -> ca.SX:
    """A SymPy expression as CasADi SX over ``env`` (symbol -> SX)."""
    if expr in env:
        return env[expr]
    if expr in cache:
        return cache[expr]
    args = [to_casadi(a, env, cache) for a in expr.args]
    if expr.is_Number or expr.is_NumberSymbol:
        out = ca.SX(float(expr))
    elif expr.is_Add:
        out = args[0]
        for a in args[1:]:
            out = out + a
    elif expr.is_Mul:
        out = args[0]
        for a in args[1:]:
            out = out * a
    elif expr.is_Pow:
        out = ca.sqrt(args[0]) if expr.exp == sp.Rational(1, 2) else args[0] ** args[1]
    elif isinstance(expr, sp.Heaviside):
        out = ca.if_else(args[0] >= 0, 1, 0)
    else:
        functions = {sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.atan: ca.atan,
                     sp.atan2: ca.atan2, sp.Abs: ca.fabs}
        out = functions[expr.func](*args)
    cache[expr] = out
    return out


def casadi_function(model: KinematicModel, spec: FunctionSpec) -> ca.Function:
    """``ca_<function>(arguments..., params)`` of the spec's rows (its model quantity)."""
    params = ca.SX.sym("params", len(model.robot.parameters))
    env = {p.symbol: params[i] for i, p in enumerate(model.robot.parameters)}
    inputs = []
    for arg in spec.arguments:
        sym = ca.SX.sym(arg.name, arg.size)
        inputs.append(sym)
        env.update({c: sym[i] for i, c in enumerate(arg.components)})
    cache: dict = {}
    for term in spec.reference.terms:
        env[term.symbol] = to_casadi(term.expr, env, cache)
    entries = [to_casadi(e, env, cache) for e in spec.reference.value]  # row-major
    out = ca.cse(ca.vertcat(*entries))
    return ca.Function(f"ca_{spec.name}", [*inputs, params], [out])


def _euler_step(fk_global: ca.Function, name: str) -> ca.Function:
    """pose + dt f(pose, u, values) as ``name(pose, u, dt, values)``."""
    pose, u, values = (ca.SX.sym(n, fk_global.size1_in(k)) for k, n in
                       enumerate(("pose", "u", "values")))
    dt = ca.SX.sym("dt")
    return ca.Function(name, [pose, u, dt, values],
                       [ca.cse(pose + dt * fk_global(pose, u, values))])


def _prepared_function(cmod, name: str) -> ca.Function:
    """``ca_<name>_prepared``: the CasADi target's ``<name>_prepared`` with CasADi's CSE, its
    matrix output row-major (CasADi's own order is column-major) as the header's, and the
    prepared vector its last input (the target puts it first in the matrix functions)."""
    plain = ca.Function(cmod.functions("SX")[f"{name}_prepared"])
    inputs = plain.sx_in()
    last = plain.index_in("prepared")
    order = [*(k for k in range(len(inputs)) if k != last), last]
    return ca.Function(f"ca_{name}_prepared", [inputs[k] for k in order],
                       [ca.cse(ca.vec(e.T)) for e in plain.call(inputs)])


def casadi_ops(fn: ca.Function) -> int:
    return sum(1 for k in range(fn.n_instructions())
               if fn.instruction_id(k) not in _ARITHMETIC_EXCLUDED)


@dataclass(frozen=True)
class Timed:
    """One function of the timing program: its argument sizes (C order), its output size and
    the argument values at every parameter set, ``values[set][argument]``."""

    name: str
    sizes: tuple[int, ...]
    out: int
    values: tuple[tuple[np.ndarray, ...], ...]


def _timed(spec: FunctionSpec, samples: list) -> Timed:
    return Timed(spec.name, tuple(a.size for a in spec.arguments),
                 math.prod(spec.output.shape),
                 tuple(tuple(call_args(spec, s)) for s in samples))


def _euler_timed(fk_global: FunctionSpec, samples: list) -> Timed:
    """euler_step(pose, u, dt): fk_global's arguments and a time step in [0, 0.1] s."""
    rng = np.random.default_rng(7)
    base = _timed(fk_global, samples)
    return Timed("euler_step", base.sizes + (1,), 3,
                 tuple(v + (rng.uniform(0.0, 0.1, 1),) for v in base.values))


def _arrays(timed: Timed, real: str) -> list[str]:
    """C arrays ``<function>_a<k>[sets][size]`` of each argument's value at every set."""
    lines = []
    for k, size in enumerate(timed.sizes):
        rows = ", ".join("{" + ", ".join(format(float(v), ".17g") for v in values[k]) + "}"
                         for values in timed.values)
        lines.append(f"static const {real} {timed.name}_a{k}[{len(timed.values)}][{size}] = "
                     f"{{{rows}}};")
    return lines


def argument_arrays(spec: FunctionSpec, samples: list, real: str) -> list[str]:
    """C arrays ``<function>_a<k>[sets][size]`` of each argument's value at every sample."""
    return _arrays(_timed(spec, samples), real)


def _matrix(name: str, rows: list[list[float]], real: str) -> str:
    body = ", ".join("{" + ", ".join(format(float(v), ".17g") for v in r) + "}" for r in rows)
    return f"static const {real} {name}[{len(rows)}][{len(rows[0])}] = {{{body}}};"


def _signature(timed: Timed, real: str) -> str:
    return "".join(f", const {real} *a{k}" for k in range(len(timed.sizes)))


def _wrappers(prefix: str, robot: str, params: tuple[str, ...], columns: list[int],
              timed: list[Timed], real: str, prepared: bool) -> str:
    """The translation unit of one header's functions: ``<prefix>_init(P)`` fills its own
    parameter sets (and prepared values), ``<prefix>_<function>(set, arguments..., out)``
    calls the header's function on set ``set``."""
    lines = [f'#include "{robot}.h"' if prefix != "base" else '#include "baseline/mecanum.h"',
             f"static {robot}_params_t ps[{SETS}];"]
    if prepared:
        lines.append(f"static {robot}_prepared_t pps[{SETS}];")
    lines += [f"int {prefix}_init(const {real} (*P)[{max(len(columns), 1)}]) {{",
              f"    int i; for (i = 0; i < {SETS}; ++i) {{"]
    lines += [f"        ps[i].{name} = P[i][{j}];" for name, j in zip(params, columns)]
    if prepared:
        lines.append(f"        if ({robot}_prepare(&ps[i], &pps[i]) != 0) return 1;")
    lines += ["    }", "    return 0;", "}"]
    variants = [("", "ps")] + ([("_prepared", "pps")] if prepared else [])
    for t in timed:
        n = len(t.sizes)
        for suffix, sets in variants:
            head = (f"int {prefix}_{t.name}{suffix}(int s{_signature(t, real)}, "
                    f"{real} *out) {{")
            if t.name == "euler_step":  # the pose in place: out starts as the given pose
                lines += [head, "    out[0] = a0[0]; out[1] = a0[1]; out[2] = a0[2];",
                          f"    return {robot}_euler_step{suffix}(&{sets}[s], out, a1, a2[0]);",
                          "}"]
            else:
                passed = "".join(f", a{k}" for k in range(n))
                lines += [head, f"    return {robot}_{t.name}{suffix}(&{sets}[s]{passed}, out);",
                          "}"]
    return "\n".join(lines) + "\n"


def _hand_written(params: list[str], real: str) -> str:
    """The mecanum's fk_local with per-call parameters written by hand (see the module's
    docstring): ``hand_fk_local(P, u, out)`` over symkin's parameter vector P."""
    from benchmarks.symforce_reference import WHEELS

    fn = "f" if real == "float" else ""
    index = {name: params.index(name) for name in params}
    lines = ["#include <math.h>",
             f"int hand_fk_local(const {real} *p, const {real} *u, {real} *out) {{",
             f"    const {real} L = p[{index['L']}], W = p[{index['W']}];",
             f"    {real} g00 = 0, g01 = 0, g02 = 0, g11 = 0, g12 = 0, g22 = 0;",
             f"    {real} b0 = 0, b1 = 0, b2 = 0;"]
    for i, (wheel, sx, sy, sgamma) in enumerate(WHEELS):
        # cos(gamma + delta) / cos(gamma) = cos(delta) - tan(gamma) sin(delta), tan = +-1
        sign = "-" if sgamma > 0 else "+"
        other = "+" if sgamma > 0 else "-"
        x, y = ("L" if sx > 0 else "-L"), ("W" if sy > 0 else "-W")
        lines += [
            f"    {{ const {real} sd = sin{fn}(p[{index['delta_' + wheel]}]), "
            f"cd = cos{fn}(p[{index['delta_' + wheel]}]);",
            f"      const {real} c = cd {sign} sd, s = sd {other} cd, j = ({x})*s - ({y})*c;",
            "      g00 += c*c; g01 += c*s; g02 += c*j; g11 += s*s; g12 += s*j; g22 += j*j;",
            f"      b0 += c*u[{i}]; b1 += s*u[{i}]; b2 += j*u[{i}]; }}"]
    lines += [
        f"    const {real} a00 = g11*g22 - g12*g12, a01 = g02*g12 - g01*g22, "
        "a02 = g01*g12 - g02*g11;",
        f"    const {real} a11 = g00*g22 - g02*g02, a12 = g01*g02 - g00*g12, "
        "a22 = g00*g11 - g01*g01;",
        f"    const {real} inv = 1 / (g00*a00 + g01*a01 + g02*a02);",
        f"    const {real} vx = (a00*b0 + a01*b1 + a02*b2)*inv, "
        "vy = (a01*b0 + a11*b1 + a12*b2)*inv,",
        "        w = (a02*b0 + a12*b1 + a22*b2)*inv;",
        "    if (!(isfinite(inv) && isfinite(vx) && isfinite(vy) && isfinite(w))) return -1;",
        "    out[0] = vx; out[1] = vy; out[2] = w;", "    return 0;", "}"]
    return "\n".join(lines) + "\n"


def _calls(timed: Timed, implementations: list[str]) -> dict[str, str]:
    """The C statement of each implementation's call on set ``s`` writing ``out``."""
    n = len(timed.sizes)
    a = "".join(f", {timed.name}_a{k}[s]" for k in range(n))

    def casadi(suffix: str, values: str) -> str:
        return ("{ " + "".join(f"arg[{k}] = {timed.name}_a{k}[s]; " for k in range(n))
                + f"arg[{n}] = {values}[s]; res[0] = out; "
                f"ca_{timed.name}{suffix}(arg, res, iw, w, 0); }}")

    every = {"symkin": f"sk_{timed.name}(s{a}, out);",
             "casadi": casadi("", "P"),
             "symkin prepared": f"sk_{timed.name}_prepared(s{a}, out);",
             "casadi prepared": casadi("_prepared", "PP"),
             "baseline": f"base_{timed.name}(s{a}, out);",
             "hand-written": f"hand_fk_local(P[s]{a}, out);"}
    return {impl: every[impl] for impl in implementations}


def _program(model: KinematicModel, samples: list, timed: list[Timed], real: str,
             pp: np.ndarray, implementations: dict[str, list[str]], work: tuple[int, int]
             ) -> str:
    """The C main: the parameter sets (``samples``' parameters; ``pp`` CasADi's prepared
    vectors of them), the arguments, the agreement pass and the timing rounds. It prints
    ``value <function> <set> <symkin's output...>`` (the first CHECKED_SETS sets symkin's C
    accepts), ``time <function> <implementation> <ns/call> <max relative difference to
    symkin's output>`` and ``skipped <function> <sets symkin's C refused>``."""
    params = [p.name for p in model.robot.parameters]
    lines = ["#define _POSIX_C_SOURCE 199309L", "#include <stdio.h>", "#include <math.h>",
             "#include <time.h>", '#include "casadi_funcs.h"',
             "static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);"
             " return (double)t.tv_sec * 1e9 + (double)t.tv_nsec; }",
             f"static {real} sink;",
             _matrix("P", [[s.params[p] for p in params] for s in samples], real),
             _matrix("PP", pp.tolist(), real),
             f"int sk_init(const {real} (*P)[{len(params)}]);",
             f"int base_init(const {real} (*P)[{len(params)}]);",
             f"int hand_fk_local(const {real} *p, const {real} *u, {real} *out);"]
    for t in timed:
        lines += _arrays(t, real)
        sig = f"(int s{_signature(t, real)}, {real} *out);"
        lines += [f"int sk_{t.name}{sig}", f"int sk_{t.name}_prepared{sig}",
                  f"int base_{t.name}{sig}"]
    lines += ["int main(void) {", f"    static casadi_real w[{work[0]}]; "
              f"static casadi_int iw[{work[1]}];",
              "    const casadi_real *arg[8]; casadi_real *res[1]; int i, r, k, s;",
              "    if (sk_init(P) != 0) return 1;"]
    if any("baseline" in impls for impls in implementations.values()):
        lines.append("    if (base_init(P) != 0) return 1;")
    # warm-up: let the core reach its steady clock before the first measurement
    lines.append("    { double t = now(); volatile double x = 0; "
                 f"while (now() - t < {WARM_UP * 1e9:.0f}.0) x += 1; }}")
    for t in timed:
        impls = implementations[t.name]
        calls = _calls(t, impls)
        count, size = len(impls), t.out
        lines += ["    {", f"        {real} out[{size}], ref[{size}]; double t0, e, scale;",
                  f"        double best[{count}], diff[{count}]; int skipped = 0, shown = 0;",
                  f"        for (k = 0; k < {count}; ++k) {{ best[k] = 1e300; diff[k] = 0; }}",
                  f"        for (s = 0; s < {SETS}; ++s) {{",
                  f"            for (r = 0; r < {size}; ++r) ref[r] = NAN;",
                  f"            sk_{t.name}(s" + "".join(f", {t.name}_a{k}[s]"
                                                       for k in range(len(t.sizes))) + ", ref);",
                  "            if (ref[0] != ref[0]) { ++skipped; continue; }  /* not written */",
                  f"            if (shown++ < {CHECKED_SETS}) {{ printf(\"value {t.name} %d\", s); "
                  f"for (r = 0; r < {size}; ++r) printf(\" %.17g\", (double)ref[r]); "
                  "printf(\"\\n\"); }",
                  "            scale = 1e-300;",
                  f"            for (r = 0; r < {size}; ++r) if (fabs((double)ref[r]) > scale) "
                  "scale = fabs((double)ref[r]);"]
        for k, impl in enumerate(impls):
            lines += [f"            for (r = 0; r < {size}; ++r) out[r] = NAN;",
                      f"            {calls[impl]}",
                      f"            for (r = 0; r < {size}; ++r) {{ e = fabs((double)out[r] - "
                      "(double)ref[r]) / scale;",
                      f"                if (!(e <= diff[{k}])) "
                      f"diff[{k}] = e == e ? e : INFINITY; }}"]
        lines += ["        }", f"        for (r = 0; r < {ROUNDS}; ++r) {{"]
        for k, impl in enumerate(impls):
            lines += ["            t0 = now();",
                      f"            for (i = 0; i < {CALLS // ROUNDS}; ++i) {{ s = i % {SETS}; "
                      f"{calls[impl]} sink += out[i % {size}]; }}",
                      f"            t0 = now() - t0; if (t0 < best[{k}]) best[{k}] = t0;"]
        lines += ["        }",
                  f"        for (k = 0; k < {count}; ++k) printf(\"time {t.name} %d %.2f %.3g\\n\","
                  f" k, best[k] / {CALLS // ROUNDS}.0, diff[k]);",
                  f"        printf(\"skipped {t.name} %d\\n\", skipped);", "    }"]
    lines += ["    (void)arg; (void)res;", '    printf("sink %g\\n", (double)sink);',
              "    return 0;", "}"]
    return "\n".join(lines) + "\n"


def _reference(model: KinematicModel, specs: dict[str, FunctionSpec], samples: list,
               timed: Timed, s: int) -> np.ndarray:
    """The 30-digit model value of ``timed`` at set ``s`` (euler_step: pose + dt f)."""
    if timed.name == "euler_step":
        pose, _, dt = timed.values[s]
        return pose + dt[0] * reference_output(model, specs["fk_global"], samples[s])
    return reference_output(model, specs[timed.name], samples[s]).ravel()


def compare(model: KinematicModel, reals: tuple[str, ...] = ("double", "float")) -> list[dict]:
    """Per function: ns/call and the agreement with symkin's C of every implementation
    (``ns[impl, real]``, ``diff[impl, real]``; IMPLEMENTATIONS, those the robot has), the
    worst error of symkin's double against the 30-digit model on CHECKED_SETS sets
    (``check``; timing programs in each precision of ``reals``), the number of sets symkin's
    C refuses (``refused``: a steering angle beyond
    its limit, compared on the others only; timed on all) and operation counts.
    AssertionError where an implementation disagrees."""
    robot = model.robot.name
    spec_list = function_specs(model)
    specs = {s.name: s for s in spec_list}
    samples = draw_samples(model, SETS, seed=99)
    timed = [_timed(s, samples) for s in spec_list] + [_euler_timed(specs["fk_global"],
                                                                    samples)]
    cmod = casadi_module(model)
    direct = {s.name: casadi_function(model, s) for s in spec_list}
    direct["euler_step"] = _euler_step(casadi_function(model, specs["fk_global"]),
                                       "ca_euler_step")
    prepared = {t.name: _prepared_function(cmod, t.name) for t in timed}
    pp = np.array([np.array(cmod.prepare(cmod.params_vector(s.params))).ravel()
                   for s in samples])
    functions = [*direct.values(), *prepared.values()]
    work = (max(max(f.sz_w() for f in functions), 1), max(max(f.sz_iw() for f in functions), 1))
    baseline = robot == "mecanum"
    implementations = {t.name: [*IMPLEMENTATIONS[:4], *(["baseline"] if baseline else []),
                                *(["hand-written"] if baseline and t.name == "fk_local"
                                  else [])] for t in timed}
    c_ops = c_target.operation_counts(model)
    prepared_ops = c_target.operation_counts(model, prepared=True)
    rows = {t.name: {"function": t.name, "ops": c_ops.get(t.name, "-"),
                     "prepared_ops": prepared_ops.get(f"{t.name}_prepared", "-"),
                     "casadi_ops": casadi_ops(direct[t.name]),
                     "casadi_prepared_ops": casadi_ops(prepared[t.name]),
                     "ns": {}, "diff": {}, "check": 0.0, "checked": 0, "refused": 0}
            for t in timed}
    params = [p.name for p in model.robot.parameters]
    for real in reals:
        with tempfile.TemporaryDirectory(prefix=f"symkin-bench-c-{real}-") as tmp:
            folder = Path(tmp)
            (folder / f"{robot}.h").write_text(c_target.render(model, real)[0][1])
            (folder / "symkin_funcs.c").write_text(_wrappers(
                "sk", robot, tuple(params), list(range(len(params))), timed, real, True))
            sources = ["symkin_funcs.c", "casadi_funcs.c"]
            if baseline:
                (folder / "baseline").mkdir()
                (folder / "baseline" / "mecanum.h").write_text(BASELINE.read_text())
                (folder / "base_funcs.c").write_text(
                    f"#define MECANUM_REAL {real}\n" + _wrappers(
                        "base", "mecanum", BASELINE_PARAMS,
                        [params.index(p) for p in BASELINE_PARAMS], timed, real, False))
                (folder / "hand_funcs.c").write_text(_hand_written(params, real))
                sources += ["base_funcs.c", "hand_funcs.c"]
            gen = ca.CodeGenerator("casadi_funcs.c", {"with_header": True, "casadi_real": real})
            for f in functions:
                gen.add(f)
            gen.generate(str(folder) + "/")
            (folder / "bench.c").write_text(_program(model, samples, timed, real, pp,
                                                     implementations, work))
            objects = []
            for source in [*sources, "bench.c"]:
                objects.append(source.replace(".c", ".o"))
                subprocess.run(["gcc", *CFLAGS, f"-I{folder}", "-c", source, "-o",
                                objects[-1]], check=True, capture_output=True, text=True,
                               cwd=folder)
            subprocess.run(["gcc", *objects, "-o", "bench", "-lm"], check=True,
                           capture_output=True, text=True, cwd=folder)
            output = subprocess.run([str(folder / "bench")], check=True, capture_output=True,
                                    text=True).stdout
        by_name = {t.name: t for t in timed}
        for line in output.splitlines():
            kind, *parts = line.split()
            if kind == "time":
                row, impl = rows[parts[0]], implementations[parts[0]][int(parts[1])]
                row["ns"][impl, real] = float(parts[2])
                row["diff"][impl, real] = float(parts[3])
                assert row["diff"][impl, real] <= AGREEMENT[real], (
                    f"{robot} {parts[0]} ({real}): {impl} differs from symkin's C by "
                    f"{parts[3]}")
            elif kind == "skipped":  # symkin's C refused them (e.g. a steering limit)
                assert int(parts[1]) < SETS, f"{robot} {parts[0]}: every set refused"
                rows[parts[0]]["refused"] = int(parts[1])
            elif kind == "value" and real == "double":
                t, s = by_name[parts[0]], int(parts[1])
                error = relative_error(np.array(parts[2:], dtype=float),
                                       _reference(model, specs, samples, t, s))
                assert error <= AGREEMENT[real], (
                    f"{robot} {t.name}: symkin's C off the 30-digit model by {error:.1e}")
                rows[t.name]["check"] = max(rows[t.name]["check"], error)
                rows[t.name]["checked"] += 1
    return list(rows.values())


DIRECT_GOAL = 1.0  # issue 28: every direct function / CasADi's C of the same rows (double)
BASELINE_GOAL = 0.9  # issue 28: the mecanum's fk_local (float) / today's header


def _ratio(row: dict, a: str, b: str, real: str) -> float:
    return row["ns"][a, real] / row["ns"][b, real]


def c_tables(table, targets: list, presets: list[str] | None = None) -> None:
    """One table per preset (``compare``), the mecanum against today's header, and the goals
    in ``targets``: issue 11's prepared / CasADi (mecanum fk_local, fk_global) and issue 28's
    direct / CasADi (double, worst of every function of every preset) and fk_local (float) /
    today's header."""
    from symkin import derive, list_presets, load_robot

    over, total, worst = [], 0, (0.0, "")
    for name in presets or list_presets():
        measured = compare(derive(load_robot(name)))
        rows = []
        for r in measured:
            cells = [r["function"]]
            for real in ("double", "float"):
                ratio = _ratio(r, "symkin", "casadi", real)
                cells += [f"{r['ns']['symkin', real]:.1f}", f"{r['ns']['casadi', real]:.1f}",
                          f"{ratio:.2f}"]
                if real == "double":
                    total += 1
                    met = ratio <= DIRECT_GOAL
                    cells += [f"<= {DIRECT_GOAL}", "met" if met else "missed"]
                    over += [] if met else [f"{name} {r['function']} {ratio:.2f}"]
                    worst = max(worst, (ratio, f"{name} {r['function']}"))
            for real in ("double", "float"):
                cells += [f"{r['ns']['symkin prepared', real]:.1f}",
                          f"{r['ns']['casadi prepared', real]:.1f}",
                          f"{_ratio(r, 'symkin prepared', 'casadi prepared', real):.2f}"]
            diffs = {real: max(v for (_, rl), v in r["diff"].items() if rl == real)
                     for real in ("double", "float")}
            refused = f" ({SETS - r['refused']} sets)" if r["refused"] else ""
            cells += [f"{r['ops']}/{r['casadi_ops']}",
                      f"{r['prepared_ops']}/{r['casadi_prepared_ops']}",
                      f"{diffs['double']:.1e}{refused}", f"{diffs['float']:.1e}",
                      f"{r['check']:.1e}"]
            rows.append(cells)
            if name == "mecanum" and r["function"] in ("fk_local", "fk_global"):
                for real in ("double", "float"):
                    targets.append((f"C {r['function']}_prepared / CasADi {r['function']}, "
                                    f"misaligned mecanum, {real}", "<= 0.25",
                                    _ratio(r, "symkin prepared", "casadi", real), ""))
        table(f"C, {name}: ns/call (gcc {' '.join(CFLAGS)}, {CALLS:,} calls over {SETS} random "
              "parameter and input sets, each implementation in its own translation unit behind "
              "one call), symkin vs CasADi's C of the same rows, direct (parameters read at "
              "every call) and _prepared (prepare once per parameter set, untimed; CasADi: the "
              "same prepared rows); ratio = symkin / CasADi, < 1: symkin faster; issue 28's "
              f"goal: direct double <= {DIRECT_GOAL}; operations symkin/CasADi; max relative "
              "difference of every implementation to symkin's C (sets where symkin refuses the "
              "input are not compared), and of symkin's double to the 30-digit model",
              ["function", "double", "casadi", "ratio", "goal", "met", "float", "casadi",
               "ratio", "prepared double", "casadi prepared", "ratio", "prepared float",
               "casadi prepared", "ratio", "ops", "prepared ops", "max diff double",
               "max diff float", "vs 30 digits"], rows)
        if name == "mecanum":
            _baseline_table(table, targets, measured)
    targets.append((f"C direct / CasADi's C of the same rows, double, worst of every function of "
                    f"every preset ({worst[1]})", f"<= {DIRECT_GOAL}", worst[0],
                    f"{len(over)} of {total} functions above {DIRECT_GOAL}: " + ", ".join(over)))


def _baseline_table(table, targets: list, measured: list[dict]) -> None:
    """The mecanum's functions against today's header (benchmarks/baseline/mecanum.h) and the
    hand-written fk_local; issue 28's goal for fk_local in float."""
    rows = []
    for r in measured:
        for real in ("double", "float"):
            ns = {impl: r["ns"].get((impl, real)) for impl in
                  ("symkin", "baseline", "hand-written", "casadi")}
            ratio = ns["symkin"] / ns["baseline"]
            hand = ns["hand-written"]
            goal = r["function"] == "fk_local" and real == "float"
            rows.append([r["function"], real, *("-" if v is None else f"{v:.1f}"
                                                 for v in ns.values()),
                         f"{ratio:.2f}", "-" if hand is None else f"{hand / ns['baseline']:.2f}",
                         f"<= {BASELINE_GOAL}" if goal else "",
                         ("met" if ratio <= BASELINE_GOAL else "missed") if goal else ""])
            if goal:
                targets.append((
                    "C per-sample fk_local, misaligned mecanum, float / today's header",
                    f"<= {BASELINE_GOAL}", ratio,
                    f"the hand-written adj(J^T J) (J^T u) / det form is "
                    f"{hand / ns['baseline']:.2f}x today's header"))
    table("C, misaligned mecanum, parameters read at every call: ns/call of symkin's header "
          "against today's header (benchmarks/baseline/mecanum.h, the header of commit a642d81), "
          "a hand-written fk_local (adj(J^T J) (J^T u) / det, J# never formed) and CasADi's C, "
          "timed in the programs of the mecanum's table above; ratios to today's header; issue "
          f"28's goal: fk_local in float <= {BASELINE_GOAL}",
          ["function", "real", "symkin", "today's header", "hand-written", "casadi",
           "symkin / today's", "hand-written / today's", "goal", "met"], rows)
