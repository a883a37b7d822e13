"""The inverse of the contact model (``robot.inverse = "contact"``).

The contact FK is linear in the wheel speeds, xi = K u with K = (A^T A + w B^T B)^-1 A^T D
(3 x n, ``derivation.contact``). Its inverse is the Moore-Penrose inverse u = K^+ xi for the
structural rank r of K: the numeric rank at generic geometry with every misalignment at its
nominal value 0 (a misalignment is a small perturbation: a skid-steer whose K reaches rank 3
only through delta != 0 would need huge wheel speeds for a sideways twist, and its K K^T would
be singular at delta = 0). FK(IK(xi)) = xi wherever xi is achievable (in the range of K) and
u is the preimage of least norm; elsewhere FK(IK(xi)) = K K^+ xi is the achievable twist
nearest to xi (Euclidean norm over [vx, vy, omega], each in its SI unit).

    r = 3 = n:          K^+ = K^-1
    r = 3 < n:          K^+ = K^T (K K^T)^-1                 (every twist achievable)
    r = n < 3:          K^+ = (K^T K)^-1 K^T                 (e.g. a misaligned axle)
    r < min(3, n):      K = S^T K_S when the twist components outside the selection S are
                        never produced at nominal (a skid-steer: vy), K^+ = K_S^T (K_S K_S^T)^-1 S;
                        else the full-rank factorisation K = F C with F = r independent
                        columns of K: K^+ = C^T (C C^T)^-1 (F^T F)^-1 F^T

The selection is preferred where it applies: at nominal both are the exact Moore-Penrose
inverse, and under a misalignment it still reproduces the selected components exactly (a
misaligned skid-steer drives the requested vx and omega and crabs in vy), where the
factorisation would err in every component.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from symkin.derivation import numeric
from symkin.derivation.inverse import entry_terms, gram, inverse
from symkin.derivation.staged import Staged, TermNamer

__all__ = ["InverseSolution", "ROLLING", "contact_inverse", "structural_rank"]

_RANK_TOL = 1e-9
_TWIST = ("vx", "vy", "omega")


@dataclass(frozen=True)
class InverseSolution:
    """How the IK is derived: ``kind`` "rolling" (u = J xi) or "contact" (u = K^+ xi),
    ``rank`` the structural rank of K (3 for the rolling IK), ``rule`` and ``latex`` the
    formula (printed in every output), ``steps`` the Newton steps on the steering of a
    steered contact robot (``derivation.steered_inverse``; 0 otherwise)."""

    kind: str
    rank: int
    rule: str
    latex: str
    steps: int = 0

    @property
    def partial(self) -> bool:
        """Whether some twists are not achievable (the IK then returns the nearest one)."""
        return self.kind == "contact" and self.rank < 3


ROLLING = InverseSolution(
    "rolling", 3, "u = J xi: the rolling constraints of the driven wheels (no wheel slips), "
    "steering angles from the sliding constraints", r"u = J \xi")


def structural_rank(jsharp: Staged, generic: dict) -> tuple[int, list[list[float]]]:
    """(rank, K's numeric value) of K = ``jsharp`` at the ``generic`` values."""
    value = [[float(v) for v in row] for row in jsharp.evaluate(generic, 20).tolist()]
    return numeric.rank(value, tol=_RANK_TOL), value


def _transposed(m: Staged) -> Staged:
    return m.then(m.value.T)


def _right_inverse(m: Staged, namer: TermNamer, stem: str) -> Staged:
    """m^T (m m^T)^-1 for m of full row rank."""
    inv = inverse(gram(_transposed(m), namer, stem), namer, stem)
    return inv.then(m.value.T * inv.value)


def _left_inverse(m: Staged, namer: TermNamer, stem: str) -> Staged:
    """(m^T m)^-1 m^T for m of full column rank."""
    inv = inverse(gram(m, namer, stem), namer, stem)
    return inv.then(inv.value * m.value.T)


def _independent(vectors: list[list[float]]) -> list[int]:
    """Indices of a greedy maximal independent subset of ``vectors``, in order."""
    chosen: list[int] = []
    for i in range(len(vectors)):
        if numeric.rank([vectors[j] for j in chosen + [i]], tol=_RANK_TOL) > len(chosen):
            chosen.append(i)
    return chosen


def contact_inverse(jsharp: Staged, namer: TermNamer, generic: dict, twist: sp.Matrix
                    ) -> tuple[Staged, InverseSolution]:
    """u = K^+ xi (n x 1) over named terms (``jsharp``'s, then K's entries, then the
    inverses'), and how it was derived; ``generic``: nominal parameters (misalignments 0)."""
    rank, value = structural_rank(jsharp, generic)
    named = entry_terms(jsharp.value, namer, "kk", "K")
    k = Staged(jsharp.terms + named.terms, named.value)
    n = k.shape[1]
    if rank == 3 and n == 3:
        pinv = inverse(k, namer, "ki")
        rule, latex = "u = K^-1 xi (K = J# is square)", r"u = K^{-1} \xi"
    elif rank == 3:
        pinv = _right_inverse(k, namer, "kr")
        rule, latex = ("u = K^+ xi = K^T (K K^T)^-1 xi (every twist achievable; the least-norm "
                       "wheel speeds)", r"u = K^{+} \xi = K^\top (K K^\top)^{-1} \xi")
    elif rank == n:
        pinv = _left_inverse(k, namer, "kl")
        rule, latex = ("u = K^+ xi = (K^T K)^-1 K^T xi (K has full column rank: the "
                       "wheel speeds that give the twist)",
                       r"u = K^{+} \xi = (K^\top K)^{-1} K^\top \xi")
    else:
        rows = [i for i in range(3) if any(abs(v) > _RANK_TOL for v in value[i])]
        if len(rows) == rank:  # the other twist components are never produced at nominal
            selected = k.then(k.value.extract(rows, list(range(n))))
            right = _right_inverse(selected, namer, "ks")
            full = sp.zeros(n, 3)
            for col, i in enumerate(rows):
                full[:, i] = right.value[:, col]
            pinv = right.then(full)
            names = ", ".join(_TWIST[i] for i in rows)
            rule = (f"u = K_S^+ S xi = K_S^T (K_S K_S^T)^-1 S xi with S selecting {names} "
                    f"(rank K = {rank}: K = S^T K_S at nominal, the other components are "
                    "never produced; the least-norm wheel speeds)")
            latex = r"u = K_S^\top (K_S K_S^\top)^{-1} S \xi,\quad K = S^\top K_S"
        else:
            columns = _independent([list(c) for c in zip(*value)])
            f = k.then(k.value.extract([0, 1, 2], columns))
            f_left = _left_inverse(f, namer, "kf")
            c = entry_terms(f_left.value * k.value, namer, "kc", "C")
            c = f_left.then(c.value, c.terms)
            c_right = _right_inverse(c, namer, "kg")
            pinv = c_right.then(c_right.value * f_left.value)
            rule = (f"u = K^+ xi = C^T (C C^T)^-1 (F^T F)^-1 F^T xi, K = F C, F = {rank} "
                    "independent columns of K (rank K = "
                    f"{rank}; the least-norm wheel speeds)")
            latex = (r"u = K^{+} \xi = C^\top (C C^\top)^{-1} (F^\top F)^{-1} F^\top \xi,"
                     r"\quad K = F C")
    if rank < 3:
        rule += "; a twist outside the range of K gives the achievable twist K K^+ xi nearest " \
                "to it"
    return pinv.then(pinv.value * twist), InverseSolution("contact", rank, rule, latex)
