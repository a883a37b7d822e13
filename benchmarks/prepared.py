"""The parameter stage measured: NumPy and CasADi, prepared against direct and against peers.

* NumPy, mecanum ``fk_global`` at a batch of 1e6: with a prepared scalar parameter set against
  the hand-written nominal closed form (the paper's eq. 93 rotated into the world frame); with
  per-sample misalignments against ``lambdify(cse=True)`` of the same expression; the
  prepared one against the trigonometric floor (np.cos and np.sin of the same heading array,
  into preallocated arrays: issue 28's goal).
* CasADi, mecanum ``fk_global`` and ``euler_step``: instructions and time per call of the
  direct Function and of its ``_prepared`` variant (what an MPC evaluates at each shooting
  node), one sample and ``map`` over a batch.
"""

from __future__ import annotations

import tempfile
import timeit
from pathlib import Path

import numpy as np

from benchmarks import persample
from benchmarks.timing import best_times
from symkin import derive, load_robot
from symkin.derivation.model import POSE
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import numpy as numpy_target

NUMPY_BATCH = 1_000_000
TRIG = "np.cos(theta) and np.sin(theta) alone"
# issue 28's trigonometric floor: the two calls every fk_global makes, into preallocated arrays
TRIG_IN_PLACE = "np.cos(theta, out=) and np.sin(theta, out=) alone (the floor)"
FLOOR_GOAL = 1.35  # issue 28: prepared fk_global at 1e6 / the floor, at most


def _best(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def hand_fk_global(pose: np.ndarray, u: np.ndarray, L: float = 0.2, W: float = 0.225
                   ) -> np.ndarray:
    """The paper's eq. (93) typed by hand and rotated into the world frame: what a user writes
    without symkin, for the nominal (aligned) robot."""
    theta = pose[..., 2]
    u1, u2, u3, u4 = u[..., 0], u[..., 1], u[..., 2], u[..., 3]
    vx = (u1 + u2 + u3 + u4) / 4
    vy = (-u1 + u2 + u3 - u4) / 4
    omega = (-u1 + u2 - u3 + u4) / (4 * (L + W))
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * vx - s * vy, s * vx + c * vy, omega], axis=-1)


def numpy_rows(batch: int = NUMPY_BATCH) -> dict:
    """ns/sample of each implementation (best of 7, alternating), the ratios, and the share
    of the two trigonometric calls every implementation makes."""
    model = derive(load_robot("mecanum"))
    folder = Path(tempfile.mkdtemp(prefix="symkin-bench-prepared-"))
    (path,) = write_files(folder, numpy_target.render(model))
    mod = load_module(path)
    rng = np.random.default_rng(0)
    pose, u = rng.normal(size=(batch, 3)), rng.normal(size=(batch, 4))
    nominal = mod.prepare()
    deltas = {name: rng.uniform(-0.03, 0.03, batch) for name in mod.PARAM_NAMES
              if name.startswith("delta_")}
    per_sample = mod.prepare(deltas)
    defaults = dict(mod.DEFAULT_PARAMS)
    lam = persample.lambdified(model.fk_global, [*POSE, *model.inputs, *model.parameters])
    arguments = [pose[..., 0], pose[..., 1], pose[..., 2], *u.T,
                 *[deltas.get(p.name, defaults[p.name]) for p in model.parameters]]

    def lambdified():
        return lam(*arguments)

    expected = hand_fk_global(pose, u, defaults["L"], defaults["W"])
    assert np.allclose(mod.fk_global(pose, u, nominal), expected, rtol=1e-13, atol=1e-13)
    assert np.allclose(mod.fk_global(pose, u, deltas), lambdified(), rtol=1e-12, atol=1e-13)
    assert np.allclose(mod.fk_global(pose, u, per_sample), lambdified(), rtol=1e-12,
                       atol=1e-13)
    theta = pose[..., 2]  # the strided view every implementation reads
    cos, sin = np.empty(batch), np.empty(batch)

    def trig_in_place():
        np.cos(theta, out=cos)
        np.sin(theta, out=sin)

    cases = {
        "hand-written eq. (93) rotated, nominal": lambda: hand_fk_global(pose, u),
        "symkin fk_global, prepare(nominal)": lambda: mod.fk_global(pose, u, nominal),
        "symkin fk_global, nominal params": lambda: mod.fk_global(pose, u),
        "lambdify(cse=True), per-sample misalignments": lambdified,
        "symkin fk_global, per-sample misalignments": lambda: mod.fk_global(pose, u, deltas),
        "symkin fk_global, prepare(per-sample misalignments)":
            lambda: mod.fk_global(pose, u, per_sample),
        TRIG: lambda: (np.cos(theta), np.sin(theta)),
        TRIG_IN_PLACE: trig_in_place,
    }
    times = best_times(cases, rounds=9, round_seconds=0.1)  # alternating, each one's best
    ns = {name: t / batch * 1e9 for name, t in times.items()}
    return {"batch": batch, "ns": ns}


def casadi_rows() -> list[list[str]]:
    """Mecanum: CasADi instructions and µs per call of fk_global / euler_step against their
    _prepared variants (one sample; map over 10,000)."""
    import casadi as ca

    from symkin.targets import casadi as casadi_target

    model = derive(load_robot("mecanum"))
    folder = Path(tempfile.mkdtemp(prefix="symkin-bench-prepared-casadi-"))
    (path,) = write_files(folder, casadi_target.render(model))
    cmod = load_module(path)
    pv = cmod.params_vector({"delta_front_left": 0.01, "delta_rear_right": -0.02})
    pp = cmod.prepare(pv)
    pose, u = ca.DM([0.1, -0.2, 0.3]), ca.DM([0.4, 0.5, 0.6, 0.1])
    batch = 10_000
    rows = []
    for name, args in (("fk_global", (pose, u)), ("euler_step", (pose, u, 0.01))):
        direct, prepared = getattr(cmod, name), getattr(cmod, f"{name}_prepared")
        assert np.allclose(np.array(direct(*args, pv)), np.array(prepared(*args, pp)),
                           rtol=1e-14, atol=1e-15)
        # plain Functions on both sides (the direct one's Python wrapper fills defaults)
        plain = ca.Function(direct)
        t_direct = _best(lambda f=plain, a=args: f(*a, pv), number=2000)
        t_prepared = _best(lambda f=prepared, a=args: f(*a, pp), number=2000)
        reps = [ca.repmat(ca.DM(a), 1, batch) for a in args]
        mapped_d, mapped_p = plain.map(batch), prepared.map(batch)
        pv_rep, pp_rep = ca.repmat(pv, 1, batch), ca.repmat(pp, 1, batch)
        t_map_d = _best(lambda f=mapped_d, a=reps, v=pv_rep: f(*a, v), number=3, repeat=3)
        t_map_p = _best(lambda f=mapped_p, a=reps, v=pp_rep: f(*a, v), number=3, repeat=3)
        rows.append([name, str(plain.n_instructions()), str(prepared.n_instructions()),
                     f"{t_direct * 1e6:.2f}", f"{t_prepared * 1e6:.2f}",
                     f"{t_prepared / t_direct:.2f}", f"{t_map_d / batch * 1e9:.0f}",
                     f"{t_map_p / batch * 1e9:.0f}", f"{t_map_p / t_map_d:.2f}"])
    return rows
