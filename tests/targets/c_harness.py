"""Build a generated C header into a shared library and call it through ctypes."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np

from symkin.files import write_files
from symkin.printing.functions import function_specs
from symkin.targets import c as c_target
from symkin.verify.reference import call_numpy

STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wshadow", "-Wconversion"]


def write_header(model, folder: Path, precision: str = "double") -> Path:
    (path,) = write_files(folder, c_target.render(model, precision))
    return path


def wrapper_source(model) -> str:
    """Exported (non-inline) wrappers around every static inline function."""
    name, prefix = model.robot.name, model.robot.name.upper()
    real = f"{prefix}_REAL"
    lines = [f'#include "{name}.h"']
    for spec in function_specs(model):
        args = "".join(f", const {real} *{a.name}" for a in spec.arguments)
        call = "".join(f", {a.name}" for a in spec.arguments)
        lines.append(f"int sk_{spec.name}(const {name}_params_t *p{args}, {real} *out)"
                     f" {{ return {name}_{spec.name}(p{call}, out); }}")
    lines.append(f"int sk_euler_step(const {name}_params_t *p, {real} *pose, const {real} *u, "
                 f"{real} dt) {{ return {name}_euler_step(p, pose, u, dt); }}")
    lines.append(f"void sk_params_default({name}_params_t *p) {{ {name}_params_default(p); }}")
    return "\n".join(lines) + "\n"


class CLibrary:
    """The compiled functions of one header, called like the NumPy module (one sample)."""

    def __init__(self, model, folder: Path, precision: str = "double",
                 extra_flags: tuple[str, ...] = ()):
        folder.mkdir(parents=True, exist_ok=True)
        write_header(model, folder)
        source = folder / "wrappers.c"
        source.write_text(wrapper_source(model))
        lib = folder / f"lib{model.robot.name}_{precision}.so"
        flags = [*STRICT, "-O2", "-fPIC", "-shared", f"-I{folder}"]
        if precision == "float":
            flags += ["-Wdouble-promotion", f"-D{model.robot.name.upper()}_REAL=float"]
        subprocess.run(["gcc", *flags, *extra_flags, str(source), "-o", str(lib), "-lm"],
                       check=True, capture_output=True, text=True)
        self.model = model
        self.dtype = np.float64 if precision == "double" else np.float32
        self.real = ctypes.c_double if precision == "double" else ctypes.c_float
        self.lib = ctypes.CDLL(str(lib))
        names = [p.name for p in model.robot.parameters]
        self.Params = type("Params", (ctypes.Structure,),
                           {"_fields_": [(n, self.real) for n in names]})
        self.specs = {s.name: s for s in function_specs(model)}
        prefix = model.robot.name.upper()
        self.OK, self.ERR_SINGULAR, self.ERR_STEER_LIMIT = 0, -1, -2
        self.prefix = prefix

    def params(self, values: dict | None = None):
        p = self.Params()
        self.lib.sk_params_default(ctypes.byref(p))
        for k, v in (values or {}).items():
            setattr(p, k, float(v))
        return p

    def _ptr(self, array: np.ndarray):
        return array.ctypes.data_as(ctypes.POINTER(self.real))

    def call(self, name: str, *args, params=None) -> tuple[int, np.ndarray]:
        spec = self.specs[name]
        size = int(np.prod(spec.output.shape))
        out = np.full(size, np.nan, dtype=self.dtype)
        arrays = [np.ascontiguousarray(a, dtype=self.dtype) for a in args]
        status = getattr(self.lib, f"sk_{name}")(
            ctypes.byref(self.params(params)), *[self._ptr(a) for a in arrays], self._ptr(out))
        return status, out.reshape(spec.output.shape).astype(np.float64)

    def euler_step(self, pose, u, dt, params=None) -> tuple[int, np.ndarray]:
        pose = np.ascontiguousarray(pose, dtype=self.dtype).copy()
        u = np.ascontiguousarray(u, dtype=self.dtype)
        status = self.lib.sk_euler_step(ctypes.byref(self.params(params)), self._ptr(pose),
                                        self._ptr(u), self.real(dt))
        return status, pose.astype(np.float64)


def _c_array(values) -> str:
    return "{" + ", ".join(format(float(v), ".17g") for v in np.ravel(values)) + "}"


def check_program(model, numpy_module, samples, tolerance: float) -> str:
    """A C program that calls every function on ``samples`` and compares each output with the
    NumPy module's value (embedded as literals); prints one line and exits with the number of
    mismatches. Samples whose IK exceeds a steering limit expect the error code."""
    name = model.robot.name
    prefix = name.upper()
    real = f"{prefix}_REAL"
    body = []
    for k, s in enumerate(samples):
        params = s.params
        body.append(f"    {name}_params_default(&p);")
        body += [f"    p.{pn} = ({real}){format(v, '.17g')};" for pn, v in params.items()]
        for spec in function_specs(model):
            args = [np.asarray(a, float) for a in (s.arrays[a.name] for a in spec.arguments)]
            expected = np.ravel(call_numpy(getattr(numpy_module, spec.name), spec, args, params))
            limit_hit = spec.name.startswith("ik") and any(
                w.steer_limit is not None
                and abs(expected[list(model.inputs).index(w.steer)]) > float(w.steer_limit)
                for w in model.robot.steered)
            decl = []
            for i, a in enumerate(args):
                decl.append(f"static const {real} a{k}_{spec.name}_{i}[] = {_c_array(a)};")
            body += ["    {"] + ["        " + d for d in decl]
            body.append(f"        static const double e[] = {_c_array(expected)};")
            body.append(f"        {real} out[{expected.size}];")
            call = ", ".join(["&p"] + [f"a{k}_{spec.name}_{i}" for i in range(len(args))]
                             + ["out"])
            body.append(f"        int status = {name}_{spec.name}({call});")
            if limit_hit:
                body.append(f'        if (status != {prefix}_ERR_STEER_LIMIT) {{ fails++; '
                            f'printf("{spec.name} sample {k}: status %d\\n", status); }}')
            else:
                body.append(f"        if (status != {prefix}_OK || "
                            f"max_rel(out, e, {expected.size}) > {tolerance!r}) {{ fails++; "
                            f'printf("{spec.name} sample {k}: status %d err %g\\n", status, '
                            f"max_rel(out, e, {expected.size})); }}")
            body.append("        checks++;")
            body.append("    }")
    return "\n".join([
        "#include <stdio.h>",
        "#include <math.h>",
        f'#include "{name}.h"',
        f"static double max_rel(const {real} *v, const double *e, int n) {{",
        "    double scale = 1e-300, err = 0.0; int i;",
        "    for (i = 0; i < n; ++i) { if (fabs(e[i]) > scale) scale = fabs(e[i]); }",
        "    for (i = 0; i < n; ++i) { double d = fabs((double)v[i] - e[i]);"
        " if (!(d <= err)) err = d; }",
        "    return err / scale;",
        "}",
        "int main(void) {",
        f"    {name}_params_t p; int fails = 0, checks = 0;",
        *body,
        f'    printf("{name}: %d checks, %d mismatches\\n", checks, fails);',
        "    return fails;",
        "}",
    ]) + "\n"
