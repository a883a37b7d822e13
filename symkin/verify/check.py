"""``symkin check``: every function of every available target against the 30-digit reference,
plus the model's identities, as a table of max relative errors.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.files import write_files
from symkin.printing.functions import function_specs
from symkin.verify.reference import call_args, draw_samples, reference_output, relative_error
from symkin.verify.runners import CasadiRunner, CRunner, NumpyRunner, find_c_compiler, load_module

__all__ = ["CheckRow", "run_check", "format_table", "TOLERANCE", "CHECK_TARGETS",
           "numpy_target"]

TOLERANCE = 1e-12
FD_TOLERANCE = 1e-6
CHECK_TARGETS = ("numpy", "casadi", "c")


@dataclass(frozen=True)
class CheckRow:
    check: str
    target: str
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)


def _generated_or_rendered(model: KinematicModel, generated: Path | None, target: str,
                           filename: str, folder: Path) -> Path:
    """The target's file from ``generated/<robot>/`` if given, else freshly rendered."""
    from symkin.targets import render_targets

    if generated is not None:
        path = generated / model.robot.name / filename
        if not path.is_file():
            raise SymkinError(f"{path}: not generated (run 'symkin derive {model.robot.name} "
                              f"--emit {target} --out {generated}')")
        return path
    (path,) = write_files(folder, render_targets(model, [target]))
    return path


def numpy_target(model: KinematicModel, generated: Path | None):
    """The generated NumPy module (kept separate so tests can substitute a broken one)."""
    with tempfile.TemporaryDirectory(prefix="symkin-check-") as folder:
        path = _generated_or_rendered(model, generated, "numpy",
                                      f"{model.robot.name}_numpy.py", Path(folder))
        return load_module(path)  # executed on import: the file may go


def _runners(model: KinematicModel, targets: list[str], generated: Path | None,
             folder: Path, notices: list[str]) -> list:
    runners = []
    for target in targets:
        if target == "numpy":
            runners.append(NumpyRunner(numpy_target(model, generated)))
        elif target == "casadi":
            path = _generated_or_rendered(model, generated, "casadi",
                                          f"{model.robot.name}_casadi.py", folder)
            runners.append(CasadiRunner(load_module(path)))
        elif target == "c":
            if find_c_compiler() is None:
                notices.append("c: skipped, no C compiler (cc, gcc or clang) found")
                continue
            header = _generated_or_rendered(model, generated, "c", f"{model.robot.name}.h",
                                            folder)
            try:
                runners.append(CRunner(model, folder / "c", header=header))
            except RuntimeError as exc:  # the header does not compile: every C check fails
                notices.append(f"c: {str(exc).splitlines()[0]}")
                runners.append(_Broken("c"))
        else:
            raise SymkinError(f"unknown target {target!r} for check "
                              f"(available: {', '.join(CHECK_TARGETS)})")
    return runners


class _Broken:
    """A target that could not be built: every call fails."""

    def __init__(self, name: str):
        self.name = name

    def call(self, spec, args, params):
        return -99, np.full(spec.output.shape, np.nan)


def _beyond_steering_limit(model: KinematicModel, spec, value: np.ndarray) -> bool:
    if not spec.name.startswith("ik"):
        return False
    inputs = list(model.inputs)
    return any(w.steer_limit is not None
               and abs(value[inputs.index(w.steer)]) > float(w.steer_limit)
               for w in model.robot.steered)


def _identities(model: KinematicModel, mod, samples: list) -> list[CheckRow]:
    steered = bool(model.steers)
    n_drv = len(model.speeds)
    worst: dict[str, float] = {}

    def record(name: str, err: float) -> None:
        err = err if np.isfinite(err) else float("inf")
        worst[name] = max(worst.get(name, 0.0), err)

    for s in samples:
        p, a = s.params, s.arrays
        margs = {"steering": a["steering"]} if steered else {}
        J, Js = mod.jacobian_ik(params=p, **margs), mod.jacobian_fk(params=p, **margs)
        if model.sigma is not None and not steered:
            sigma = np.array(model.sigma.tolist(), dtype=float)
            record("J# J Sigma = Sigma", relative_error(Js @ J @ sigma, sigma))
            if n_drv == sigma.shape[1]:
                record("J J# = I", relative_error(J @ Js, np.eye(n_drv)))
        # FK o IK on admissible twists: the twists that FK produces
        twist = mod.fk_local(a["u"], p)
        record("FK(IK(xi)) = xi, xi admissible",
               relative_error(mod.fk_local(mod.ik_local(twist, p), p), twist))
        qdot = mod.fk_global(a["pose"], a["u"], p)
        record("FK_global(IK_global(q_dot)) = q_dot",
               relative_error(mod.fk_global(a["pose"], mod.ik_global(a["pose"], qdot, p), p),
                              qdot))
        for name, fn, index in (("dfdq", mod.dfdq, 0), ("dfdu", mod.dfdu, 1)):
            base = [a["pose"], a["u"]]
            h = 1e-6
            cols = []
            for k in range(len(base[index])):
                plus, minus = [b.copy() for b in base], [b.copy() for b in base]
                plus[index][k] += h
                minus[index][k] -= h
                cols.append((mod.fk_global(*plus, p) - mod.fk_global(*minus, p)) / (2 * h))
            record(f"{name} = finite differences of f",
                   relative_error(fn(a["pose"], a["u"], p), np.stack(cols, axis=-1)))
    return [CheckRow(name, "numpy", err, FD_TOLERANCE if "finite" in name else TOLERANCE)
            for name, err in worst.items()]


def run_check(model: KinematicModel, samples: int = 20, seed: int = 0,
              generated: Path | None = None, targets: list[str] | None = None,
              notices: list[str] | None = None) -> list[CheckRow]:
    """Compare every function of each target with the 30-digit reference on seeded samples.

    A target that is not available (no C compiler) is left out with a line in ``notices``.
    An IK beyond a steering limit must return the C error code (the NumPy and CasADi modules
    return the angle).
    """
    notices = [] if notices is None else notices
    targets = list(targets or CHECK_TARGETS)
    draws = draw_samples(model, samples, seed)
    rows = []
    with tempfile.TemporaryDirectory(prefix="symkin-check-") as tmp:
        runners = _runners(model, targets, generated, Path(tmp), notices)
        for spec in function_specs(model):
            refs = [reference_output(model, spec, s) for s in draws]
            for runner in runners:
                worst = 0.0
                for s, ref in zip(draws, refs):
                    status, value = runner.call(spec, call_args(spec, s), s.params)
                    if status == CRunner.ERR_STEER_LIMIT and _beyond_steering_limit(
                            model, spec, ref):
                        continue  # the C target refuses it, as it must
                    err = relative_error(value, ref) if status == 0 else float("inf")
                    worst = max(worst, err)
                rows.append(CheckRow(spec.name, runner.name, worst, TOLERANCE))
        numpy_runner = next((r for r in runners if r.name == "numpy"), None)
        if numpy_runner is not None:
            rows += _identities(model, numpy_runner.module, draws)
    return rows


def format_table(model: KinematicModel, rows: list[CheckRow]) -> str:
    """A grid: one line per function or identity, one column per target (max relative error,
    and FAIL where it exceeds the tolerance)."""
    targets = list(dict.fromkeys(r.target for r in rows))
    checks = list(dict.fromkeys(r.check for r in rows))
    cell = {(r.check, r.target): r for r in rows}
    width = max(len(c) for c in checks)
    head = f"{model.robot.name}: max relative error".ljust(width + 2)
    lines = [head + "".join(f"  {t:>16}" for t in targets) + "  tolerance"]
    for check in checks:
        line = f"  {check}".ljust(width + 2)
        tolerance = 0.0
        for t in targets:
            r = cell.get((check, t))
            if r is None:
                line += f"  {'-':>16}"
                continue
            tolerance = r.tolerance
            line += f"  {r.error:>10.2e} {'ok' if r.passed else 'FAIL':>5}"
        lines.append(line + f"  {tolerance:9.0e}")
    failed = [r for r in rows if not r.passed]
    lines.append(f"  all {len(rows)} checks pass" if not failed else
                 "  {} of {} checks FAIL: {}".format(
                     len(failed), len(rows),
                     ", ".join(f"{r.check} ({r.target})" for r in failed)))
    return "\n".join(lines)
