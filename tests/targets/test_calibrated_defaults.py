"""A calibrated description: every target defaults to the calibrated values and says so."""

import pytest
import yaml

from symkin import derive, load_robot
from symkin.files import write_files
from symkin.runtime import load_module
from symkin.targets import render_targets
from symkin.targets.c.runner import CRunner
from tests.conftest import calibrated_diffdrive, require_tool

CALIBRATED = {"r": 0.1, "L": 0.405, "radius_left": 0.1008, "radius_right": 0.0995,
              "delta_left": 0.01, "delta_right": 0.0}
PREAMBLE = "Calibrated: the parameter defaults carry values calibrated from run1.csv."


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("calibrated")
    model = derive(load_robot(calibrated_diffdrive(folder)))
    files = render_targets(model, ["numpy", "casadi", "c", "latex", "markdown", "mjcf", "ros2"])
    paths = {path.name: path for path in write_files(folder / "out", files)}
    return model, paths


def test_every_generated_file_says_it_carries_calibrated_values(calibrated):
    _, paths = calibrated
    for name, path in paths.items():
        head = path.read_text(encoding="utf-8")[:3000]
        if name.endswith(".yaml"):  # comment paragraphs, wrapped
            flat = " ".join(line.lstrip("# ") for line in head.splitlines())
            assert "L = 0.405 m. Calibrated from run1.csv." in flat, name
        else:
            assert PREAMBLE in head, name


def test_numpy_defaults_are_the_calibrated_values(calibrated):
    _, paths = calibrated
    module = load_module(paths["diffdrive_numpy.py"])
    assert module.DEFAULT_PARAMS == CALIBRATED
    text = paths["diffdrive_numpy.py"].read_text()
    assert '"radius_left": 0.1008,  # calibrated from run1.csv (nominal 0.1)' in text
    assert '"r": 0.1,\n' in text  # not calibrated: no note


def test_casadi_defaults_are_the_calibrated_values(calibrated):
    pytest.importorskip("casadi")
    _, paths = calibrated
    module = load_module(paths["diffdrive_casadi.py"])
    assert module.DEFAULT_PARAMS == CALIBRATED
    assert list(map(float, module.params_vector().full().ravel())) == list(CALIBRATED.values())
    assert '"L": 0.405,  # calibrated from run1.csv (nominal 0.4)' in \
        paths["diffdrive_casadi.py"].read_text()


def test_c_params_default_fills_the_calibrated_values(calibrated, tmp_path):
    require_tool("gcc")
    model, paths = calibrated
    text = paths["diffdrive.h"].read_text()
    assert "p->radius_right = DIFFDRIVE_LIT(0.099500000000000005); /* calibrated from " \
           "run1.csv (nominal 0.1) */" in text
    runner = CRunner(model, tmp_path, header=paths["diffdrive.h"])
    struct = runner.params()
    got = {name: getattr(struct, name) for name, _ in struct._fields_}
    assert got == pytest.approx(CALIBRATED, rel=1e-15, abs=0)


def test_ros2_multipliers_are_calibrated_over_nominal(calibrated):
    _, paths = calibrated
    params = yaml.safe_load(paths["diffdrive_ros2_controllers.yaml"].read_text())
    values = params["diff_drive_controller"]["ros__parameters"]
    assert values["left_wheel_radius_multiplier"] == pytest.approx(1.008, rel=1e-12)
    assert values["right_wheel_radius_multiplier"] == pytest.approx(0.995, rel=1e-12)
    assert values["wheel_separation_multiplier"] == pytest.approx(1.0125, rel=1e-12)
    assert values["wheel_radius"] == 0.1 and values["wheel_separation"] == 0.4


def test_mjcf_and_latex_carry_the_calibrated_values(calibrated):
    _, paths = calibrated
    xml = paths["diffdrive.xml"].read_text()
    assert "at\n  its calibrated parameters;" in xml and "radius_left = 0.1008 m" in xml
    tex = paths["diffdrive.tex"].read_text()
    assert "Calibrated values (from run1.csv)" in tex and "r_{L} = 0.1008$~m" in tex
    md = paths["diffdrive.md"].read_text()
    assert "Calibrated values (from run1.csv)" in md and "$r_{L} = 0.1008$ m," in md
