"""``symkin.physics.outlines``: the robot seen from above as MuJoCo compiled it: each geom's
shadow has the size the physics settings give it, where the layout puts it."""

import math

import numpy as np
import pytest

from symkin.targets.mjcf.layout import SUPPORT_RADIUS
from symkin.targets.mjcf.rollers import ROLLER_SPHERES
from symkin.targets.mjcf.writer import mjcf_xml, physical_model
from tests.conftest import model_of, require_module


def _area(polygon: np.ndarray) -> float:
    x, y = polygon.T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_every_geom_has_its_size_and_place():
    require_module("mujoco")
    from symkin.physics.outlines import top_view

    model = model_of("diffdrive")
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    layout, settings = physical_model(model, values)
    found = top_view(mjcf_xml(model))
    kinds = [o.kind for o in found]
    assert kinds == ["chassis", "wheel", "wheel", "support", "support"]
    chassis = found[0].polygon
    length, width = settings.footprint
    assert np.ptp(chassis, axis=0) == pytest.approx([length, width], rel=1e-9)
    for outline, wheel, phys in zip(found[1:3], layout.wheels, settings.wheels):
        extent = np.ptp(outline.polygon, axis=0)  # a wheel rolling along x: its diameter
        assert extent[0] == pytest.approx(2 * wheel.radius, rel=0.01)
        assert extent[1] == pytest.approx(phys.width, rel=0.01)
        assert outline.polygon.mean(axis=0) == pytest.approx(wheel.position, abs=1e-3)
        assert _area(outline.polygon) > 0  # counter-clockwise
    assert len(layout.supports) == 2
    for outline, support in zip(found[3:], layout.supports):
        radius = float(np.ptp(outline.polygon[:, 0])) / 2
        assert radius == pytest.approx(SUPPORT_RADIUS, rel=1e-3)
        assert _area(outline.polygon) == pytest.approx(math.pi * radius**2, rel=0.02)
        assert outline.polygon.mean(axis=0) == pytest.approx(support, abs=1e-3)


def test_every_roller_sphere_is_drawn():
    require_module("mujoco")
    from symkin.physics.outlines import top_view

    model = model_of("mecanum")
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    rollers = sum(w.rollers for w in physical_model(model, values)[1].wheels)
    found = top_view(mjcf_xml(model))
    assert sum(o.kind == "roller" for o in found) == rollers * ROLLER_SPHERES
    ideal = top_view(mjcf_xml(model, swedish_contact="ideal"))
    assert [o.kind for o in ideal] == ["chassis"] + ["wheel"] * 4  # one capsule per wheel
