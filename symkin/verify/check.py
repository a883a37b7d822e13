"""``symkin check``: every function of every available target against the reference, plus the
model's identities, as a table of max relative errors.
"""

from __future__ import annotations

import importlib.util
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.files import write_files
from symkin.printing.functions import function_specs
from symkin.verify.reference import (
    call_args,
    call_numpy,
    draw_samples,
    reference_output,
    relative_error,
)

__all__ = ["CheckRow", "run_check", "load_numpy_module", "format_table", "TOLERANCE"]

TOLERANCE = 1e-12
FD_TOLERANCE = 1e-6


@dataclass(frozen=True)
class CheckRow:
    check: str
    target: str
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)


def load_numpy_module(path: Path) -> ModuleType:
    """Import a generated NumPy module from its file."""
    name = f"_symkin_generated_{path.stem}_{abs(hash(str(path.resolve())))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def numpy_target(model: KinematicModel, generated: Path | None) -> ModuleType:
    """The generated NumPy module: from ``generated/<robot>/`` if given, else rendered now."""
    from symkin.targets import numpy as numpy_target_module

    if generated is not None:
        path = generated / model.robot.name / f"{model.robot.name}_numpy.py"
        if not path.is_file():
            raise SymkinError(f"{path}: no generated NumPy module (run 'symkin derive "
                              f"{model.robot.name} --emit numpy --out {generated}')")
        return load_numpy_module(path)
    with tempfile.TemporaryDirectory(prefix="symkin-check-") as folder:
        (path,) = write_files(Path(folder), numpy_target_module.render(model))
        return load_numpy_module(path)  # executed on import: the file may go


def _identities(model: KinematicModel, mod: ModuleType, samples: list) -> list[CheckRow]:
    rows: list[CheckRow] = []
    steered = bool(model.steers)
    n_drv = len(model.speeds)
    worst: dict[str, float] = {}

    def record(name: str, err: float) -> None:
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
        u_back = mod.ik_local(twist, p)
        record("FK(IK(xi)) = xi, xi admissible", relative_error(mod.fk_local(u_back, p), twist))
        qdot = mod.fk_global(a["pose"], a["u"], p)
        record("FK_global(IK_global(q_dot)) = q_dot",
               relative_error(mod.fk_global(a["pose"], mod.ik_global(a["pose"], qdot, p), p),
                              qdot))
        for name, fn, index in (("dfdq", mod.dfdq, 0), ("dfdu", mod.dfdu, 1)):
            base = [a["pose"], a["u"]]
            x0 = base[index]
            h = 1e-6
            cols = []
            for k in range(len(x0)):
                plus, minus = [b.copy() for b in base], [b.copy() for b in base]
                plus[index][k] += h
                minus[index][k] -= h
                cols.append((mod.fk_global(*plus, p) - mod.fk_global(*minus, p)) / (2 * h))
            record(f"{name} = finite differences of f",
                   relative_error(fn(a["pose"], a["u"], p), np.stack(cols, axis=-1)))
    for name, err in worst.items():
        tol = FD_TOLERANCE if "finite" in name else TOLERANCE
        rows.append(CheckRow(name, "numpy", err, tol))
    return rows


def run_check(model: KinematicModel, samples: int = 20, seed: int = 0,
              generated: Path | None = None,
              targets: dict[str, Callable[[str], Callable]] | None = None) -> list[CheckRow]:
    """Compare every function of each target with the 30-digit reference on seeded samples.

    ``targets`` maps a target name to a lookup ``function name -> callable``; by default the
    NumPy module (from ``generated`` if given).
    """
    mod = numpy_target(model, generated)
    if targets is None:
        targets = {"numpy": lambda name: getattr(mod, name)}
    draws = draw_samples(model, samples, seed)
    rows = []
    for spec in function_specs(model):
        refs = [reference_output(model, spec, s) for s in draws]
        for target, lookup in targets.items():
            fn = lookup(spec.name)
            err = max(
                relative_error(call_numpy(fn, spec, call_args(spec, s), s.params), ref)
                for s, ref in zip(draws, refs)
            )
            rows.append(CheckRow(spec.name, target, err, TOLERANCE))
    rows += _identities(model, mod, draws)
    return rows


def format_table(model: KinematicModel, rows: list[CheckRow]) -> str:
    width = max(len(r.check) for r in rows)
    lines = [f"{model.robot.name}: {'check'.ljust(width)}  target  max rel. error  tolerance  "
             "result"]
    for r in rows:
        lines.append(f"{' ' * len(model.robot.name)}  {r.check.ljust(width)}  {r.target:<6}  "
                     f"{r.error:14.3e}  {r.tolerance:9.0e}  {'pass' if r.passed else 'FAIL'}")
    failed = sum(not r.passed for r in rows)
    verdict = f"all {len(rows)} checks pass" if not failed else \
        f"{failed} of {len(rows)} checks FAIL"
    lines.append(f"{' ' * len(model.robot.name)}  {verdict}")
    return "\n".join(lines)
