"""The wheel kinds (symkin.wheels): one per wheel type, each with its own fields and rows; the
rows against the table of framework.md written out here."""

from __future__ import annotations

import pytest
import sympy as sp

from symkin import SymkinError, load_robot
from symkin.description.schema import Wheel
from symkin.wheels import (
    KINDS,
    CastorWheel,
    FixedWheel,
    SteeredWheel,
    SwedishWheel,
    WheelType,
    kind_of,
)

X, Y, ALPHA, BETA, GAMMA, STEER = sp.symbols("x y alpha beta gamma steer", real=True)
DELTA = sp.Symbol("delta_w", real=True)


def _wheel(wheel_type: WheelType, gamma: sp.Expr = sp.S.Zero) -> Wheel:
    return Wheel(name="w", type=wheel_type, label="w", x=X, y=Y, alpha=ALPHA,
                 l=sp.sqrt(X**2 + Y**2), beta=BETA, radius=sp.Integer(1), gamma=gamma,
                 offset=sp.Integer(0), driven=False, delta=DELTA,
                 steer=STEER if wheel_type is WheelType.STEERED else None, steer_limit=None,
                 position_form="cartesian")


def _rolling(psi: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.sin(psi), -sp.cos(psi), -(X * sp.cos(psi) + Y * sp.sin(psi))]])


def _sliding(psi: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(psi), sp.sin(psi), X * sp.sin(psi) - Y * sp.cos(psi)]])


def _same(a: sp.Matrix, b: sp.Matrix) -> bool:
    return all(sp.expand(sp.expand_trig(e)) == 0 for e in a - b)


def test_every_wheel_type_has_one_kind():
    assert set(KINDS) == set(WheelType)
    assert all(kind.type is t and kind_of(t.value) is kind for t, kind in KINDS.items())
    assert {type(k) for k in KINDS.values()} == {FixedWheel, SteeredWheel, CastorWheel,
                                                 SwedishWheel}


def test_what_each_kind_constrains():
    flags = {t: (k.slides, k.steers, k.constrains, k.fixed_axle) for t, k in KINDS.items()}
    assert flags == {WheelType.FIXED: (True, False, True, True),
                     WheelType.STEERED: (True, True, True, False),
                     WheelType.CASTOR: (False, False, False, False),
                     WheelType.SWEDISH: (False, False, True, False)}


def test_fixed_rows_are_the_table_at_the_misaligned_angle():
    w = _wheel(WheelType.FIXED)
    assert _same(w.kind.rolling_row(w), _rolling(ALPHA + BETA + DELTA))
    assert _same(w.kind.sliding_row(w, misaligned=False), _sliding(ALPHA + BETA))


def test_steered_rows_turn_with_the_steering_angle():
    w = _wheel(WheelType.STEERED)
    assert _same(w.kind.rolling_row(w), _rolling(ALPHA + BETA + STEER + DELTA))
    assert _same(w.kind.sliding_row(w, False, steer=sp.Integer(0)), _sliding(ALPHA + BETA))


def test_swedish_rolling_row_is_divided_by_cos_gamma_and_it_has_no_sliding_row():
    w = _wheel(WheelType.SWEDISH, GAMMA)
    assert _same(w.kind.rolling_row(w, False) * sp.cos(GAMMA),
                 _rolling(ALPHA + BETA + GAMMA))
    with pytest.raises(ValueError, match="has no sliding constraint"):
        w.kind.sliding_row(w)


def test_castor_has_no_sliding_row():
    w = _wheel(WheelType.CASTOR)
    with pytest.raises(ValueError, match=r"wheel w \(castor\) has no sliding constraint"):
        w.kind.sliding_row(w)


ROBOT = """
[robot]
name = "onewheel"

[[wheels]]
name = "w"
type = "{type}"
x = 0.1
y = 0.2
beta = 0
radius = 0.05
driven = {driven}
{extra}

[[wheels]]
name = "d"
type = "fixed"
x = 0.1
y = -0.2
beta = 0
radius = 0.05
driven = true
"""


@pytest.mark.parametrize("wheel_type, driven, extra, field, message", [
    ("fixed", "true", "gamma = 0.1", "gamma", "only Swedish wheels have a roller angle"),
    ("swedish", "true", "", "gamma", "missing (required)"),
    ("swedish", "true", "gamma = 1.5703", "gamma", "the rollers are (numerically) parallel"),
    ("steered", "true", "offset = 0.01", "offset", "only castor wheels have an offset"),
    ("castor", "false", "", "offset", "missing (required)"),
    ("castor", "true", "offset = 0.01", "driven", "a castor wheel cannot be driven"),
    ("castor", "false", "offset = 2e4", "offset", "is not a length a wheeled robot has"),
    ("fixed", "true", "steer_input = 's'", "steer_input",
     "only steered wheels have a steering input"),
    ("fixed", "true", "steer_joint = 'j'", "steer_joint",
     "only steered wheels have a steering joint"),
    ("steered", "true", "steer_limit = -1", "steer_limit", "must be a positive angle"),
    ("steered", "true", "steer_input = 'w'", "steer_input", "'w' is already used"),
    ("steered", "true", "steer_angle = '0.1'", "steer_angle", "uses no declared steering input"),
])
def test_each_kind_reads_and_checks_its_own_fields(wheel_type, driven, extra, field, message,
                                                   tmp_path):
    path = tmp_path / "onewheel.toml"
    path.write_text(ROBOT.format(type=wheel_type, driven=driven, extra=extra))
    with pytest.raises(SymkinError) as error:
        load_robot(path)
    assert str(error.value).startswith(f"{path}: wheels[0] (w).{field}: ")
    assert message in str(error.value)
