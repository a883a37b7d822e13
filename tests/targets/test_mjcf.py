"""The MJCF target: it loads in MuJoCo as written, and its wheels are the model's rows."""

import math
import re

import numpy as np
import pytest

from symkin.cli import main
from symkin.description.schema import WheelType
from symkin.targets.mjcf.layout import robot_layout
from symkin.targets.mjcf.readback import mjcf_rows, model_rows
from symkin.targets.mjcf.writer import mjcf_xml
from symkin.verify.mjcf import mjcf_geometry_error
from tests.conftest import PRESETS, ROOT, model_of, require_module


@pytest.mark.parametrize("name", PRESETS)
def test_emitted_mjcf_loads_from_its_path_and_matches_the_model(name, tmp_path, capsys):
    mujoco = require_module("mujoco")
    assert main(["derive", name, "--emit", "mjcf", "--out", str(tmp_path), "-q"]) == 0
    path = tmp_path / name / f"{name}.xml"
    mj = mujoco.MjModel.from_xml_path(str(path))
    model = model_of(name)
    robot = model.robot
    assert mj.nu == len(robot.driven) + len(robot.steered)
    swedish = [w for w in robot.wheels if w.type is WheelType.SWEDISH]
    # every Swedish wheel: 12 rollers of 5 spheres; a free joint, a spin hinge per wheel
    assert mj.nbody == 1 + 1 + sum(1 + (w.type is WheelType.STEERED) for w in robot.wheels
                                   if w.type is not WheelType.CASTOR) + 12 * len(swedish)
    assert mjcf_geometry_error(model, path) < 1e-8
    # generated twice: the same bytes
    first = path.read_bytes()
    assert main(["derive", name, "--emit", "mjcf", "--out", str(tmp_path), "-q"]) == 0
    assert path.read_bytes() == first


def test_mecanum_rows_are_the_textbook_ones():
    """Read back from MuJoCo: v_i = vx -+ vy -+ (L + W) omega over cos(gamma), i.e. rows
    (1, -1, -(L+W)), (1, 1, L+W), (1, 1, -(L+W)), (1, -1, L+W) for FL, FR, RL, RR: the
    rollers' handedness is the description's."""
    require_module("mujoco")
    model = model_of("mecanum")
    values = {p.name: float(p.value) for p in model.robot.parameters}
    k = values["L"] + values["W"]
    expected = np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]])
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mecanum.xml"
        path.write_text(mjcf_xml(model))
        assert np.allclose(mjcf_rows(model, path), expected, atol=1e-9)
    assert np.allclose(model_rows(model), expected, atol=1e-12)


def test_misalignment_is_mounted_physically():
    """delta turns the wheel counter-clockwise: the left wheel's rolling direction is
    (cos delta, sin delta) and its rows are the misaligned model's."""
    require_module("mujoco")
    model = model_of("diffdrive")
    values = {p.symbol: float(p.value) for p in model.robot.parameters}
    values[model.robot.parameter("delta_left").symbol] = math.radians(3)
    layout = robot_layout(model.robot, values)
    left = next(w for w in layout.wheels if w.name == "left")
    assert np.allclose(left.rolling, (math.cos(math.radians(3)), math.sin(math.radians(3))))
    xml = mjcf_xml(model, values)
    (axes,) = re.findall(r'name="wheel_left" pos="[^"]*" xyaxes="([^"]*)"', xml)
    d = [float(v) for v in axes.split()[:2]]
    assert np.allclose(d, left.rolling, atol=1e-8)


def test_a_wrong_wheel_in_the_mjcf_fails_check(tmp_path, capsys):
    require_module("mujoco")
    assert main(["derive", "omni3", "--out", str(tmp_path), "-q"]) == 0
    path = tmp_path / "omni3" / "omni3.xml"
    text = path.read_text()
    # wheel w2's body turned by 90 degrees (its rollers with it)
    turned = re.sub(r'(name="wheel_w2" pos="[^"]*" xyaxes=")([^"]*)"',
                    lambda m: m.group(1) + "0 0 1 0 1 0\"", text)
    assert turned != text
    path.write_text(turned)
    capsys.readouterr()
    assert main(["check", "omni3", "--generated", str(tmp_path), "-q"]) == 1
    out = capsys.readouterr().out
    assert re.search(r"MJCF wheels = rolling, sliding rows .*FAIL", out)


def test_robot_on_one_axle_gets_two_frictionless_supports():
    model = model_of("diffdrive")
    xml = mjcf_xml(model)
    supports = re.findall(r'<geom name="support\d" type="sphere" pos="([^"]*)"[^>]*'
                          r'condim="1" priority="1"', xml)
    assert len(supports) == 2
    xs = sorted(float(s.split()[0]) for s in supports)
    assert xs[0] < 0 < xs[1] and all(abs(float(s.split()[1])) < 1e-12 for s in supports)
    assert "support" not in mjcf_xml(model_of("omni3"))


def test_the_preamble_is_a_well_formed_xml_comment_whatever_the_title(tmp_path):
    """'--' may not appear in an XML comment (MuJoCo's parser is lenient, others are not)."""
    import xml.etree.ElementTree as ElementTree

    from symkin import derive, load_robot

    text = (ROOT / "symkin/description/presets/omni3.toml").read_text()
    text = text.replace('title = "Three-wheel omnidirectional platform"',
                        'title = "Three wheels -- omni --- test -"')
    path = tmp_path / "omni3--x.toml"
    path.write_text(text)
    xml = mjcf_xml(derive(load_robot(path)))
    comment = xml.split("<!--", 1)[1].split("-->", 1)[0]
    assert "--" not in comment and not comment.endswith("-")
    assert "Three wheels - - omni - - - test - :" in comment
    ElementTree.fromstring(xml.split("?>", 1)[1])  # well-formed XML


def _flip_rollers(first: int):
    def mutate(xml: str) -> str:
        pattern = r'<joint name="roller(\d+)_front_left" type="hinge" axis="[^"]*"'
        return re.sub(pattern, lambda m: m.group(0).replace("-0.707106781 ", "0.707106781 ")
                      if int(m.group(1)) >= first else m.group(0), xml)
    return mutate


MUTATIONS = {
    "spin axis reversed": ("diffdrive", lambda x: x.replace(
        'name="spin_left" type="hinge" axis="0 1 0"', 'name="spin_left" type="hinge" '
        'axis="0 -1 0"')),
    "contact radius": ("diffdrive", lambda x: re.sub(
        r'(name="wheel_left" type="ellipsoid" size=")0.1 ([^ ]*) 0.1', r"\g<1>0.15 \2 0.15", x)),
    "wheel height": ("diffdrive", lambda x: re.sub(
        r'(name="wheel_left" pos="0 0.2 )0.1', r"\g<1>0.15", x)),
    "drives swapped": ("diffdrive", lambda x: x.replace(
        'name="drive_left" joint="spin_left"', 'name="drive_left" joint="spin_right"').replace(
        'name="drive_right" joint="spin_right"', 'name="drive_right" joint="spin_left"')),
    "drive reversed by its gear": ("diffdrive", lambda x: x.replace(
        'name="drive_left" joint="spin_left"', 'name="drive_left" joint="spin_left" '
        'gear="-1"')),
    "steering hinge upside down": ("ackermann", lambda x: x.replace(
        'name="steer_front" type="hinge" axis="0 0 1"', 'name="steer_front" type="hinge" '
        'axis="0 0 -1"')),
    "rollers 1-11 of the wrong hand": ("mecanum", _flip_rollers(1)),
    "every roller of the wrong hand": ("mecanum", _flip_rollers(0)),
}


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_a_wrong_mjcf_model_is_found(mutation, tmp_path):
    """The mistakes an MJCF model can make beyond a wheel's position (found by a review: the
    rows alone did not see a reversed spin axis, a wrong radius, swapped drives or rollers of
    the wrong hand past the bottom one)."""
    require_module("mujoco")
    name, mutate = MUTATIONS[mutation]
    model = model_of(name)
    xml = mjcf_xml(model)
    wrong = mutate(xml)
    assert wrong != xml
    path = tmp_path / f"{name}.xml"
    path.write_text(xml)
    assert mjcf_geometry_error(model, path) < 1e-8
    path.write_text(wrong)
    assert mjcf_geometry_error(model, path) > 1e-3


def test_an_mjcf_file_mujoco_cannot_load_is_one_line(tmp_path, capsys):
    require_module("mujoco")
    assert main(["derive", "diffdrive", "--emit", "mjcf", "--out", str(tmp_path), "-q"]) == 0
    path = tmp_path / "diffdrive" / "diffdrive.xml"
    path.write_text(path.read_text().replace('size="0.02"', 'size="-0.02"'))
    capsys.readouterr()
    assert main(["check", "diffdrive", "--generated", str(tmp_path), "--targets", "mjcf"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"symkin: error: {path}: MuJoCo cannot load it")


def _ideal(name: str):
    """The preset ``name`` described with ``[physics] swedish_contact = "ideal"``."""
    import dataclasses

    from symkin.derivation.model import derive
    from symkin.description.schema import SwedishContact

    robot = dataclasses.replace(model_of(name).robot, swedish_contact=SwedishContact.IDEAL)
    return derive(robot)


IDEAL_MUTATIONS = {
    "friction along the capsule": lambda x: x.replace('friction="1e-05 1 ', 'friction="1 1 '),
    "no gear": lambda x: x.replace(' gear="1.41421356"', ""),
    "capsule across the hinge": lambda x: x.replace(
        'name="wheel_front_left" type="capsule" size="0.0895 0.0111875" zaxis="0 1 0"',
        'name="wheel_front_left" type="capsule" size="0.0895 0.0111875" zaxis="1 0 0"'),
    "the capsule collides with the floor directly": lambda x: x.replace(
        'name="wheel_rear_left" type="capsule" size="0.0895 0.0111875" zaxis="0 1 0" '
        'contype="0" conaffinity="0"', 'name="wheel_rear_left" type="capsule" '
        'size="0.0895 0.0111875" zaxis="0 1 0"'),
}


@pytest.mark.parametrize("name", ["mecanum", "omni3", "omni4"])
def test_ideal_swedish_wheels_are_the_models_rows_and_their_mistakes_are_found(name, tmp_path):
    """swedish_contact = "ideal": each Swedish wheel is a capsule on a hinge along the
    rollers' free direction with one contact pair (friction across the capsule only) and its
    drive geared by 1 / cos(gamma); read back, its rows are the model's (the mecanum's the
    textbook ones), and each way of getting that wrong is found."""
    mujoco = require_module("mujoco")
    model = _ideal(name)
    xml = mjcf_xml(model)
    assert "roller0_" not in xml and xml.count("<pair ") == len(model.robot.wheels)
    path = tmp_path / f"{name}.xml"
    path.write_text(xml)
    assert mjcf_geometry_error(model, path) < 1e-8
    mj = mujoco.MjModel.from_xml_path(str(path))
    assert mj.nbody == 2 + len(model.robot.wheels) and mj.npair == len(model.robot.wheels)
    if name != "mecanum":
        return
    values = {p.name: float(p.value) for p in model.robot.parameters}
    k = values["L"] + values["W"]
    expected = np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]])
    assert np.allclose(mjcf_rows(model, path), expected, atol=1e-9)
    for what, mutate in IDEAL_MUTATIONS.items():
        wrong = mutate(xml)
        assert wrong != xml, what
        path.write_text(wrong)
        assert mjcf_geometry_error(model, path) > 1e-3, what


def test_a_sensitivity_change_reaches_the_mjcf_and_nothing_else():
    """``settings.vary``: one setting changed, the XML's other numbers as they were."""
    from symkin.targets.mjcf.settings import vary
    from symkin.targets.mjcf.writer import physical_model

    model = model_of("mecanum")
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    nominal = physical_model(model, values)[1]
    base = mjcf_xml(model, values)
    for changes, old, new in (
            ((("friction", 0.25),), 'friction="1 0.005 0.0001"',
             'friction="0.25 0.005 0.0001"'),
            ((("solref", 0.01),), 'solref="0.005 1"', 'solref="0.01 1"'),
            ((("margin", 0.0),), 'margin="0.00022"', 'margin="0"'),
            ((("torque_limit", 3.5),), re.search(r'forcerange="[^"]+"', base).group(0),
             'forcerange="-3.5 3.5"')):
        varied = mjcf_xml(model, values, changes=changes)
        body, varied_body = base.split("-->", 1)[1], varied.split("-->", 1)[1]  # no preamble
        assert body.count(old) > 0 and varied_body.count(new) == body.count(old), changes
        assert varied_body.replace(new, old) == body, changes
    sixteen = mjcf_xml(model, values, changes=(("rollers", 16),))
    rollers = re.compile(r'<body name="roller\d+_')
    assert len(rollers.findall(sixteen)) == 4 * 16 and len(rollers.findall(base)) == 4 * 12
    for bad, message in (((("stiffness", 1.0),), "unknown physics setting 'stiffness'"),
                         ((("rollers", 2),), "rollers = 2: a whole number of at least 3"),
                         ((("friction", -1.0),), "friction = -1: must be positive")):
        with pytest.raises(ValueError, match=message):
            vary(nominal, bad)
