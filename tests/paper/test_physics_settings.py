"""The report's Physics paragraph and Table 6's words come from the settings the runs use: a
robot described with 8 rollers a wheel, another tick, another settling time and the other
misalignment sign appear as such (issue 24: no setting written as a literal)."""

from __future__ import annotations

import numpy as np

from symkin.derivation import derive
from symkin.description import load_robot
from symkin.description.loader import preset_path
from symkin.paper import misalignment, physics_settings
from symkin.paper.settings import ROBOTS, PaperSettings
from symkin.paper.variants import paper_car
from symkin.physics import engine
from symkin.sim.study import Run
from symkin.targets.mjcf.writer import physical_model


def test_the_physics_paragraph_prints_the_settings_it_is_given(tmp_path, monkeypatch):
    text = preset_path("mecanum").read_text(encoding="utf-8").replace(
        "[[wheels]]\n", "[[wheels]]\nphysics = { rollers = 8 }\n")
    path = tmp_path / "mecanum.toml"
    path.write_text(text, encoding="utf-8")
    models = {name: derive(load_robot(name)) for name in ROBOTS}
    models["car4"] = derive(paper_car(models["ackermann"].robot))
    models["mecanum"] = derive(load_robot(path))
    monkeypatch.setattr(engine, "SETTLE", 0.45)
    md = "\n".join(physics_settings.section(models, PaperSettings(dt=0.02)))
    assert "held over each 0.02 s tick" in md and "settles the robot for 0.45 s" in md
    assert "then starts at rest, standing on its wheels" in md and "`--start rest`" in md
    assert "also give the runs started moving" in md
    assert "per wheel: omni3 12, mecanum 8" in md
    rows = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ")}
    assert rows["mecanum"].endswith("| rollers: 8 passive rollers per wheel |")
    assert rows["omni3"].endswith("| rollers: 12 passive rollers per wheel |")
    assert rows["diffdrive"].endswith("| none |")
    other = "\n".join(physics_settings.section(models, PaperSettings(
        start="moving", swedish_contact="ideal")))
    assert "then starts moving at the reference's initial twist" in other
    assert "also give the runs started from rest" in other
    assert "the Swedish wheels of omni3, mecanum are ideal" in other
    assert "| ideal: one contact per wheel, friction along the roller axis only |" in other
    assert "diffdrive stands on 2 frictionless balls" in md
    # the torque limit, as the MJCF model of the robot has it
    values = {k: float(v) for k, v in models["diffdrive"].robot.defaults().items()}
    expected = physical_model(models["diffdrive"], values)[1].torque_limit
    header = next(line for line in md.splitlines() if line.startswith("| robot |"))
    row = next(line for line in md.splitlines() if line.startswith("| diffdrive |"))
    column = [c.strip() for c in header.split("|")].index("motor torque limit")
    assert [c.strip() for c in row.split("|")][column] == f"{expected:.3g} N m"
    assert expected > 0


def test_table_6_says_which_way_the_wheels_point_and_the_robot_drifts():
    run = Run(np.zeros(2), np.array([[0, 0, 0], [1.0, -0.0123, 0.1]]))
    assert misalignment._drift((-0.05, -0.02), run) == (
        "both wheels turned to the right make the robot drift to the right, final y = "
        "-0.0123 m")
    left = Run(np.zeros(2), np.array([[0, 0, 0], [1.0, 0.2, 0.1]]))
    assert misalignment._drift((0.05, -0.02), left).startswith(
        "the wheels turned opposite ways make the robot drift to the left")
