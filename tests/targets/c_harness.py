"""Build a generated C header into a shared library and call it through ctypes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symkin.files import write_files
from symkin.printing.functions import function_specs
from symkin.targets import c as c_target
from symkin.targets.c.runner import STRICT_C_FLAGS as STRICT
from symkin.targets.c.runner import CRunner
from symkin.verify.reference import call_numpy

__all__ = ["STRICT", "CLibrary", "write_header", "check_program", "beyond_steering_limit",
           "not_achievable", "twist_miss"]


def write_header(model, folder: Path, precision: str = "double") -> Path:
    (path,) = write_files(folder, c_target.render(model, precision))
    return path


class CLibrary(CRunner):
    """CRunner called by function name, as the tests read best."""

    def __init__(self, model, folder: Path, precision: str = "double"):
        header = write_header(model, folder)
        super().__init__(model, folder, precision, header=header)
        self.specs = {s.name: s for s in function_specs(model)}

    def call(self, name, *args, params=None, fill=np.nan, prepared=False):  # type: ignore[override]
        return super().call(self.specs[name], list(args), params, fill, prepared=prepared)


def beyond_steering_limit(model, spec, args, expected) -> bool:
    """Whether the C function must return ERR_STEER_LIMIT: a steering input (``u`` or
    ``steering``) beyond its wheel's limit, or an IK whose angle (``expected``) is beyond it."""
    limits = {s: float(limit) for s, limit in model.robot.steer_limits.items()
              if limit is not None}
    for arg, values in zip(spec.arguments, args):
        if any(c in limits and abs(float(v)) > limits[c]
               for c, v in zip(arg.components, np.ravel(values))):
            return True
    inputs = list(model.inputs)
    return spec.name.startswith("ik") and any(
        abs(float(np.ravel(expected)[inputs.index(s)])) > limit for s, limit in limits.items())


def twist_miss(numpy_module, spec, args, result, params) -> float:
    """How far FK of an IK ``result`` misses the twist the IK was asked for, relative (the
    NumPy module's FK, checked against the model elsewhere); 0 for an IK that cannot miss."""
    if not spec.unachievable:
        return 0.0
    if spec.name == "ik_local":
        asked, got = args[0], numpy_module.fk_local(result, params)
    else:
        asked, got = args[1], numpy_module.fk_global(args[0], result, params)
    return float(np.linalg.norm(asked - got) / np.linalg.norm(asked))


def not_achievable(numpy_module, spec, args, expected, params) -> bool:
    """Whether the C IK must return ERR_UNACHIEVABLE (outputs written): the contact inverse
    asked for a twist that FK of its result (``expected``, the NumPy module's) misses by far
    more than either precision's tolerance."""
    return twist_miss(numpy_module, spec, args, expected, params) > 1e-3


def _c_array(values) -> str:
    return "{" + ", ".join(format(float(v), ".17g") for v in np.ravel(values)) + "}"


def check_program(model, numpy_module, samples, tolerance: float) -> str:
    """A C program that calls every function and its _prepared variant on ``samples`` and
    compares each output with the NumPy module's value (embedded as literals); prints one line
    and exits with the number of mismatches. Samples beyond a steering limit (given or
    computed) expect the error code."""
    name = model.robot.name
    prefix = name.upper()
    real = f"{prefix}_REAL"
    body = []
    for k, s in enumerate(samples):
        params = s.params
        body.append(f"    {name}_params_default(&p);")
        body += [f"    p.{pn} = ({real}){format(v, '.17g')};" for pn, v in params.items()]
        body.append(f"    if ({name}_prepare(&p, &pp) != {prefix}_OK) {{ fails++; "
                    f'printf("prepare sample {k} failed\\n"); }}')
        for spec, variant in [(spec, v) for spec in function_specs(model)
                              for v in ("", "_prepared")]:
            args = [np.asarray(a, float) for a in (s.arrays[a.name] for a in spec.arguments)]
            expected = np.ravel(call_numpy(getattr(numpy_module, spec.name), spec, args, params))
            limit_hit = beyond_steering_limit(model, spec, args, expected)
            missed = not_achievable(numpy_module, spec, args, expected, params)
            decl = []
            for i, a in enumerate(args):
                decl.append(f"static const {real} a{k}_{spec.name}_{i}[] = {_c_array(a)};")
            body += ["    {"] + ["        " + d for d in decl]
            body.append(f"        static const double e[] = {_c_array(expected)};")
            body.append(f"        {real} out[{expected.size}];")
            context = "&pp" if variant else "&p"
            call = ", ".join([context] + [f"a{k}_{spec.name}_{i}" for i in range(len(args))]
                             + ["out"])
            body.append(f"        int status = {name}_{spec.name}{variant}({call});")
            if limit_hit:
                body.append(f'        if (status != {prefix}_ERR_STEER_LIMIT) {{ fails++; '
                            f'printf("{spec.name}{variant} sample {k}: status %d\\n", status); }}')
            else:
                ok = f"{prefix}_ERR_UNACHIEVABLE" if missed else f"{prefix}_OK"
                body.append(f"        if (status != {ok} || "
                            f"max_rel(out, e, {expected.size}) > {tolerance!r}) {{ fails++; "
                            f'printf("{spec.name}{variant} sample {k}: status %d err %g\\n", '
                            f"status, max_rel(out, e, {expected.size})); }}")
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
        f"    {name}_params_t p; {name}_prepared_t pp; int fails = 0, checks = 0;",
        *body,
        f'    printf("{name}: %d checks, %d mismatches\\n", checks, fails);',
        "    return fails;",
        "}",
    ]) + "\n"
