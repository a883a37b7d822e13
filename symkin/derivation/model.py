"""Derive the unified kinematic model of a robot description.

Conventions (framework.md): pose q = [x, y, theta] in the world frame, body twist
xi = [vx, vy, omega] (m/s, m/s, rad/s), q_dot = R(theta) xi, inputs u = the driven wheels'
tangential speeds r_i phi_dot_i (m/s; or phi_dot_i in rad/s on request) followed by the steering
angles of steered wheels (rad).

How misalignment enters: every wheel's axle angle is beta + delta. In the rolling rows (J) the
misalignment is always present. The admissible-motion basis Sigma is the null space of the
sliding rows with fixed wheels at their nominal angle and steered wheels at their actual angle
(steering + delta): exactly misaligned fixed wheels would over-constrain the body (a real robot
resolves the conflict by slip), while a steered wheel's misalignment is an offset of its
steering. Robots whose steered wheels over-constrain the body for independent steering angles
(swerve) use least squares over all rolling and sliding rows, where misalignment enters both.
``forward = "contact"`` (derivation.contact) takes every row at its actual angle instead and
resolves what cannot hold by weighted least squares over the contact velocities.

Coupled steering: a wheel whose steering angle is an expression of a declared steering input
(e.g. exact Ackermann geometry) follows the input's virtual wheel; the ideal model takes the
virtual wheel's sliding row in place of the coupled wheels' (exactly equivalent when the
coupling is consistent, which the derivation verifies), the contact model the coupled rows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from symkin.derivation import numeric
from symkin.derivation.contact import ContactRows, contact_jsharp
from symkin.derivation.contact_inverse import ROLLING, InverseSolution, contact_inverse
from symkin.derivation.evaluate import numeric_rows
from symkin.derivation.inverse import entry_terms, gram, inverse
from symkin.derivation.simplify import fewer_ops, tidy_matrix
from symkin.derivation.singular import require_regular_steering
from symkin.derivation.staged import Iterated, Staged, Term, TermNamer
from symkin.derivation.steered_inverse import NotDerived, steered_contact_inverse
from symkin.derivation.structure import (
    StructuralClass,
    classify,
    generic_values,
    numeric_rank,
)
from symkin.derivation.wheels import (
    contact_components,
    rolling_row,
    sliding_row,
    virtual_wheel,
)
from symkin.description.schema import ForwardRule, InverseRule, Robot
from symkin.errors import SymkinError

__all__ = ["KinematicModel", "derive", "TWIST", "POSE", "POSE_DOT", "WHEEL_SPEEDS"]

TWIST = sp.symbols("vx vy omega", real=True)
POSE = sp.symbols("x y theta", real=True)
POSE_DOT = sp.symbols("xdot ydot thetadot", real=True)
TWIST_UNITS = ("m/s", "m/s", "rad/s")
POSE_UNITS = ("m", "m", "rad")
WHEEL_SPEEDS = ("tangential", "angular")
_FREE_PREFERENCE = {1: [(0,), (1,), (2,)], 2: [(0, 2), (0, 1), (1, 2)]}


def rotation(theta: sp.Symbol) -> sp.Matrix:
    """R_z(theta): body -> world."""
    c, s = sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@dataclass(frozen=True)
class ForwardSolution:
    kind: str  # "inverse", "pseudo-inverse", "constrained", "stacked"
    rule: str  # the formula, in words (printed in every output)
    latex: str  # the formula in LaTeX


@dataclass(frozen=True)
class KinematicModel:
    r"""The derived model. Matrices are over parameter symbols (and steering inputs).

    Shapes: N = number of inputs = driven wheels + steered wheels.
    ``J`` (n_driven, 3) maps the body twist :math:`\xi` to the wheel speeds, :math:`u = J\xi`;
    ``jsharp`` (3, n_driven) maps the wheel speeds back, :math:`\xi = J^{\#} u`;
    ``ik`` (N, 1) and ``ik_global`` (N, 1) give the inputs from :math:`\xi` and from
    :math:`(q, \dot q)`; ``fk`` (3, 1) is :math:`\xi = J^{\#} u` and ``fk_global`` (3, 1)
    :math:`\dot q = f(q, u) = R(\theta)\,J^{\#} u`; ``dfdq`` (3, 3) is
    :math:`\partial f/\partial q` and ``dfdu`` (3, N) :math:`\partial f/\partial u`.
    """

    robot: Robot
    wheel_speed: str
    speeds: tuple[sp.Symbol, ...]
    steers: tuple[sp.Symbol, ...]
    J: sp.ImmutableMatrix
    C1: sp.ImmutableMatrix
    sigma: sp.ImmutableMatrix | None
    free: tuple[int, ...]
    forward: ForwardSolution
    jsharp: Staged
    ik: Staged
    fk: Staged
    fk_global: Staged
    ik_global: Staged
    dfdq: Staged
    dfdu: Staged
    structure: StructuralClass
    contact: ContactRows | None = None  # the residual rows of forward = "contact"
    inverse: InverseSolution = ROLLING  # how ``ik`` is derived (robot.inverse)
    # ``ik`` with its fixed iteration as a loop (the steered contact inverse; else None): what
    # the targets print, ``ik`` being the same unrolled
    ik_iterated: Iterated | None = None
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    twist = TWIST
    pose = POSE
    pose_dot = POSE_DOT

    @property
    def inputs(self) -> tuple[sp.Symbol, ...]:
        return self.speeds + self.steers

    @property
    def speed_unit(self) -> str:
        return "m/s" if self.wheel_speed == "tangential" else "rad/s"

    @property
    def input_units(self) -> tuple[str, ...]:
        return (self.speed_unit,) * len(self.speeds) + ("rad",) * len(self.steers)

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        return self.robot.symbols

    def warnings(self) -> list[str]:
        """What a user must know before trusting the model (``derive`` and ``show`` print it):
        a body motion the model can never produce although real robots of this kind do."""
        values = generic_values(list(self.steers), self.robot.nominal())
        jsharp = self.jsharp.evaluate(values, 20)
        out = []
        if all(abs(float(v)) < 1e-12 for v in jsharp.row(2)):
            out.append(
                "omega is identically 0: the fixed wheels' sliding constraints forbid every "
                "rotation, so this model drives circles as straight lines (a skid-steer robot "
                "turns by slipping, which the ideal rolling model excludes: set robot.forward = "
                "'contact' to model it)")
        return out

    def nominal(self, name: str) -> sp.ImmutableMatrix:
        r"""A model quantity ("J", "jsharp", "ik", ...) at :math:`\delta = 0`, simplified per
        entry (bounded passes: terms tidied before they are substituted, then every entry)."""
        if name not in self._cache:
            from symkin.derivation.simplify import tidy_expanded, tidy_staged

            zero = {d: sp.Integer(0) for d in self.robot.misalignments}
            value = getattr(self, name)
            if isinstance(value, Staged):
                staged = tidy_staged(value, zero)
                matrix = tidy_expanded(staged)
                if matrix is None:  # too large to tidy entry by entry: as derived
                    matrix = staged.expanded()
            else:
                matrix = sp.Matrix(value).xreplace(zero)
            self._cache[name] = sp.ImmutableMatrix(tidy_matrix(matrix))
        return self._cache[name]


def _input_symbols(robot: Robot, wheel_speed: str) -> tuple[sp.Symbol, ...]:
    prefix = "v" if wheel_speed == "tangential" else "phidot"
    names = {p.name for p in robot.parameters} | {w.name for w in robot.wheels}
    out = []
    for w in robot.driven:
        name = f"{prefix}_{w.name}"
        if name in names:
            raise SymkinError(f"{robot.source}: wheels ({w.name}): input name {name!r} clashes "
                              "with a parameter or wheel name")
        out.append(sp.Symbol(name, real=True))
    return tuple(out)


def _speed_scale(wheel_speed: str, radius: sp.Expr) -> sp.Expr:
    return sp.Integer(1) if wheel_speed == "tangential" else 1 / radius


def _admissible_basis(
    c1: sp.Matrix, nominal: dict, generic: dict, source: str
) -> tuple[sp.Matrix | None, tuple[int, ...]]:
    """Sigma (3, delta_m) with C1 Sigma = 0, parametrised by twist components that are regular at
    the nominal configuration; None when C1 has full rank for generic steering."""
    rank = numeric_rank(c1, generic)
    if rank == 0:
        return sp.eye(3), (0, 1, 2)
    if rank == 3:
        return None, ()
    rows: list[int] = []
    for i in range(c1.rows):
        if numeric_rank(c1[rows + [i], :], generic) > len(rows):
            rows.append(i)
    sub = c1.extract(rows, [0, 1, 2])
    k = 3 - rank
    for free in _FREE_PREFERENCE[k]:
        pivots = [j for j in range(3) if j not in free]
        block = sub.extract(list(range(rank)), pivots)
        ok = all(
            abs(numeric.determinant(numeric_rows(block, v))) > 1e-9
            for v in (nominal, generic)
        )
        if not ok:
            continue
        # the adjugate over the determinant, written out (block is 1x1 or 2x2): Matrix.inv
        # would run Gaussian elimination with factoring, unbounded on steering trigonometry
        det = sp.expand(block.det(method="berkowitz"))
        solved = tidy_matrix(-block.adjugate(method="berkowitz")
                             * sub.extract(list(range(rank)), list(free)) / det)
        sigma = sp.zeros(3, k)
        for col, j in enumerate(free):
            sigma[j, col] = 1
        for row, j in enumerate(pivots):
            sigma[j, :] = solved[row, :]
        return sigma, tuple(free)
    raise SymkinError(
        f"{source}: wheels: the admissible motions have no regular parametrisation at the "
        "nominal configuration (e.g. a steered wheel on the axle of the fixed wheels)"
    )


COND_LIMIT = 1e8  # beyond this, double precision loses more than half its digits in J#


def _require_conditioned(robot: Robot, matrix: sp.Matrix, generic: dict, what: str) -> None:
    """Refuse a robot whose forward kinematics inverts a nearly singular matrix: its results
    would be dominated by rounding (e.g. rollers almost parallel to the axle, wheels almost
    on one line)."""
    m = numeric_rows(matrix, generic)
    cond = numeric.condition(m) if numeric.isfinite(m) else float("inf")
    if not cond <= COND_LIMIT:
        raise SymkinError(
            f"{robot.source}: wheels: {what} is nearly singular at the nominal values "
            f"(condition number {cond:.1e}, at most {COND_LIMIT:.0e}): the wheels barely "
            "determine the motion")


def _determined_by_driven_wheels(robot: Robot, J: sp.Matrix, fixed_rows: sp.Matrix,
                                 generic: dict) -> None:
    """Refuse a robot whose driven wheels cannot tell apart the motions its fixed wheels
    admit (e.g. a driven wheel at the only centre of rotation): least squares over all
    constraints would then return a motion the wheel speeds do not determine."""
    if fixed_rows.rows:
        basis = numeric.null_space(numeric_rows(fixed_rows, generic), 1e-9)
    else:
        basis = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    if not basis:
        return
    j = numeric_rows(J, generic)
    if numeric.rank(numeric.product(j, [list(c) for c in zip(*basis)]), tol=1e-9) < len(basis):
        raise SymkinError(
            f"{robot.source}: wheels: the driven wheels do not determine the motion "
            f"(the fixed wheels admit {len(basis)} independent motion(s), the driven "
            "wheels' speeds tell fewer apart)")


def _forward(
    robot: Robot, J: sp.Matrix, sigma: sp.Matrix | None, stacked: sp.Matrix, namer: TermNamer,
    generic: dict, fixed_rows: sp.Matrix,
) -> tuple[Staged, ForwardSolution]:
    n = J.rows
    if sigma is None:
        _determined_by_driven_wheels(robot, J, fixed_rows, generic)
        if robot.forward is ForwardRule.MEAN:
            raise SymkinError(
                f"{robot.source}: robot.forward: 'mean' needs one admissible motion that the "
                "fixed wheels define; the steered wheels of this robot over-constrain the body "
                "for independent steering angles (remove forward, least squares over all "
                "constraints is used)")
        _require_conditioned(robot, sp.Matrix.vstack(J, stacked), generic,
                             "the rolling and sliding constraints B = [J; C1]")
        b = entry_terms(sp.Matrix.vstack(J, stacked), namer, "b", "B")
        inv = inverse(gram(b, namer), namer)
        return inv.product(inv.value, b.value[:n, :].T), ForwardSolution(
            "stacked",
            "least squares over all rolling and sliding constraints: J# = (B^T B)^-1 J^T, "
            "B = [J; C1] (independently steered wheels)",
            r"J^{\#} = (B^\top B)^{-1} J^\top,\quad B = \begin{bmatrix} J \\ C_1 \end{bmatrix}",
        )
    a = sp.Matrix(J * sigma).applyfunc(lambda e: fewer_ops(_shorter(e, sp.expand(e))))
    k = sigma.cols
    if numeric_rank(a, generic) < k:
        raise SymkinError(
            f"{robot.source}: wheels: the driven wheels do not determine the motion "
            f"(rank J Sigma < {k} admissible directions)"
        )
    _require_conditioned(robot, a, generic, "J Sigma (driven wheels over admissible motions)")
    full = k == 3
    if robot.forward is ForwardRule.MEAN:
        if k != 1:
            raise SymkinError(
                f"{robot.source}: robot.forward: 'mean' needs one admissible motion "
                f"(delta_m = 1), this robot has {k}"
            )
        total = sp.expand(sum(a[i, 0] for i in range(n)))
        return Staged.of(sigma * sp.ones(1, n) / total), ForwardSolution(
            "constrained",
            "J# = Sigma (1^T J Sigma)^-1 1^T: admissible motions xi = Sigma eta, eta from the sum "
            "of the driven wheels' equations (the paper's rule)",
            r"J^{\#} = \Sigma\,(\mathbf{1}^\top J \Sigma)^{-1}\,\mathbf{1}^\top",
        )
    named = entry_terms(a, namer, "j" if full else "a", "J" if full else "A")
    if n == k:
        inv = inverse(named, namer)
        if full:
            return inv.product(inv.value), ForwardSolution(
                "inverse", "J# = J^-1 (J is square)", r"J^{\#} = J^{-1}"
            )
        return inv.product(sigma, inv.value), ForwardSolution(
            "constrained",
            "J# = Sigma (J Sigma)^-1: admissible motions xi = Sigma eta",
            r"J^{\#} = \Sigma\,(J \Sigma)^{-1}",
        )
    inv = inverse(gram(named, namer), namer)
    if full:
        return inv.product(inv.value, named.value.T), ForwardSolution(
            "pseudo-inverse",
            "J# = J^+ = (J^T J)^-1 J^T (least squares: the robot is redundant)",
            r"J^{\#} = J^{+} = (J^\top J)^{-1} J^\top",
        )
    return inv.product(sigma, inv.value, named.value.T), ForwardSolution(
        "constrained",
        "J# = Sigma ((J Sigma)^T J Sigma)^-1 (J Sigma)^T: least squares over the admissible "
        "motions xi = Sigma eta",
        r"J^{\#} = \Sigma\,\big((J\Sigma)^\top J \Sigma\big)^{-1} (J\Sigma)^\top",
    )


def _shorter(expr: sp.Expr, expanded: sp.Expr) -> sp.Expr:
    """The form with fewer operations: a row's ``x b - y a`` stays over a and b (which CSE
    shares with the row's other entries) unless expanding removes something."""
    return expr if sp.count_ops(expr) < sp.count_ops(expanded) else expanded


def _require_consistent_coupling(robot: Robot, c1: sp.Matrix, generic: dict) -> None:
    """Coupled wheels must steer consistently with their input's virtual wheel (the ideal
    model uses its row in their place): every coupled wheel's sliding row, at nominal
    geometry and generic steering, in the span of the ideal constraints."""
    rank = numeric_rank(c1, generic)
    for index, w in enumerate(robot.wheels):
        if w.coupling is None:
            continue
        if numeric_rank(sp.Matrix.vstack(c1, sliding_row(w, False)), generic) > rank:
            raise SymkinError(
                f"{robot.source}: wheels[{index}] ({w.name}).steer_angle: the coupled steering "
                "is not consistent with the steering input's virtual wheel (the wheel axles "
                "do not meet in one centre of rotation, e.g. parallel steering): set "
                "robot.forward = 'contact' to resolve it by slip")


def _contact_forward(robot: Robot, rows: ContactRows, namer: TermNamer, generic: dict
                     ) -> tuple[Staged, ForwardSolution]:
    stacked = sp.Matrix.vstack(rows.A, rows.B)
    values = {**generic, rows.weight: generic.get(rows.weight, 1.0)}
    if numeric_rank(stacked, values) < 3:
        raise SymkinError(
            f"{robot.source}: wheels: the wheels do not determine the motion even with slip "
            "(the rolling and sliding rows have rank < 3)")
    _require_conditioned(robot, stacked, values,
                         "the contact rows [A; B] (rolling of the driven wheels, sliding of "
                         "the others)")
    return contact_jsharp(rows, namer), ForwardSolution(
        "contact",
        "J# = (A^T A + w B^T B)^-1 A^T: the twist minimising the squared contact-velocity "
        "residuals (rolling rows A of the driven wheels, sliding rows B of the fixed and steered "
        "wheels at their actual angles, weighted by w = lateral_weight)",
        r"J^{\#} = (A^\top A + w_{\perp} B^\top B)^{-1} A^\top",
    )


def derive(robot: Robot, wheel_speed: str = "tangential") -> KinematicModel:
    r"""Derive the kinematic model of ``robot`` (see the module docstring for conventions).

    ``wheel_speed``: "tangential" (inputs :math:`r_i \dot\varphi_i` in m/s, the paper's) or
    "angular" (:math:`\dot\varphi_i` in rad/s).
    """
    if wheel_speed not in WHEEL_SPEEDS:
        raise SymkinError(f"unknown wheel speed {wheel_speed!r} (use tangential or angular)")
    namer = TermNamer()
    twist = sp.Matrix(TWIST)
    speeds = _input_symbols(robot, wheel_speed)
    steers = robot.steer_inputs
    nominal = robot.nominal()
    generic = generic_values(list(steers), nominal)
    nominal_steer0 = {**{k: float(v) for k, v in nominal.items()}, **{s: 0.0 for s in steers}}

    J = sp.Matrix.vstack(*[
        rolling_row(w) * _speed_scale(wheel_speed, w.radius) for w in robot.driven
    ])
    standard = [w for w in robot.wheels if w.kind.slides]  # the wheels with a sliding row
    virtual = [virtual_wheel(s) for s in robot.steering]
    # the ideal constraints: fixed wheels at their nominal angle, independently steered ones at
    # their actual angle, coupled wheels through their input's virtual wheel
    constrained_rows = [sliding_row(w, misaligned=w.kind.steers)
                        for w in standard if w.coupling is None]
    constrained_rows += [sliding_row(v, False) for v in virtual]
    C1 = sp.Matrix.vstack(sp.zeros(0, 3), *constrained_rows)
    fixed_rows = [sliding_row(w, False) for w in standard if w.kind.fixed_axle]
    steered_rows = [sliding_row(w, False) for w in standard
                    if w.kind.steers and w.coupling is None]
    steered_rows += [sliding_row(v, False) for v in virtual]
    structure = classify(
        sp.Matrix.vstack(sp.zeros(0, 3), *fixed_rows),
        sp.Matrix.vstack(sp.zeros(0, 3), *steered_rows),
        generic,
    )
    contact = robot.forward is ForwardRule.CONTACT
    if structure.mobility < 1 and not contact:
        raise SymkinError(f"{robot.source}: wheels: the fixed wheels allow no motion at all "
                          "(set robot.forward = 'contact' to model a robot that moves by "
                          "slipping)")
    if not contact:
        _require_consistent_coupling(robot, C1, generic)
    try:
        sigma, free = _admissible_basis(C1, nominal_steer0, generic, robot.source)
    except SymkinError:
        if not contact:
            raise
        sigma, free = None, ()  # the contact model does not need the ideal motions
    actual_sliding = sp.Matrix.vstack(sp.zeros(0, 3), *[sliding_row(w) for w in standard])
    rows = None
    if contact and actual_sliding.rows:
        rows = ContactRows(
            A=sp.ImmutableMatrix(sp.Matrix.vstack(*[rolling_row(w) for w in robot.driven])),
            scale=sp.ImmutableMatrix([[1 / _speed_scale(wheel_speed, w.radius)
                                       for w in robot.driven]]),
            B=sp.ImmutableMatrix(actual_sliding), weight=robot.lateral_weight)
        jsharp, forward = _contact_forward(robot, rows, namer, generic)
    else:
        jsharp, forward = _forward(robot, J, sigma, actual_sliding, namer, generic,
                                   sp.Matrix.vstack(sp.zeros(0, 3), *fixed_rows))
        if contact:
            forward = ForwardSolution(
                forward.kind, forward.rule + " (the contact model: no wheel has a sliding "
                "constraint, so this is its minimiser)", forward.latex)

    require_regular_steering(robot, jsharp)  # no pole within a steering limit
    inverse = ROLLING
    iterated = None
    if robot.inverse is InverseRule.CONTACT and rows is not None and steers:
        ik = _inverse_kinematics(robot, J, twist, speeds, wheel_speed, namer)
        try:
            ik, inverse, iterated = steered_contact_inverse(robot, rows, jsharp, ik, namer,
                                                            generic, twist)
        except NotDerived:
            if robot.inverse_declared:
                raise  # asked for; only the default falls back to the rolling IK
    elif robot.inverse is InverseRule.CONTACT and rows is not None:
        ik, inverse = contact_inverse(jsharp, namer, generic, twist)
    else:
        ik = _inverse_kinematics(robot, J, twist, speeds, wheel_speed, namer)
    fk = jsharp.then(jsharp.value * sp.Matrix(speeds))
    theta = POSE[2]
    R = rotation(theta)
    fk_global = fk.then(R * fk.value)
    # the body twist R(theta)^T q_dot, named apart from the twist symbols it stands for
    body = [namer(f"{n}_body", tex, e) for n, tex, e in
            zip(("vx", "vy", "omega"), (r"\tilde{v}_{x}", r"\tilde{v}_{y}", r"\tilde{\omega}"),
                R.T * sp.Matrix(POSE_DOT))]
    ik_global = Staged(
        tuple(body) + tuple(Term(t.symbol, t.expr.xreplace(
            {TWIST[i]: body[i].symbol for i in range(3)}), t.latex) for t in ik.terms),
        sp.ImmutableMatrix(ik.value.xreplace({TWIST[i]: body[i].symbol for i in range(3)})),
    )
    inputs = speeds + steers
    dfdq = fk_global.jacobian(POSE, namer)
    dfdu = fk_global.jacobian(inputs, namer)
    return KinematicModel(
        robot=robot, wheel_speed=wheel_speed, speeds=speeds, steers=steers,
        J=sp.ImmutableMatrix(J), C1=sp.ImmutableMatrix(C1),
        sigma=None if sigma is None else sp.ImmutableMatrix(sigma), free=free,
        forward=forward, jsharp=jsharp, ik=ik, fk=fk, fk_global=fk_global,
        ik_global=ik_global, dfdq=dfdq, dfdu=dfdu, structure=structure, contact=rows,
        inverse=inverse, ik_iterated=iterated,
    )


def _inverse_kinematics(
    robot: Robot, J: sp.Matrix, twist: sp.Matrix, speeds: tuple[sp.Symbol, ...],
    wheel_speed: str, namer: TermNamer,
) -> Staged:
    """u = [J(beta_s) xi; beta_s(xi)]: steering angles from the sliding constraints."""
    terms: list[Term] = []
    steer_value: dict[sp.Symbol, sp.Expr] = {}  # steering input -> its IK term
    wheel_angle: dict[str, sp.Expr] = {}  # steered wheel -> its angle
    components: dict[str, tuple[sp.Symbol, sp.Symbol]] = {}
    independent = [w for w in robot.steered if w.coupling is None]
    for w in independent + [virtual_wheel(s) for s in robot.steering]:
        v_par, v_perp = contact_components(w, twist)
        t_par = namer(f"vpar_{w.name}", r"v_{\parallel %s}" % w.label, v_par)
        t_perp = namer(f"vperp_{w.name}", r"v_{\perp %s}" % w.label, v_perp)
        # atan(v_perp / v_par) folded into (-pi/2, pi/2] without the division: defined for
        # v_par = 0 (a swerve module strafing: +-pi/2) and 0 for a standing wheel
        t_sign = namer(f"sign_{w.name}", r"\sigma_{%s}" % w.label,
                       2 * sp.Heaviside(t_par.symbol, 1) - 1)
        t_steer = namer(f"steer_{w.name}", r"\beta_{s%s}" % w.label,
                        sp.atan2(t_sign.symbol * t_perp.symbol, t_sign.symbol * t_par.symbol))
        terms += [t_par, t_perp, t_sign, t_steer]
        steer_value[w.steer] = t_steer.symbol
        components[w.name] = (t_par.symbol, t_perp.symbol)
        wheel_angle[w.name] = t_steer.symbol
    for w in robot.steered:  # coupled wheels follow the inputs' IK angles
        if w.coupling is None:
            continue
        t_angle = namer(f"steer_{w.name}", r"\beta_{s%s}" % w.label,
                        w.coupling.xreplace(steer_value))
        terms.append(t_angle)
        wheel_angle[w.name] = t_angle.symbol
        if w.driven:
            v_par, v_perp = contact_components(w, twist)
            t_par = namer(f"vpar_{w.name}", r"v_{\parallel %s}" % w.label, v_par)
            t_perp = namer(f"vperp_{w.name}", r"v_{\perp %s}" % w.label, v_perp)
            terms += [t_par, t_perp]
            components[w.name] = (t_par.symbol, t_perp.symbol)
    rows = []
    for i, w in enumerate(robot.driven):
        if w.kind.steers:
            v_par, v_perp = components[w.name]
            s = wheel_angle[w.name]
            scale = _speed_scale(wheel_speed, w.radius)
            rows.append(scale * (v_par * sp.cos(s) + v_perp * sp.sin(s)))
        else:
            rows.append(sp.expand((J[i, :] * twist)[0]))
    rows += [steer_value[s] for s in robot.steer_inputs]
    return Staged.of(sp.Matrix(rows), terms)
