"""``symkin check``'s runner of the C header: compiled with the system compiler (strict
warnings as errors) into a shared library, called through ctypes; ``wrapper_source`` exports
the header's static inline functions."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.files import write_files
from symkin.printing.functions import function_specs
from symkin.printing.prepare import parameter_stage
from symkin.printing.spec import FunctionSpec
from symkin.targets.c.header import render

__all__ = ["CRunner", "CCompileError", "find_c_compiler", "wrapper_source", "STRICT_C_FLAGS"]

STRICT_C_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wshadow",
                  "-Wconversion"]


def find_c_compiler() -> str | None:
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return path
    return None


def wrapper_source(model: KinematicModel, prefix: str = "sk_") -> str:
    """Exported (non-inline) wrappers ``<prefix><function>`` around the header's static inline
    functions (the prepared variants and ``prepare`` included), so a shared library or an
    object file carries each of them."""
    name, real = model.robot.name, f"{model.robot.name.upper()}_REAL"
    lines = [f'#include "{name}.h"']
    signatures = [
        (spec.name,
         f"const {name}_params_t *p" + "".join(f", const {real} *{a.name}"
                                               for a in spec.arguments) + f", {real} *out",
         "p" + "".join(f", {a.name}" for a in spec.arguments) + ", out")
        for spec in function_specs(model)
    ]
    signatures += [
        (f"{spec.name}_prepared",
         f"const {name}_prepared_t *pp" + "".join(f", const {real} *{a.name}"
                                                  for a in spec.arguments) + f", {real} *out",
         "pp" + "".join(f", {a.name}" for a in spec.arguments) + ", out")
        for spec in function_specs(model)
    ]
    signatures.append(("euler_step",
                       f"const {name}_params_t *p, {real} *pose, const {real} *u, {real} dt",
                       "p, pose, u, dt"))
    signatures.append(("euler_step_prepared",
                       f"const {name}_prepared_t *pp, {real} *pose, const {real} *u, {real} dt",
                       "pp, pose, u, dt"))
    signatures.append(("prepare", f"const {name}_params_t *p, {name}_prepared_t *out",
                       "p, out"))
    for function, params, call in signatures:
        lines.append(f"int {prefix}{function}({params});")
        lines.append(f"int {prefix}{function}({params}) {{ return {name}_{function}({call}); }}")
    lines.append(f"void {prefix}params_default({name}_params_t *p);")
    lines.append(f"void {prefix}params_default({name}_params_t *p) "
                 f"{{ {name}_params_default(p); }}")
    return "\n".join(lines) + "\n"


class CCompileError(RuntimeError):
    """The C header (with the runner's wrappers) did not compile; ``stderr``: the compiler's."""

    def __init__(self, header: Path, stderr: str):
        super().__init__(f"compiling {header} failed:\n{stderr}")
        self.header = header
        self.stderr = stderr


class CRunner:
    """The C header compiled (strict warnings as errors) into a shared library."""

    OK, ERR_SINGULAR, ERR_STEER_LIMIT, ERR_TIME_STEP, ERR_UNACHIEVABLE = 0, -1, -2, -3, -4
    functions = True
    ERROR_LINES = 15  # compiler lines that error_lines shows

    @staticmethod
    def error_lines(exc: Exception, limit: int | None = None) -> list[str]:
        """A failed build as notice lines: what failed, then the first ``limit`` lines of the
        compiler's messages (indented) and how many more there are."""
        limit = CRunner.ERROR_LINES if limit is None else limit
        if not isinstance(exc, CCompileError):
            return str(exc).splitlines()[:1 + limit]
        messages = [line for line in exc.stderr.splitlines() if line.strip()]
        lines = [f"compiling {exc.header} failed; the compiler says:"]
        lines += [f"  {line}" for line in messages[:limit]]
        if len(messages) > limit:
            lines.append(f"  ... ({len(messages) - limit} more lines)")
        return lines

    def __init__(self, model: KinematicModel, folder: Path, precision: str = "double",
                 header: Path | None = None, compiler: str | None = None):
        compiler = compiler or find_c_compiler()
        if compiler is None:
            raise FileNotFoundError("no C compiler (cc, gcc or clang) found")
        folder.mkdir(parents=True, exist_ok=True)
        if header is None:
            (header,) = write_files(folder, render(model))
        source = folder / "wrappers.c"
        source.write_text(wrapper_source(model))
        lib = folder / f"lib{model.robot.name}_{precision}.so"
        flags = [*STRICT_C_FLAGS, "-O2", "-fPIC", "-shared", f"-I{header.parent}"]
        # the header may default to either precision (--precision): say which is tested
        flags.append(f"-D{model.robot.name.upper()}_REAL={precision}")
        if precision == "float":
            flags.append("-Wdouble-promotion")
        result = subprocess.run([compiler, *flags, str(source), "-o", str(lib), "-lm"],
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise CCompileError(header, result.stderr)
        self.name = "c" if precision == "double" else "c-float"
        self.model = model
        self.dtype = np.float64 if precision == "double" else np.float32
        self.real = ctypes.c_double if precision == "double" else ctypes.c_float
        self.lib = ctypes.CDLL(str(lib))
        self.Params = type("Params", (ctypes.Structure,), {
            "_fields_": [(p.name, self.real) for p in model.robot.parameters]})
        fields = [f.symbol.name for f in parameter_stage(model).fields] or ["unused"]
        self.Prepared = type("Prepared", (ctypes.Structure,), {
            "_fields_": [(name, self.real) for name in fields]})

    def params(self, values: dict | None = None):
        p = self.Params()
        self.lib.sk_params_default(ctypes.byref(p))
        for k, v in (values or {}).items():
            setattr(p, k, float(v))
        return p

    def prepare(self, values: dict | None = None) -> tuple[int, ctypes.Structure]:
        """(status of ``<robot>_prepare``, the prepared values) for these parameters."""
        pp = self.Prepared()
        status = self.lib.sk_prepare(ctypes.byref(self.params(values)), ctypes.byref(pp))
        return int(status), pp

    def _ptr(self, array: np.ndarray):
        return array.ctypes.data_as(ctypes.POINTER(self.real))

    def call(self, spec: FunctionSpec, args: list, params: dict | None,
             fill: float = np.nan, prepared: bool = False) -> tuple[int, np.ndarray]:
        """(status, output); the output array starts as ``fill`` (NaN: an output the function
        did not write fails every comparison). ``prepared``: ``<robot>_prepare`` then the
        function's ``_prepared`` variant (a failing prepare's status is returned)."""
        out = np.full(int(np.prod(spec.output.shape)), fill, dtype=self.dtype)
        arrays = [np.ascontiguousarray(a, dtype=self.dtype) for a in args]
        if prepared:
            status, pp = self.prepare(params)
            if status == 0:
                status = getattr(self.lib, f"sk_{spec.name}_prepared")(
                    ctypes.byref(pp), *[self._ptr(a) for a in arrays], self._ptr(out))
        else:
            status = getattr(self.lib, f"sk_{spec.name}")(
                ctypes.byref(self.params(params)), *[self._ptr(a) for a in arrays],
                self._ptr(out))
        return int(status), out.reshape(spec.output.shape).astype(np.float64)

    def reports_unachievable(self, spec: FunctionSpec, args: list, params: dict | None,
                             prepared: bool = False) -> bool:
        return self.call(spec, args, params, prepared=prepared)[0] == self.ERR_UNACHIEVABLE

    def euler_step(self, pose, u, dt, params=None, prepared: bool = False
                   ) -> tuple[int, np.ndarray]:
        pose = np.ascontiguousarray(pose, dtype=self.dtype).copy()
        u = np.ascontiguousarray(u, dtype=self.dtype)
        if prepared:
            status, pp = self.prepare(params)
            if status == 0:
                status = self.lib.sk_euler_step_prepared(ctypes.byref(pp), self._ptr(pose),
                                                         self._ptr(u), self.real(dt))
        else:
            status = self.lib.sk_euler_step(ctypes.byref(self.params(params)),
                                            self._ptr(pose), self._ptr(u), self.real(dt))
        return int(status), pose.astype(np.float64)

    def defaults(self) -> dict[str, float]:
        struct = self.params()
        return {p.name: getattr(struct, p.name) for p in self.model.robot.parameters}

    def comparisons(self) -> list:
        return []
