"""SymForce's version of the eight functions symkin emits for the misaligned mecanum preset.

The functions are those of ``symkin/printing/functions.py``: ik_local, ik_global, fk_local,
fk_global, jacobian_ik, jacobian_fk, dfdq, dfdu, over the parameters L, W and the four
misalignments (the rows do not use r: wheel speeds are tangential, m/s). J# = (J^T J)^-1 J^T
with SymForce's own inverse; df/dq and df/du with SymForce's own ``jacobian``. Two forms of
the same rows (wheel i at (x_i, y_i), rollers at gamma_i = -+pi/4, misalignment delta_i):

    natural  [c_i, s_i, x_i s_i - y_i c_i] / cos(gamma_i),
             c_i = cos(gamma_i + delta_i), s_i = sin(gamma_i + delta_i)  (the paper's row)
    symkin   [c_i, s_i, x_i s_i - y_i c_i],
             c_i = cos(delta_i) - tan(gamma_i) sin(delta_i),
             s_i = sin(delta_i) + tan(gamma_i) cos(delta_i)

(the same rows: cos(gamma + delta) / cos(gamma) = cos(delta) - tan(gamma) sin(delta)). The
symkin form is written exactly as ``symkin.derive(symkin.load_robot("mecanum")).J`` has it
(``sin(d) + cos(d)``, ...; the test suite checks the equality entry by entry), so that SymForce
starts from the same expressions.

Run as ``python -m benchmarks.symforce_reference OUT [--rows symkin|natural]``: a fresh
process that imports SymForce, builds the eight functions and generates C++ into OUT. That
is what the cold-start comparison times; this module imports only the standard library at
the top so that the timed process loads nothing of symkin.
"""

# no ``from __future__ import annotations``: SymForce reads the functions' annotations
# (sf.V3, ...) as objects, and ``sf`` is imported lazily
import argparse
import math
import re
import subprocess
import sys
import tempfile
import time
from functools import cache
from pathlib import Path

ROW_FORMS = ("symkin", "natural")
FUNCTIONS = ("ik_local", "ik_global", "fk_local", "fk_global", "jacobian_ik", "jacobian_fk",
             "dfdq", "dfdu")
# the preset's wheels, in its order: (name, sign of x = +-L, sign of y = +-W, sign of gamma)
WHEELS = (("front_left", 1, 1, -1), ("front_right", 1, -1, 1), ("rear_left", -1, 1, 1),
          ("rear_right", -1, -1, -1))
# the parameters the functions take, in this order (names as in symkin's params)
PARAMETERS = ("L", "W", "delta_front_left", "delta_front_right", "delta_rear_left",
              "delta_rear_right")


@cache
def _sf():
    """``symforce.symbolic``, imported once (epsilon can only be chosen before first use)."""
    import symforce

    try:  # SymForce's advice (these functions use no epsilon, so it changes no output)
        symforce.set_epsilon_to_symbol()
    except symforce.AlreadyUsedEpsilon:  # chosen already by whoever imported SymForce first
        pass
    import symforce.symbolic as sf

    return sf


def jacobian(L, W, delta, rows: str):
    """The 4x3 IK matrix J in SymForce symbols, in the given row form."""
    sf = _sf()
    out = []
    for (_, sx, sy, sg), d in zip(WHEELS, delta):
        x, y = sx * L, sy * W
        if rows == "natural":
            gamma = sg * sf.pi / 4
            c, s = sf.cos(gamma + d), sf.sin(gamma + d)
            out.append([e / sf.cos(gamma) for e in (c, s, x * s - y * c)])
        elif rows == "symkin":
            tan_gamma = sg  # tan(-+pi/4)
            c = sf.cos(d) - tan_gamma * sf.sin(d)
            s = sf.sin(d) + tan_gamma * sf.cos(d)
            out.append([c, s, x * s - y * c])
        else:
            raise ValueError(f"rows: expected one of {ROW_FORMS}, got {rows!r}")
    return sf.Matrix(out)


def _rotation(theta):
    sf = _sf()
    return sf.Matrix([[sf.cos(theta), -sf.sin(theta), 0], [sf.sin(theta), sf.cos(theta), 0],
                      [0, 0, 1]])


def functions(rows: str) -> dict:
    """The eight functions, typed for ``symforce.codegen.Codegen.function``."""
    sf = _sf()

    def J(L, W, delta):
        return jacobian(L, W, delta, rows)

    def Jsharp(L, W, delta):
        j = J(L, W, delta)
        return (j.T * j).inv() * j.T

    def f(pose, u, L, W, delta):
        return _rotation(pose[2]) * (Jsharp(L, W, delta) * u)

    def ik_local(twist: sf.V3, L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.V4:
        return J(L, W, delta) * twist

    def ik_global(pose: sf.V3, pose_dot: sf.V3, L: sf.Scalar, W: sf.Scalar,
                  delta: sf.V4) -> sf.V4:
        return J(L, W, delta) * (_rotation(pose[2]).T * pose_dot)

    def fk_local(u: sf.V4, L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.V3:
        return Jsharp(L, W, delta) * u

    def fk_global(pose: sf.V3, u: sf.V4, L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.V3:
        return f(pose, u, L, W, delta)

    def jacobian_ik(L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.Matrix43:
        return J(L, W, delta)

    def jacobian_fk(L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.Matrix34:
        return Jsharp(L, W, delta)

    def dfdq(pose: sf.V3, u: sf.V4, L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.Matrix33:
        return f(pose, u, L, W, delta).jacobian(pose)

    def dfdu(pose: sf.V3, u: sf.V4, L: sf.Scalar, W: sf.Scalar, delta: sf.V4) -> sf.Matrix34:
        return f(pose, u, L, W, delta).jacobian(u)

    return {fn.__name__: fn for fn in (ik_local, ik_global, fk_local, fk_global, jacobian_ik,
                                       jacobian_fk, dfdq, dfdu)}


def generate(out: Path, rows: str = "symkin", language: str = "cpp",
             names: tuple[str, ...] = FUNCTIONS, namespace: str = "sym") -> dict[str, dict]:
    """Generate the functions with SymForce's codegen into ``out`` (one header per function).

    Returns, per function: the generated file, the C++ name, and SymForce's own operation
    count ("Total ops" as printed in the generated code)."""
    _sf()
    from symforce import codegen

    config = codegen.CppConfig() if language == "cpp" else codegen.PythonConfig()
    fns = functions(rows)
    result = {}
    for name in names:
        cg = codegen.Codegen.function(fns[name], config=config)
        paths = cg.generate_function(output_dir=out, skip_directory_nesting=True,
                                     namespace=namespace)
        (path,) = [p for p in paths.generated_files if p.stem == name]
        ops = int(re.search(r"Total ops: (\d+)", path.read_text()).group(1))
        assert ops == cg.total_ops()
        result[name] = {"path": path, "ops": ops,
                        "cpp_name": "".join(w.capitalize() for w in name.split("_"))}
    return result


# ---------------------------------------------------------------------------------------
# measurements (these import symkin; the cold process above does not)


def op_counts() -> dict:
    """SymForce's count of every function in both row forms, and symkin's C counts."""
    from symkin import derive, load_robot
    from symkin.targets.c import operation_counts

    sk = operation_counts(derive(load_robot("mecanum")))
    with tempfile.TemporaryDirectory() as tmp:
        sf = {rows: {n: r["ops"] for n, r in generate(Path(tmp) / rows, rows).items()}
              for rows in ROW_FORMS}
    return {name: {"symkin": sk[name], **{f"symforce_{r}": sf[r][name] for r in ROW_FORMS}}
            for name in FUNCTIONS}


def cold_generation(repeat: int = 5) -> dict:
    """Whole-process wall times, best of ``repeat``, the commands alternating round by round:
    SymForce generating the eight functions' C++ (each row form) and symkin's cold
    ``derive mecanum --emit c,numpy,latex`` and ``--emit c``."""
    root = Path(__file__).resolve().parents[1]
    commands = {
        "symforce (symkin rows), C++": ["-m", "benchmarks.symforce_reference", "{out}",
                                         "--rows", "symkin"],
        "symforce (natural rows), C++": ["-m", "benchmarks.symforce_reference", "{out}",
                                          "--rows", "natural"],
        "symkin --emit c,numpy,latex": ["-m", "symkin", "derive", "mecanum", "--emit",
                                        "c,numpy,latex", "--out", "{out}", "--quiet"],
        "symkin --emit c": ["-m", "symkin", "derive", "mecanum", "--emit", "c", "--out",
                            "{out}", "--quiet"],
    }
    times: dict[str, list[float]] = {k: [] for k in commands}
    for _ in range(repeat):
        for label, args in commands.items():
            with tempfile.TemporaryDirectory() as tmp:
                argv = [sys.executable, *(a.format(out=tmp) for a in args)]
                start = time.perf_counter()
                subprocess.run(argv, check=True, capture_output=True, cwd=root)
                times[label].append(time.perf_counter() - start)
    return {label: min(t) for label, t in times.items()}


# the implementations the C timing program compares, in the order of its rounds
C_IMPLEMENTATIONS = ("symkin", "casadi", "symforce_symkin", "symforce_natural")
CXXFLAGS_STD = "-std=c++17"


def _eigen_include() -> Path:
    """Eigen (SymForce's generated C++ needs <Eigen/Core>): the copy CasADi's wheel ships."""
    import casadi

    path = Path(casadi.__file__).parent / "include" / "eigen3"
    if not (path / "Eigen" / "Core").is_file():
        raise RuntimeError(f"Eigen headers not found at {path} (SymForce's C++ needs them)")
    return path


def _c_program(model, specs, real: str, sets: int, calls: int, rounds: int) -> dict[str, str]:
    """The sources of the timing program: one translation unit per implementation (each
    called through one non-inlined function call) and the C++ main that times them."""
    from benchmarks.c_vs_casadi import argument_arrays
    from symkin.verify.reference import draw_samples

    name = model.robot.name
    params = [p.name for p in model.robot.parameters]
    index = [params.index(p) for p in PARAMETERS]  # SymForce's arguments in symkin's vector
    samples = draw_samples(model, sets, seed=99)
    sources = {}

    wrap = [f'#include "{name}.h"']
    for spec in specs:
        args = "".join(f", const {real} *a{k}" for k in range(len(spec.arguments)))
        passed = "".join(f", a{k}" for k in range(len(spec.arguments)))
        wrap.append(f"int sk_{spec.name}(const {name}_params_t *p{args}, {real} *out) "
                    f"{{ return {name}_{spec.name}(p{passed}, out); }}")
    sources["symkin_funcs.c"] = "\n".join(wrap) + "\n"

    sfw = ["#include <Eigen/Core>"]
    for spec in specs:
        for rows in ROW_FORMS:
            sfw.append(f'#include "sf_{rows}/{spec.name}.h"')
    for spec in specs:
        cpp = "".join(w.capitalize() for w in spec.name.split("_"))
        size = math.prod(spec.output.shape)
        for rows in ROW_FORMS:
            args = "".join(f", const {real} *a{k}" for k in range(len(spec.arguments)))
            inputs = "".join(
                f"Eigen::Map<const Eigen::Matrix<{real}, {a.size}, 1>>(a{k}), "
                for k, a in enumerate(spec.arguments))
            sfw += [
                f'extern "C" int sf_{rows}_{spec.name}(const {real} *p{args}, {real} *out) {{',
                f"    const Eigen::Matrix<{real}, 4, 1> delta(p[{index[2]}], p[{index[3]}], "
                f"p[{index[4]}], p[{index[5]}]);",
                f"    const auto r = sf_{rows}::{cpp}<{real}>({inputs}p[{index[0]}], "
                f"p[{index[1]}], delta);",
                f"    for (int k = 0; k < {size}; ++k) out[k] = r.data()[k];",
                "    return 0;", "}"]
    sources["symforce_funcs.cpp"] = "\n".join(sfw) + "\n"

    rows_p = ", ".join("{" + ", ".join(format(s.params[p], ".17g") for p in params) + "}"
                       for s in samples)
    main = ["#include <cstdio>", "#include <cmath>", "#include <ctime>",
            f'#include "{name}.h"', '#include "casadi_funcs.h"',
            "static double now() { timespec t; clock_gettime(CLOCK_MONOTONIC, &t);"
            " return (double)t.tv_sec * 1e9 + (double)t.tv_nsec; }",
            f"static {real} sink;",
            f"static const {real} P[{sets}][{len(params)}] = {{{rows_p}}};"]
    for spec in specs:
        args = "".join(f", const {real} *a{k}" for k in range(len(spec.arguments)))
        main.append(f'extern "C" int sk_{spec.name}(const {name}_params_t *p{args}, '
                    f"{real} *out);")
        for rows in ROW_FORMS:
            main.append(f'extern "C" int sf_{rows}_{spec.name}(const {real} *p{args}, '
                        f"{real} *out);")
        main += argument_arrays(spec, samples, real)
    main += ["int main() {", f"    static {name}_params_t ps[{sets}];",
             "    static casadi_real w[8192]; static casadi_int iw[512];", "    int i;",
             f"    for (i = 0; i < {sets}; ++i) {{"]
    main += [f"        ps[i].{p} = P[i][{j}];" for j, p in enumerate(params)]
    main += ["    }",
             "    { double t = now(); volatile double x = 0; while (now() - t < 2e8) x += 1; }"]
    for spec in specs:
        size = math.prod(spec.output.shape)
        n_args = len(spec.arguments)
        a = "".join(f", {spec.name}_a{k}[i % {sets}]" for k in range(n_args))
        ca_call = ("{ const casadi_real *arg[8]; casadi_real *res[1]; "
                   + "".join(f"arg[{k}] = {spec.name}_a{k}[i % {sets}]; " for k in range(n_args))
                   + f"arg[{n_args}] = P[i % {sets}]; res[0] = out; "
                   f"ca_{spec.name}(arg, res, iw, w, 0); }}")
        calls_of = {
            "symkin": f"sk_{spec.name}(&ps[i % {sets}]{a}, out);",
            "casadi": ca_call,
            **{f"symforce_{rows}": f"sf_{rows}_{spec.name}(P[i % {sets}]{a}, out);"
               for rows in ROW_FORMS},
        }
        main += ["    {", f"        {real} out[{size}], ref[{size}]; double t0; int r, k;",
                 f"        double best[{len(C_IMPLEMENTATIONS)}], diff[{len(C_IMPLEMENTATIONS)}];",
                 f"        for (k = 0; k < {len(C_IMPLEMENTATIONS)}; ++k) "
                 "{ best[k] = 1e300; diff[k] = 0; }",
                 # agreement with symkin's C on every set, before any timing
                 f"        for (i = 0; i < {sets}; ++i) {{",
                 f"            sk_{spec.name}(&ps[i]{a}, ref);"]
        for k, impl in enumerate(C_IMPLEMENTATIONS):
            main += [f"            {calls_of[impl]}",
                     f"            for (r = 0; r < {size}; ++r) {{ double e = std::fabs("
                     f"(double)out[r] - (double)ref[r]) / (1.0 + std::fabs((double)ref[r])); "
                     f"if (!(e <= diff[{k}])) diff[{k}] = e; }}"]
        main += ["        }", f"        for (r = 0; r < {rounds}; ++r) {{"]
        for k, impl in enumerate(C_IMPLEMENTATIONS):
            main += [
                "            t0 = now();",
                f"            for (i = 0; i < {calls // rounds}; ++i) {{ {calls_of[impl]} "
                f"sink += out[i % {size}]; }}",
                f"            t0 = now() - t0; if (t0 < best[{k}]) best[{k}] = t0;"]
        main += ["        }",
                 f'        std::printf("{spec.name}");',
                 f"        for (k = 0; k < {len(C_IMPLEMENTATIONS)}; ++k) "
                 f'std::printf(" %.2f %.3g", best[k] / {calls // rounds}.0, diff[k]);',
                 '        std::printf("\\n");', "    }"]
    main += ['    std::printf("sink %g\\n", (double)sink);', "    return 0;", "}"]
    sources["bench.cpp"] = "\n".join(main) + "\n"
    return sources


def c_comparison(names: tuple[str, ...] = ("fk_local", "fk_global")) -> list[dict]:
    """ns/call of symkin's C, CasADi's C (of symkin's staged graph, as benchmarks.c_vs_casadi
    builds it) and SymForce's C++ (both row forms) for the misaligned mecanum, double and
    float, in one timing program per precision. Each implementation is compiled in its own
    translation unit with the same optimisation flags (benchmarks.c_vs_casadi.CFLAGS; C++17
    for SymForce's templates and the main program) and called through one non-inlined call,
    rounds alternating between implementations, the best round of each counting. Every
    implementation's outputs are compared with symkin's C on all input sets first."""
    from symkin import derive, load_robot
    from symkin.printing.functions import function_specs

    model = derive(load_robot("mecanum"))
    specs = [s for s in function_specs(model) if s.name in names]
    results = {s.name: {"function": s.name} for s in specs}
    for real in ("double", "float"):
        with tempfile.TemporaryDirectory(prefix=f"symkin-bench-symforce-{real}-") as tmp:
            output = _c_run(model, specs, real, Path(tmp))
        for line in output.splitlines():
            parts = line.split()
            if parts[0] not in results:
                continue
            for k, impl in enumerate(C_IMPLEMENTATIONS):
                results[parts[0]][f"{impl}_ns_{real}"] = float(parts[1 + 2 * k])
                results[parts[0]][f"{impl}_diff_{real}"] = float(parts[2 + 2 * k])
    return list(results.values())


def _c_run(model, specs, real: str, folder: Path) -> str:
    """Write, compile and run the timing program in ``folder``; its output."""
    import casadi as ca

    from benchmarks.c_vs_casadi import CALLS, CFLAGS, ROUNDS, SETS, casadi_function
    from symkin.targets import c as c_target

    names = tuple(s.name for s in specs)
    opt = [f for f in CFLAGS if not f.startswith("-std=")]
    (folder / f"{model.robot.name}.h").write_text(c_target.render(model, real)[0][1])
    gen = ca.CodeGenerator("casadi_funcs.c", {"with_header": True, "casadi_real": real})
    for spec in specs:
        gen.add(casadi_function(model, spec))
    gen.generate(str(folder) + "/")
    for rows in ROW_FORMS:
        generate(folder / f"sf_{rows}", rows, names=names, namespace=f"sf_{rows}")
    for file, text in _c_program(model, specs, real, SETS, CALLS, ROUNDS).items():
        (folder / file).write_text(text)
    eigen = _eigen_include()
    steps = [
        ["gcc", *CFLAGS, "-c", "symkin_funcs.c", "-o", "symkin_funcs.o"],
        ["gcc", *CFLAGS, "-c", "casadi_funcs.c", "-o", "casadi_funcs.o"],
        ["g++", *opt, CXXFLAGS_STD, f"-I{eigen}", "-c", "symforce_funcs.cpp", "-o",
         "symforce_funcs.o"],
        ["g++", *opt, CXXFLAGS_STD, "bench.cpp", "symkin_funcs.o", "casadi_funcs.o",
         "symforce_funcs.o", "-o", "bench", "-lm"],
    ]
    for argv in steps:
        subprocess.run(argv, check=True, capture_output=True, text=True, cwd=folder)
    return subprocess.run([str(folder / "bench")], check=True, capture_output=True,
                          text=True).stdout


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="folder for the generated C++ headers")
    parser.add_argument("--rows", choices=ROW_FORMS, default="symkin")
    args = parser.parse_args(argv)
    generate(args.out, args.rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
