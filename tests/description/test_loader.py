import math

import pytest
import sympy as sp

from symkin import SymkinError, list_presets, load_robot
from symkin.description import WheelType
from symkin.description.schema import SwedishContact

BASE = """
[robot]
name = "mybot"

[parameters.r]
value = 0.05
unit = "m"

[parameters.L]
value = 0.3
unit = "m"

[[wheels]]
name = "left"
type = "fixed"
alpha = "pi/2"
l = "L/2"
beta = 0
radius = "r"
driven = true

[[wheels]]
name = "right"
type = "fixed"
alpha = "-pi/2"
l = "L/2"
beta = "pi"
radius = "r"
driven = true
"""


def write(tmp_path, text, name="robot.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_all_presets_listed():
    assert list_presets() == sorted(
        ["ackermann", "car4", "diffdrive", "mecanum", "omni3", "omni4", "skid4", "skid6",
         "swerve4", "tricycle"]
    )


def test_presets_have_the_framework_wheels_order_and_parameters():
    expected = {
        "diffdrive": (["left", "right"], ["r", "L"]),
        "ackermann": (["rear_left", "rear_right", "front"], ["r", "L", "W"]),
        "omni3": (["w1", "w2", "w3"], ["r", "L"]),
        "mecanum": (["front_left", "front_right", "rear_left", "rear_right"], ["r", "L", "W"]),
    }
    for name, (wheels, params) in expected.items():
        robot = load_robot(name)
        assert [w.name for w in robot.wheels] == wheels
        declared = [p.name for p in robot.parameters if p.misalignment_of is None]
        assert declared == params
        # every wheel has a misalignment parameter, nominal 0
        assert [p.name for p in robot.parameters if p.misalignment_of] == [
            f"delta_{w}" for w in wheels
        ]
        assert all(p.value == 0 for p in robot.parameters if p.misalignment_of)


def test_mecanum_geometry_and_rollers():
    robot = load_robot("mecanum")
    L, W = robot.parameter("L").symbol, robot.parameter("W").symbol
    positions = [(w.x, w.y) for w in robot.wheels]
    assert positions == [(L, W), (L, -W), (-L, W), (-L, -W)]
    assert [w.gamma for w in robot.wheels] == [-sp.pi / 4, sp.pi / 4, sp.pi / 4, -sp.pi / 4]
    # beta = pi/2 - alpha: every wheel rolls along the body x axis
    assert all(sp.simplify(w.alpha + w.beta - sp.pi / 2) == 0 for w in robot.wheels)
    assert all(w.type is WheelType.SWEDISH for w in robot.wheels)


def test_nominal_values_are_the_likely_appendix_values():
    values = {n: {p.name: float(p.value) for p in load_robot(n).parameters} for n in
              ("diffdrive", "ackermann", "omni3", "mecanum")}
    assert values["diffdrive"]["r"] == 0.10 and values["diffdrive"]["L"] == 0.40
    assert (values["ackermann"]["r"], values["ackermann"]["L"], values["ackermann"]["W"]) == (
        0.15, 0.40, 0.60)
    assert (values["omni3"]["r"], values["omni3"]["L"]) == (0.075, 0.20)
    assert (values["mecanum"]["r"], values["mecanum"]["L"], values["mecanum"]["W"]) == (
        0.0895, 0.20, 0.225)


def test_user_file_loads_with_misalignment_steering_limit_physics_and_calibration(tmp_path):
    text = BASE.replace('driven = true\n\n[[wheels]]', 'driven = true\ndelta = "1.5deg"\n'
                        '[wheels.physics]\nmass = 0.3\nwidth = 0.02\n\n[[wheels]]', 1)
    text += '\n[physics]\nmass = 4.5\n\n[calibration]\nsource = "UMBmark 2026-12-01"\n' \
            'delta_right = "-0.5deg"\nL = 0.305\n'
    robot = load_robot(write(tmp_path, text))
    assert robot.name == "mybot"
    assert float(robot.parameter("delta_left").value) == pytest.approx(math.radians(1.5))
    assert float(robot.wheels[0].physics["width"]) == 0.02
    assert float(robot.physics["mass"]) == 4.5
    assert robot.swedish_contact is SwedishContact.ROLLERS  # the default
    ideal = load_robot(write(tmp_path, text.replace("mass = 4.5\n",
                                                    'mass = 4.5\nswedish_contact = "ideal"\n')))
    assert ideal.swedish_contact is SwedishContact.IDEAL and "swedish_contact" not in \
        ideal.physics
    assert float(robot.calibration["delta_right"]) == pytest.approx(math.radians(-0.5))
    assert float(robot.calibration["L"]) == 0.305


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        (('type = "fixed"', 'type = "wheelie"', 1), "wheels[0] (left).type", "unknown wheel type"),
        (('l = "L/2"', 'l = "L/2 +"', 1), "wheels[0] (left).l", "expected a number"),
        (('beta = "pi"', 'beta = "pii"', 1), "wheels[1] (right).beta", "unknown name 'pii'"),
        (('radius = "r"', 'radius = "-r"', 1), "wheels[0] (left).radius", "positive"),
        (('name = "left"', 'name = "for"', 1), "wheels[0].name", "reserved"),
        (('name = "left"', 'name = "2left"', 1), "wheels[0].name", "not an identifier"),
        (('name = "mybot"', 'name = "my bot"', 1), "robot.name", "not an identifier"),
        (('[parameters.L]', '[parameters.np]', 1), "parameters.np", "reserved"),
        (('[parameters.L]', '[parameters.a__b]', 1), "parameters.a__b", "'__'"),
        (('value = 0.3', 'value = -0.3', 1), "parameters.L.value", "positive"),
        (('unit = "m"', 'units = "m"', 1), "parameters.r.units", "unknown field"),
        (('driven = true', 'driven = "yes"', 1), "wheels[0] (left).driven", "true/false"),
        (('name = "right"', 'name = "left"', 1), "wheels[1] (left).name", "already used"),
        (('alpha = "pi/2"', 'x = 0', 1), "wheels[0] (left)", "either as alpha/l"),
        (('beta = 0\n', 'beta = 0\ngamma = 0.1\n', 1), "wheels[0] (left).gamma",
         "only Swedish"),
        (('[[wheels]]', '[physics]\nswedish_contact = "perfect"\n\n[[wheels]]', 1),
         "physics.swedish_contact", "unknown Swedish wheel contact 'perfect' (allowed: "
         "rollers, ideal)"),
        (('[[wheels]]', '[physics]\nswedish_contact = 1\n\n[[wheels]]', 1),
         "physics.swedish_contact", "expected a string"),
        (('[[wheels]]', '[physics]\nswedish = "ideal"\n\n[[wheels]]', 1),
         "physics.swedish", "unknown field (allowed: armature, com_height"),
    ],
)
def test_bad_description_gives_one_line_naming_file_and_field(tmp_path, change, field, message):
    old, new, count = change
    assert old in BASE
    path = write(tmp_path, BASE.replace(old, new, count))
    with pytest.raises(SymkinError) as info:
        load_robot(path)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: {field}")
    assert message in text


def test_invalid_toml_and_missing_file(tmp_path):
    path = write(tmp_path, "[robot\nname=")
    with pytest.raises(SymkinError, match=r"robot.toml: invalid TOML"):
        load_robot(path)
    with pytest.raises(SymkinError, match="cannot read"):
        load_robot(tmp_path / "missing.toml")
    with pytest.raises(SymkinError, match="unknown robot 'hovercraft'"):
        load_robot("hovercraft")


def test_no_driven_wheel_and_driven_castor_are_refused(tmp_path):
    with pytest.raises(SymkinError, match="no wheel is driven"):
        load_robot(write(tmp_path, BASE.replace("driven = true", "driven = false")))
    castor = BASE.replace('type = "fixed"', 'type = "castor"\noffset = 0.02', 1)
    with pytest.raises(SymkinError, match="castor wheel cannot be driven"):
        load_robot(write(tmp_path, castor))


def test_calibration_must_name_a_parameter(tmp_path):
    with pytest.raises(SymkinError, match=r"calibration.delta_nose: not a declared"):
        load_robot(write(tmp_path, BASE + '\n[calibration]\ndelta_nose = 0.01\n'))


@pytest.mark.parametrize(("change", "field", "message"), [
    (('name = "mybot"', 'name = "mybot"\ntitle = "x\\"\\"\\"\\nimport os"', 1), "robot.title",
     "one line of plain text"),
    (('name = "mybot"', 'name = "mybot"\nsummary = "a `tick`"', 1), "robot.summary", "'`'"),
    (('value = 0.3', 'value = inf', 1), "parameters.L.value", "not a finite number"),
    (('value = 0.3', 'value = nan', 1), "parameters.L.value", "not a finite number"),
    (('beta = "pi"', 'beta = "atan2(0, 0)"', 1), "wheels[1] (right).beta", "undefined"),
    (('beta = 0\n', 'beta = 0\ndelta = "r"\n', 1), "wheels[0] (left).delta", "unknown name 'r'"),
    (('l = "L/2"', 'l = "10^10^10"', 1), "wheels[0] (left).l", "exponent"),
    (('l = "L/2"', 'l = "1e999999999"', 1), "wheels[0] (left).l", "out of range"),
    (('unit = "m"', 'unit = "m_x%"', 1), "parameters.r.unit", "is not a unit"),
])
def test_hostile_descriptions_get_one_line_errors(tmp_path, change, field, message):
    old, new, count = change
    path = write(tmp_path, BASE.replace(old, new, count))
    with pytest.raises(SymkinError) as info:
        load_robot(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(f"{path}: {field}") and message in text


def test_steering_input_may_not_take_a_wheel_speed_name(tmp_path):
    from symkin.description import preset_path

    text = preset_path("tricycle").read_text().replace(
        'steer_limit = "80deg"', 'steer_limit = "80deg"\nsteer_input = "v_front"')
    with pytest.raises(SymkinError, match=r"speed input 'v_front' clashes"):
        load_robot(write(tmp_path, text))


def test_default_latex_of_long_parameter_names_is_upright_text(tmp_path):
    robot = load_robot(write(tmp_path, BASE.replace("[parameters.L]", "[parameters.track_w]")
                             .replace('"L/2"', '"track_w/2"')))
    assert robot.parameter("track_w").latex == r"\mathrm{track\_w}"
    assert robot.parameter("r").latex == "r"


@pytest.mark.parametrize("name", ["HUGE_VAL", "isfinite", "NULL", "errno", "round", "y0"])
def test_c_library_names_are_reserved(tmp_path, name):
    path = write(tmp_path, BASE.replace("[parameters.L]", f"[parameters.{name}]")
                 .replace('"L/2"', f'"{name}/2"'))
    with pytest.raises(SymkinError, match="reserved"):
        load_robot(path)


def test_steering_limit_must_be_a_number(tmp_path):
    from symkin.description import preset_path

    text = preset_path("tricycle").read_text().replace('steer_limit = "80deg"',
                                                       'steer_limit = "W"')
    with pytest.raises(SymkinError, match=r"steer_limit: unknown name 'W'"):
        load_robot(write(tmp_path, text))


def test_wheels_carry_their_urdf_joints(tmp_path):
    text = BASE.replace('beta = 0\nradius = "r"\ndriven = true',
                        'beta = 0\nradius = "r"\ndriven = true\njoint = "ns/wheel_left_joint"')
    robot = load_robot(write(tmp_path, text))
    assert [(w.joint, w.steer_joint) for w in robot.wheels] == [
        ("ns/wheel_left_joint", None), (None, None)]
    swerve = load_robot("swerve4")
    assert all(w.joint is None and w.steer_joint is None for w in swerve.wheels)


# -- refusals the robot and document fuzz reached only with their long run, directly ---------

_P = {"r": {"value": 0.05, "unit": "m"}, "W": {"value": 0.2, "unit": "m"}}


def _fixed(name, x, y, beta, **extra):
    return {"name": name, "type": "fixed", "x": x, "y": y, "beta": beta, "radius": "r",
            "driven": True, **extra}


_AXLE = [_fixed("l", "0", "W", "0"), _fixed("rr", "0", "-W", "pi")]


def _steered(**extra):
    return {"name": "s", "type": "steered", "x": "W", "y": "0", "beta": "pi/2", "radius": "r",
            "driven": False, "steer_limit": "30deg", **extra}


@pytest.mark.parametrize("doc, message", [
    ({"robot": 3, "parameters": _P, "wheels": _AXLE}, "robot: expected a table, got int"),
    ({"robot": {"name": "t"}, "parameters": 3, "wheels": _AXLE},
     "parameters: expected a table, got int"),
    ({"robot": {"name": "t"}, "parameters": {"r": {**_P["r"], "description": 5}},
      "wheels": _AXLE}, "parameters.r.description: expected a string, got int"),
    ({"robot": {"name": "t"}, "parameters": {"r": {**_P["r"], "latex": 5}}, "wheels": _AXLE},
     "parameters.r.latex: expected a string, got int"),
    ({"robot": {"name": "t"}, "parameters": {**_P, "delta_x": {"value": 1, "unit": "1"}},
      "wheels": _AXLE}, "parameters.delta_x: names 'delta_*' are reserved for wheel "
     "misalignments"),
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": []},
     "wheels: missing or empty (need an array of [[wheels]] tables)"),
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": _AXLE, "physics": 3},
     "physics: expected a table, got int"),
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": _AXLE, "physics": {"bogus": 1}},
     "physics.bogus: unknown field (allowed: armature, com_height, footprint_length, "
     "footprint_width, friction, inertia_z, mass, servo_gain, steer_gain, swedish_contact, "
     "timestep, torque_limit)"),
    ({"robot": {"name": "t", "forward": "bogus"}, "parameters": _P, "wheels": _AXLE},
     "robot.forward: unknown rule 'bogus' (allowed: least-squares, mean, contact)"),
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": [*_AXLE, _steered(steer_input="2x")]},
     "wheels[2] (s).steer_input: '2x' is not an identifier (letters, digits and '_', "
     "starting with a letter)"),
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": [*_AXLE, _steered(steer_input=5)]},
     "wheels[2] (s).steer_input: expected a string, got int"),
    ({"robot": {"name": "t"}, "parameters": _P,
      "wheels": [_fixed("l", "0", "W", "0", radius="r +"), _AXLE[1]]},
     "wheels[0] (l).radius: expected a number, name or '(' at column 3, found end of text in "
     "'r +'"),
    ({"robot": {"name": "t"}, "parameters": _P,
      "wheels": [_fixed("l", "0", "W", "atan2(W W)"), _AXLE[1]]},
     "wheels[0] (l).beta: expected ')' at column 8, found 'W'"),
    ({"robot": {"name": "t"}, "parameters": _P,
      "wheels": [_fixed("l", "0", "W", "atan2(W, )"), _AXLE[1]]},
     "wheels[0] (l).beta: expected a number, name or '(' at column 9, found ')'"),
    # three fixed wheels whose axles meet in no common point: not even a rotation is left
    ({"robot": {"name": "t"}, "parameters": _P, "wheels": [
        _fixed("a", "W", "0", "0"), _fixed("b", "-W", "W", "0"), _fixed("c", "0", "-W", "pi/2")]},
     "wheels: the fixed wheels allow no motion at all (set robot.forward = 'contact' to model "
     "a robot that moves by slipping)"),
    ({"robot": {"name": "t"}, "parameters": _P,
      "wheels": [*_AXLE, {**_steered(), "x": "0", "y": "0"}]},
     "wheels: the admissible motions have no regular parametrisation at the nominal "
     "configuration (e.g. a steered wheel on the axle of the fixed wheels)"),
])
def test_a_wrong_document_is_refused_in_one_line_naming_the_field(doc, message):
    from symkin import derive
    from symkin.description import parse_robot

    with pytest.raises(SymkinError) as refused:
        derive(parse_robot(doc, "f.toml"))
    assert str(refused.value).startswith("f.toml: ") and "\n" not in str(refused.value)
    assert str(refused.value).removeprefix("f.toml: ").split(" in 'atan2")[0] == message


def test_the_contact_model_needs_no_regular_parametrisation_of_the_ideal_motions():
    """The last document above under the contact model: no Sigma, a contact FK all the same
    (2 driven wheels: a 3 x 2 J#)."""
    from symkin import derive
    from symkin.description import parse_robot

    doc = {"robot": {"name": "t", "forward": "contact"}, "parameters": _P,
           "wheels": [*_AXLE, {**_steered(), "x": "0", "y": "0"}]}
    model = derive(parse_robot(doc, "f.toml"))
    assert model.sigma is None and model.contact is not None
    assert model.jsharp.value.shape == (3, 2)
