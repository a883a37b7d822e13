"""symkin's C against the C that CasADi generates for the same functions, timed in one program.

Each function is timed three ways in alternating rounds: symkin's ``<robot>_<function>``,
CasADi's C of the same expressions, and symkin's ``<robot>_<function>_prepared`` with the
prepared values of the same parameter set (``<robot>_prepare`` runs once per set, untimed:
parameters are constant between control ticks).

CasADi receives the model's own staged expression graph (our named terms, the most favourable
starting point) with its CSE applied, and generates C with ``casadi.CodeGenerator``; both are
compiled with the same flags into one timing program, so their ns/call come from one run.
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.printing.functions import function_specs
from symkin.printing.spec import FunctionSpec
from symkin.targets import c as c_target
from symkin.verify.reference import call_args, draw_samples

CFLAGS = ["-O2", "-std=c99"]
SETS = 256
CALLS = 200_000
ROUNDS = 10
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


def casadi_ops(fn: ca.Function) -> int:
    return sum(1 for k in range(fn.n_instructions())
               if fn.instruction_id(k) not in _ARITHMETIC_EXCLUDED)


def argument_arrays(spec: FunctionSpec, samples: list, real: str) -> list[str]:
    """C arrays ``<function>_a<k>[sets][size]`` of each argument's value at every sample."""
    lines = []
    for k, arg in enumerate(spec.arguments):
        rows = ", ".join("{" + ", ".join(format(float(v), ".17g")
                                         for v in call_args(spec, s)[k]) + "}"
                         for s in samples)
        lines.append(f"static const {real} {spec.name}_a{k}[{len(samples)}][{arg.size}] = "
                     f"{{{rows}}};")
    return lines


def _timing_program(model: KinematicModel, specs: list[FunctionSpec], real: str) -> str:
    name = model.robot.name
    samples = draw_samples(model, SETS, seed=99)
    n_params = len(model.robot.parameters)
    lines = ["#define _POSIX_C_SOURCE 199309L", "#include <stdio.h>", "#include <time.h>",
             f'#include "{name}.h"',
             '#include "casadi_funcs.h"',
             "static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);"
             " return (double)t.tv_sec * 1e9 + (double)t.tv_nsec; }",
             f"static {real} sink;"]
    param_rows = ", ".join("{" + ", ".join(format(s.params[p.name], ".17g")
                                           for p in model.robot.parameters) + "}"
                           for s in samples)
    lines.append(f"static const {real} P[{SETS}][{n_params}] = {{{param_rows}}};")
    for spec in specs:
        lines += argument_arrays(spec, samples, real)
    lines += ["int main(void) {", f"    {name}_params_t ps[{SETS}];",
              f"    static {name}_prepared_t pps[{SETS}];",
              "    static casadi_real w[8192]; static casadi_int iw[512];", "    int i, j;",
              f"    for (i = 0; i < {SETS}; ++i) {{"]
    lines += [f"        ps[i].{p.name} = P[i][{j}];"
              for j, p in enumerate(model.robot.parameters)]
    # the parameter stage runs once per parameter set, outside the timed loops
    lines.append(f"        if ({name}_prepare(&ps[i], &pps[i]) != 0) return 1;")
    lines.append("    }")
    # warm-up: let the core reach its steady clock before the first measurement
    lines.append("    { double t = now(); volatile double x = 0; while (now() - t < 2e8) x += 1; }")
    for spec in specs:
        size = int(np.prod(spec.output.shape))
        ours_args = "".join(f", {spec.name}_a{k}[i % {SETS}]" for k in range(len(spec.arguments)))
        # rounds alternate between the two implementations; the best round of each counts
        lines += [
            "    {",
            f"        {real} out[{size}]; double t0, best_ours = 1e300, best_ca = 1e300;",
            "        double best_prepared = 1e300; int r;",
            "        const casadi_real *arg[8]; casadi_real *res[1];",
            f"        for (r = 0; r < {ROUNDS}; ++r) {{",
            "        t0 = now();",
            f"        for (i = 0; i < {CALLS // ROUNDS}; ++i) {{",
            f"            {name}_{spec.name}(&ps[i % {SETS}]{ours_args}, out);",
            f"            sink += out[i % {size}];",
            "        }",
            "        t0 = now() - t0; if (t0 < best_ours) best_ours = t0;",
            "        t0 = now();",
            f"        for (i = 0; i < {CALLS // ROUNDS}; ++i) {{",
        ]
        lines += [f"            arg[{k}] = {spec.name}_a{k}[i % {SETS}];"
                  for k in range(len(spec.arguments))]
        lines += [
            f"            arg[{len(spec.arguments)}] = P[i % {SETS}];",
            "            res[0] = out;",
            f"            ca_{spec.name}(arg, res, iw, w, 0);",
            f"            sink += out[i % {size}];",
            "        }",
            "        t0 = now() - t0; if (t0 < best_ca) best_ca = t0;",
            "        t0 = now();",
            f"        for (i = 0; i < {CALLS // ROUNDS}; ++i) {{",
            f"            {name}_{spec.name}_prepared(&pps[i % {SETS}]{ours_args}, out);",
            f"            sink += out[i % {size}];",
            "        }",
            "        t0 = now() - t0; if (t0 < best_prepared) best_prepared = t0;",
            "        }",
            f'        printf("{spec.name} %.2f %.2f %.2f\\n", best_ours / {CALLS // ROUNDS}.0,'
            f" best_ca / {CALLS // ROUNDS}.0, best_prepared / {CALLS // ROUNDS}.0);",
            "    }",
        ]
    lines += ['    (void)j; printf("sink %g\\n", (double)sink);', "    return 0;", "}"]
    return "\n".join(lines) + "\n"


def compare(model: KinematicModel) -> list[dict]:
    """Per function: ns/call (double, float) for symkin and CasADi, and operation counts."""
    specs = function_specs(model)
    functions = [casadi_function(model, s) for s in specs]
    c_ops = c_target.operation_counts(model)
    prepared_ops = c_target.operation_counts(model, prepared=True)
    rows = {s.name: {"function": s.name, "ops": c_ops[s.name], "casadi_ops": casadi_ops(f),
                     "prepared_ops": prepared_ops[f"{s.name}_prepared"]}
            for s, f in zip(specs, functions)}
    for real in ("double", "float"):
        folder = Path(tempfile.mkdtemp(prefix=f"symkin-bench-c-{real}-"))
        (folder / f"{model.robot.name}.h").write_text(c_target.render(model, real)[0][1])
        gen = ca.CodeGenerator("casadi_funcs.c", {"with_header": True, "casadi_real": real})
        for f in functions:
            gen.add(f)
        gen.generate(str(folder) + "/")
        (folder / "bench.c").write_text(_timing_program(model, specs, real))
        binary = folder / "bench"
        subprocess.run(["gcc", *CFLAGS, f"-I{folder}", str(folder / "bench.c"),
                        str(folder / "casadi_funcs.c"), "-o", str(binary), "-lm"],
                       check=True, capture_output=True, text=True)
        output = subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout
        for line in output.splitlines():
            parts = line.split()
            if parts[0] in rows:
                rows[parts[0]][f"ns_{real}"] = float(parts[1])
                rows[parts[0]][f"casadi_ns_{real}"] = float(parts[2])
                rows[parts[0]][f"prepared_ns_{real}"] = float(parts[3])
    return list(rows.values())
