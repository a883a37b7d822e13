import pytest
import sympy as sp

from symkin.description.expressions import ExpressionError, parse_expression

L, W = sp.symbols("L W", positive=True)
NAMES = {"L": L, "W": W}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("L/2", L / 2),
        ("pi/4", sp.pi / 4),
        ("atan2(W, L)", sp.atan2(W, L)),
        ("-pi/2", -sp.pi / 2),
        ("2*pi/3", 2 * sp.pi / 3),
        ("sqrt(L^2 + W^2)", sp.sqrt(L**2 + W**2)),
        ("L - W - 1", L - W - 1),  # left-associative
        ("L / W / 2", L / W / 2),
        ("2^3^2", sp.Integer(2) ** 9),  # right-associative power
        ("-2^2", sp.Integer(-4)),  # power binds tighter than unary minus
        ("(L + W) * 2", 2 * (L + W)),
        ("0.1", sp.Rational(1, 10)),  # exact decimal
        ("1e-3", sp.Rational(1, 1000)),
        ("2deg", sp.pi / 90),
        ("sin(pi/6) + cos(0) + tan(0)", sp.Rational(3, 2)),
        ("  L  ", L),
    ],
)
def test_parses_to_exact_expression(text, expected):
    assert sp.simplify(parse_expression(text, NAMES) - expected) == 0


def test_toml_numbers_are_exact():
    assert parse_expression(0.0895, {}) == sp.Rational("0.0895")
    assert parse_expression(3, {}) == 3


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("L +", "expected a number"),
        ("alpha", "unknown name 'alpha'"),
        ("__import__('os')", "unexpected character"),
        ("__import__", "unknown name '__import__'"),
        ("L; W", "unexpected character ';'"),
        ("(L", "expected ')'"),
        ("L)", "unexpected ')'"),
        ("atan2(L)", "takes 2 arguments"),
        ("sqrt(L, W)", "takes 1 argument"),
        ("exp(L)", "unknown name 'exp'"),
        ("", "empty expression"),
        ("L/0", "division by zero"),
        ("L**2", "expected a number"),
    ],
)
def test_rejects_bad_text(text, message):
    with pytest.raises(ExpressionError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_expression(text, NAMES)


def test_rejects_booleans_and_tables():
    with pytest.raises(ExpressionError):
        parse_expression(True, NAMES)
    with pytest.raises(ExpressionError):
        parse_expression({"a": 1}, NAMES)


def test_large_exact_constants_become_30_digit_floats_and_small_ones_stay_exact():
    """cos(219 deg) is nested radicals of ~80 operations in SymPy; it is kept as a float (its
    value to 30 digits), while sqrt(3)/2 and the other short exact forms stay exact."""
    value = parse_expression("L*cos(219deg)", NAMES)
    (number,) = value.atoms(sp.Float)
    assert abs(number - sp.cos(sp.Rational(219, 180) * sp.pi).evalf(40)) < 1e-29
    assert parse_expression("sin(60deg)", NAMES) == sp.sqrt(3) / 2
    assert parse_expression("cos(15deg)", NAMES) == sp.cos(sp.pi / 12)
    assert not parse_expression("sqrt(2)/2 + L", NAMES).atoms(sp.Float)
