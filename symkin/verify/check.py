"""``symkin check``: every function of every available target against the 30-digit reference,
plus the model's identities, as a table of max relative errors.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symkin.derivation.evaluate import numeric_matrix
from symkin.derivation.model import KinematicModel
from symkin.errors import SymkinError
from symkin.files import temporary_folder
from symkin.printing.functions import function_specs
from symkin.runtime import generated_module, target_file
from symkin.targets.base import LiveNames, check_names, get
from symkin.targets.c.runner import CRunner
from symkin.targets.numpy.runner import NumpyRunner
from symkin.verify.achievable import achievability_rows
from symkin.verify.reference import (
    Sample,
    call_args,
    draw_samples,
    reference_output,
    relative_error,
)

__all__ = ["CheckRow", "run_check", "format_table", "TOLERANCE", "CHECK_TARGETS",
           "numpy_target"]

TOLERANCE = 1e-12
FD_TOLERANCE = 1e-6  # x kappa: finite differences of f, Richardson-extrapolated
FD_STEP = 1e-5
# the targets with a runner, in check's order (a view: a target registered later is in it)
CHECK_TARGETS = LiveNames(check_names)


@dataclass(frozen=True)
class CheckRow:
    check: str
    target: str
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)


def _check_defaults(model: KinematicModel, runners: list, source: Path | None) -> None:
    """The defaults a generated target carries must be the description's (``Robot.defaults``:
    the nominal values, calibrated ones where [calibration] gives them)."""
    expected = model.robot.defaults()
    for runner in runners:
        defaults = runner.defaults() if hasattr(runner, "defaults") else None
        if defaults is None:
            continue
        for p in model.robot.parameters:
            value = float(expected[p.symbol])
            got = defaults.get(p.name)
            single = runner.name.endswith("float")
            if got is None or abs(got - value) > (1e-6 if single else 1e-15) * max(1.0,
                                                                                 abs(value)):
                where = f"{source}/{model.robot.name}" if source else "the rendered files"
                raise SymkinError(f"{where}: the {runner.name} target's default for {p.name} "
                                  f"is {got}, the description says {value:.17g}: the files "
                                  "are stale (run 'symkin derive' again)")


def numpy_target(model: KinematicModel, generated: Path | None):
    """The generated NumPy module (kept separate so tests can substitute a broken one)."""
    return generated_module(model, "numpy", generated)


def _runners(model: KinematicModel, targets: list[str], generated: Path | None,
             folder: Path, notices: list[str]) -> list:
    """Each target's runners (``Target.runners``), in the order of ``targets``; the NumPy
    module is ``numpy_target``'s (the identities run on it too)."""
    runners = []
    for name in targets:
        if name not in CHECK_TARGETS:
            raise SymkinError(f"unknown target {name!r} for check "
                              f"(available: {', '.join(CHECK_TARGETS)})")
        if name == "numpy":
            runners.append(NumpyRunner(numpy_target(model, generated)))
            continue
        path = target_file(model, name, generated, folder)
        runners += get(name).runners(model, path, folder, notices)
    return runners


def _beyond_steering_limit(model: KinematicModel, spec, value: np.ndarray,
                           args: list | None = None) -> bool:
    """Whether the C target must refuse the sample with ERR_STEER_LIMIT: a steering input
    (``u`` or ``steering`` in ``args``) beyond its wheel's limit, or an IK whose computed
    angle (in the reference ``value``) is beyond it."""
    limits = {s: float(limit) for s, limit in model.robot.steer_limits.items()
              if limit is not None}
    for arg, array in zip(spec.arguments, args or []):
        if any(c in limits and abs(float(v)) > limits[c]
               for c, v in zip(arg.components, np.ravel(array))):
            return True
    if not spec.name.startswith("ik"):
        return False
    inputs = list(model.inputs)
    return any(abs(value[inputs.index(steer)]) > limit for steer, limit in limits.items())


def _fixed_admissible_twist(model: KinematicModel, sample) -> np.ndarray | None:
    """A twist the fixed wheels (at their actual, misaligned angles) allow: a combination of
    the null space of their sliding rows at the sample's parameters; None if only 0 is."""
    from symkin.derivation.wheels import sliding_row

    fixed = [w for w in model.robot.wheels if w.kind.fixed_axle]
    values = {p.symbol: sample.params[p.name] for p in model.robot.parameters}
    if not fixed:
        return sample.arrays["twist"]
    rows = np.vstack([numeric_matrix(sliding_row(w), values) for w in fixed])
    return _null_space_twist(rows, sample.arrays["twist"])


def _null_space_twist(rows: np.ndarray, coefficients: np.ndarray) -> np.ndarray | None:
    """A combination (``coefficients``) of the null space of ``rows``; None if only 0."""
    _, singular, vt = np.linalg.svd(rows)
    rank = int(np.sum(singular > 1e-12 * max(1.0, singular[0])))
    basis = vt[rank:]
    if not len(basis):
        return None
    return coefficients[: len(basis)] @ basis


def _contact_identities(model: KinematicModel, mod, sample, kappa: float, record) -> None:
    """What holds for the contact model: its FK solves the normal equations
    A^T (A xi - D u) + w B^T B xi = 0 at every input; and FK(IK(xi)) = xi for the twists that
    satisfy every wheel's constraints (at the sample's parameters, or with the misalignments
    at 0 where no motion satisfies them all, e.g. a misaligned skid-steer)."""
    rows = model.contact
    n_drv = len(model.speeds)
    p, a = sample.params, sample.arrays

    def numeric(params: dict, steering) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        values = {q.symbol: params[q.name] for q in model.robot.parameters}
        values.update(dict(zip(model.steers, np.ravel(steering))))
        scale = numeric_matrix(rows.scale, values)[0]
        return (numeric_matrix(rows.A, values), numeric_matrix(rows.B, values),
                values[rows.weight], scale)

    u = a["u"]
    xi = mod.fk_local(u, p)
    A, B, w, scale = numeric(p, u[n_drv:])
    target = A.T @ (scale * u[:n_drv])
    residual = A.T @ (A @ xi) - target + w * B.T @ (B @ xi)
    size = max(float(np.max(np.abs(target))), float(np.max(np.abs(A.T @ (A @ xi)))), 1e-300)
    record("contact: normal equations hold", float(np.max(np.abs(residual))) / size,
           TOLERANCE * kappa)
    zeroed = {**p, **{d.name: 0.0 for d in model.robot.parameters
                      if d.misalignment_of is not None}}

    def candidates():  # twists the fixed wheels allow, and those every wheel allows unsteered
        for params in (p, zeroed):
            yield params, _fixed_admissible_twist(model, Sample(params, a))
            if model.steers:
                B = numeric(params, np.zeros(len(model.steers)))[1]
                yield params, _null_space_twist(B, a["twist"])

    for params, twist in candidates():
        if twist is None:
            continue
        with warnings.catch_warnings():  # a steered contact IK may find it unachievable
            warnings.simplefilter("ignore")
            u = mod.ik_local(twist, params)
        A, B, w, scale = numeric(params, u[n_drv:])
        if B.size and np.max(np.abs(B @ twist)) > 1e-9 * max(1.0, np.max(np.abs(twist))):
            continue  # IK cannot satisfy every constraint here (e.g. parallel steering)
        record("FK(IK(xi)) = xi, xi satisfies every constraint",
               relative_error(mod.fk_local(u, params), twist), TOLERANCE * kappa)
        break


def _condition(mod, params: dict, steering: np.ndarray | None) -> float:
    """kappa = |J|_2 |J#|_2 at a configuration: how much a composition of IK and FK (or of
    J and J#) can amplify rounding. 1 for a well-proportioned robot; large where a driven
    wheel barely moves for some motion (its contact point near the centre of rotation)."""
    margs = {"steering": steering} if steering is not None else {}
    J, Js = mod.jacobian_ik(params=params, **margs), mod.jacobian_fk(params=params, **margs)
    return max(1.0, float(np.linalg.norm(J, 2) * np.linalg.norm(Js, 2)))


def _identities(model: KinematicModel, mod, samples: list) -> list[CheckRow]:
    """The model's identities on the NumPy module. Their tolerance is TOLERANCE times the
    sample's condition kappa (see ``_condition``): the rounding error such a composition can
    honestly have; the finite differences have FD_TOLERANCE times kappa (their truncation
    grows with the conditioning)."""
    steered = bool(model.steers)
    n_drv = len(model.speeds)
    worst: dict[str, tuple[float, float]] = {}  # name -> (error, tolerance) at the worst sample

    def record(name: str, err: float, tolerance: float) -> None:
        err = err if np.isfinite(err) else float("inf")
        old = worst.get(name)
        if old is None or err / tolerance > old[0] / old[1]:
            worst[name] = (err, tolerance)

    for s in samples:
        p, a = s.params, s.arrays
        margs = {"steering": a["steering"]} if steered else {}
        J, Js = mod.jacobian_ik(params=p, **margs), mod.jacobian_fk(params=p, **margs)
        kappa = _condition(mod, p, a["steering"] if steered else None)
        if model.contact is not None:
            _contact_identities(model, mod, s, kappa, record)
        elif model.sigma is not None and not steered:
            values = {q.symbol: p[q.name] for q in model.robot.parameters}
            sigma = numeric_matrix(model.sigma, values)
            record("J# J Sigma = Sigma", relative_error(Js @ J @ sigma, sigma),
                   TOLERANCE * kappa)
            if n_drv == sigma.shape[1]:
                record("J J# = I", relative_error(J @ Js, np.eye(n_drv)), TOLERANCE * kappa)
        # FK o IK on admissible twists: those FK produces, or (independently steered wheels
        # over-constraining the body) those the fixed wheels allow, for which IK steers the
        # other wheels consistently; the contact model's are checked above
        twist = None if model.contact is not None else mod.fk_local(a["u"], p) \
            if model.sigma is not None else _fixed_admissible_twist(model, s)
        if twist is not None:
            u = mod.ik_local(twist, p)
            kappa_ik = _condition(mod, p, u[n_drv:] if steered else None)
            record("FK(IK(xi)) = xi, xi admissible",
                   relative_error(mod.fk_local(u, p), twist), TOLERANCE * kappa_ik)
            c, si = np.cos(a["pose"][2]), np.sin(a["pose"][2])
            qdot = np.array([c * twist[0] - si * twist[1], si * twist[0] + c * twist[1],
                             twist[2]])
            record("FK_global(IK_global(q_dot)) = q_dot",
                   relative_error(mod.fk_global(a["pose"], mod.ik_global(a["pose"], qdot, p),
                                                p), qdot), TOLERANCE * kappa_ik)
        for name, fn, index in (("dfdq", mod.dfdq, 0), ("dfdu", mod.dfdu, 1)):
            base = [a["pose"], a["u"]]

            def central(k: int, h: float, base=base, index=index, p=p) -> np.ndarray:
                plus, minus = [b.copy() for b in base], [b.copy() for b in base]
                plus[index][k] += h
                minus[index][k] -= h
                return (mod.fk_global(*plus, p) - mod.fk_global(*minus, p)) / (2 * h)

            # Richardson's extrapolation of central differences (error O(h^4)): near a
            # singular steering the derivatives vary fast and plain central differences
            # are off by (kappa h)^2
            h = FD_STEP
            cols = [(4 * central(k, h / 2) - central(k, h)) / 3
                    for k in range(len(base[index]))]
            record(f"{name} = finite differences of f",
                   relative_error(fn(a["pose"], a["u"], p), np.stack(cols, axis=-1)),
                   FD_TOLERANCE * kappa)
    return [CheckRow(name, "numpy", err, tolerance) for name, (err, tolerance) in worst.items()]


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
    specs = function_specs(model)
    # every function and its _prepared variant are compared with the same references
    references = {spec.name: [reference_output(model, spec, s) for s in draws]
                  for spec in specs}
    # the rounding a double evaluation may honestly have grows with the conditioning of the
    # matrix J# inverts (wheels almost on one line, a wheel near the centre of rotation)
    kappas = [max(1.0, float(np.linalg.norm(ik, 2) * np.linalg.norm(fk, 2)))
              for ik, fk in zip(references["jacobian_ik"], references["jacobian_fk"])]
    kappas_ik = kappas if model.inverse.kind != "contact" else [
        max(kappa, _normal_equations_condition(fk, model.inverse.rank))
        for kappa, fk in zip(kappas, references["jacobian_fk"])]
    rows = []
    with temporary_folder("symkin-check-") as tmp:
        try:
            rows = _check_in(model, draws, specs, references, (kappas, kappas_ik), targets,
                             generated, tmp, notices)
        except SymkinError as exc:  # the user never saw the temporary folder: name the file
            raise SymkinError(_untemporary(str(exc), tmp, model)) from None
        except OSError as exc:  # e.g. a full $TMPDIR while rendering or compiling
            text = f"{exc.filename or tmp}: {exc.strerror or exc}"
            raise SymkinError(_untemporary(text, tmp, model)) from None
        finally:
            notices[:] = [_untemporary(n, tmp, model) for n in notices]
    return rows


def _untemporary(text: str, tmp: Path, model: KinematicModel) -> str:
    """``text`` with each path in a temporary folder of symkin's (``tmp``, or one a target's
    runner made beside it: ``$TMPDIR/symkin-*``) written as the file's name and the
    description it was rendered from."""
    source = model.robot.source
    folder = re.escape(str(tmp.parent)) + r"[/\\]symkin-[^/\\\s:'\"]+"
    return re.sub(folder + r"[/\\]?([^\s:'\"]*)",
                  lambda m: f"{m.group(1) or 'the files'} (rendered from {source})", text)


def _normal_equations_condition(jsharp: np.ndarray, rank: int) -> float:
    """kappa(K)^2 over K's ``rank`` largest singular values, K = J# the contact FK (3 x n): the
    contact inverse solves normal equations ((K^T K)^-1 K^T, K^T (K K^T)^-1), whose rounding
    grows with the square of K's condition."""
    singular = np.linalg.svd(np.asarray(jsharp, dtype=float), compute_uv=False)[:rank]
    return float((singular[0] / singular[-1]) ** 2)


def _check_in(model: KinematicModel, draws: list, specs: list,
              references: dict[str, list[np.ndarray]],
              conditions: tuple[list[float], list[float]], targets: list[str],
              generated: Path | None, tmp: Path, notices: list[str]) -> list[CheckRow]:
    """``run_check``'s comparisons, with ``tmp`` the folder the targets are rendered into,
    ``references`` each function's reference outputs at ``draws`` and ``conditions`` the
    samples' kappas: of every function, and of the IK (the contact inverse's are squared)."""
    kappas, kappas_ik = conditions
    rows: list[CheckRow] = []
    runners = _runners(model, targets, generated, tmp, notices)
    _check_defaults(model, runners, generated)
    # every function, then its _prepared variant (prepare(params) in place of params)
    for prepared, spec in [(p, spec) for p in (False, True) for spec in specs]:
        refs = references[spec.name]
        for runner in runners:
            worst = (0.0, TOLERANCE)
            if not getattr(runner, "functions", False):
                continue
            spec_kappas = kappas_ik if spec.name in ("ik_local", "ik_global") else kappas
            for s, ref, kappa in zip(draws, refs, spec_kappas):
                status, value = runner.call(spec, call_args(spec, s), s.params,
                                            prepared=prepared)
                if status == CRunner.ERR_STEER_LIMIT and _beyond_steering_limit(
                        model, spec, ref, call_args(spec, s)):
                    continue  # the C target refuses it, as it must
                if status == CRunner.ERR_UNACHIEVABLE and spec.unachievable:
                    status = 0  # the nearest achievable twist's inputs, written all the same
                err = relative_error(value, ref) if status == 0 else float("inf")
                if err / (TOLERANCE * kappa) > worst[0] / worst[1]:
                    worst = (err, TOLERANCE * kappa)
            rows.append(CheckRow(spec.name + ("_prepared" if prepared else ""),
                                 runner.name, *worst))
    rows += [CheckRow(*row) for row in achievability_rows(model, runners, draws, kappas_ik,
                                                          TOLERANCE)]
    rows += _comparison_rows(runners, notices)
    numpy_runner = next((r for r in runners if r.name == "numpy"), None)
    if numpy_runner is not None:
        with warnings.catch_warnings():
            # the identities hold beyond steering limits too (an admissible twist may need
            # more steering than a wheel allows): the module's flag is not a failure here
            warnings.simplefilter("ignore", numpy_runner.module.SteeringLimitWarning)
            rows += _identities(model, numpy_runner.module, draws)
    return rows


def _comparison_rows(runners: list, notices: list[str]) -> list[CheckRow]:
    """The rows runners compute themselves (MJCF: its wheel rows against J and C1); a row
    with problems fails, and its problems become notices."""
    rows = []
    for runner in runners:
        for c in runner.comparisons() if hasattr(runner, "comparisons") else ():
            notices += [f"{runner.name}: {problem}" for problem in c.problems]
            error = math.inf if c.problems else relative_error(c.got, c.expected)
            rows.append(CheckRow(c.check, runner.name, error, c.tolerance))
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
    contact = "; the contact IK: kappa(K)^2, K = J#" if model.inverse.kind == "contact" else ""
    lines.append("  (tolerance 1e-12 x kappa, kappa = |J|_2 |J#|_2 at the worst sample" + contact
                 + "; finite differences 1e-6 x kappa" + ("; MJCF 1e-8, 9 digits" if "mjcf"
                                                           in targets else "") + ")")
    failed = [r for r in rows if not r.passed]
    lines.append(f"  all {len(rows)} checks pass" if not failed else
                 "  {} of {} checks FAIL: {}".format(
                     len(failed), len(rows),
                     ", ".join(f"{r.check} ({r.target})" for r in failed)))
    return "\n".join(lines)
