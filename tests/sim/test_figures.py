"""Figures in the format their suffix names, reproducible bytes, what they draw (the robot's
wheels and body from its description, error and heading panels, any number of curves), and
simulate's outputs written as one set (--csv and --plot: both or neither)."""

import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from symkin import SymkinError
from symkin.cli import main
from symkin.sim import plots
from symkin.sim.plots import Curve, Panel
from tests.conftest import model_of

SIGNATURES = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "svg": b"<?xml"}

FIGURE = """
import numpy as np
from symkin.sim import plots

t = np.linspace(0.0, 2.0 * np.pi, 50)
poses = np.column_stack([np.sin(t), 1.0 - np.cos(t), t])
wheels = tuple(plots.WheelShape(name, i, "fixed", 0.0, y, 0.0, 0.0, 0.2, 0.05)
               for i, (name, y) in enumerate((("left", 0.15), ("right", -0.15)), start=1))
robot = plots.Footprint("test", np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]),
                        wheels)


def figure(fmt):
    return plots.plot_paths("a circle", [plots.Curve("ideal", poses, t),
                                         plots.Curve("run", poses * 1.01, t)], robot, fmt=fmt)
"""


def _figure(fmt: str) -> bytes:
    scope: dict = {}
    exec(FIGURE, scope)
    return scope["figure"](fmt)


def _leftovers(folder):
    return sorted(p.name for p in folder.rglob("*") if p.name.startswith("."))


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_each_format_is_what_its_name_says(fmt):
    data = _figure(fmt)
    assert data.startswith(SIGNATURES[fmt]) and len(data) > 5000
    if fmt == "svg":
        assert ET.fromstring(data).tag == "{http://www.w3.org/2000/svg}svg"
    if fmt == "pdf":
        assert data.rstrip().endswith(b"%%EOF") and b"CreationDate" not in data


def test_figures_are_byte_identical_across_runs():
    """Within a process and in a fresh interpreter (no dates, no random ids)."""
    here = {fmt: _figure(fmt) for fmt in SIGNATURES}
    assert here == {fmt: _figure(fmt) for fmt in SIGNATURES}
    code = FIGURE + "\nimport sys\nfor f in ('png', 'pdf', 'svg'):\n" \
        "    data = figure(f)\n    sys.stdout.buffer.write(len(data).to_bytes(8, 'big') + data)\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True).stdout
    fresh = {}
    for fmt in SIGNATURES:
        size = int.from_bytes(out[:8], "big")
        fresh[fmt], out = out[8:8 + size], out[8 + size:]
    assert fresh == here


@pytest.mark.parametrize(("name", "fmt"), [("a.png", "png"), ("b.PDF", "pdf"), ("c.svg", "svg"),
                                           ("d.tar.svg", "svg")])
def test_figure_format_follows_the_suffix(name, fmt):
    assert plots.figure_format(name) == fmt


@pytest.mark.parametrize("name", ["x.jpg", "x", "x.png.bak", "x.eps"])
def test_other_suffixes_are_refused(name):
    suffix = name[name.rfind("."):] if "." in name else ""
    with pytest.raises(SymkinError) as info:
        plots.figure_format(name)
    assert str(info.value) == (f"--plot {name}: unsupported figure format {suffix!r} (use "
                               ".png, .pdf or .svg)")


def test_simulate_writes_the_format_of_the_suffix(capsys, tmp_path):
    for fmt in SIGNATURES:
        path = tmp_path / f"path.{fmt}"
        assert main(["simulate", "tricycle", "--primitive", "left_30deg", "--plot", str(path),
                     "-q"]) == 0
        assert path.read_bytes().startswith(SIGNATURES[fmt])
        assert capsys.readouterr().out.splitlines()[-1] == str(path)
    assert _leftovers(tmp_path) == []


def test_a_bad_suffix_is_refused_before_any_simulation(capsys, tmp_path, monkeypatch):
    from symkin.verify import check

    def no_simulation(*args, **kwargs):
        raise AssertionError("the simulation ran")

    monkeypatch.setattr(check, "numpy_target", no_simulation)
    monkeypatch.setattr("symkin.sim.study.run_trajectory", no_simulation)
    plot = tmp_path / "x.jpg"
    code = main(["simulate", "diffdrive", "--trajectory", "circle", "--csv",
                 str(tmp_path / "x.csv"), "--plot", str(plot)])
    _, err = capsys.readouterr()
    assert code == 2
    assert err == (f"symkin: error: --plot {plot}: unsupported figure format '.jpg' (use .png, "
                   ".pdf or .svg)\n")
    assert list(tmp_path.iterdir()) == []


def test_csv_and_plot_are_written_together_or_not_at_all(capsys, tmp_path):
    csv, plot = tmp_path / "run.csv", tmp_path / "run.png"
    plot.mkdir()  # a folder where the figure should go
    argv = ["simulate", "diffdrive", "--trajectory", "circle", "--csv", str(csv),
            "--plot", str(plot), "-q"]
    code = main(argv)
    out, err = capsys.readouterr()
    # refused before the simulation (symkin.files.check_destinations), naming the option
    assert code == 2 and err == f"symkin: error: --plot {plot}: is a folder, not a file\n"
    assert not csv.exists() and list(plot.iterdir()) == [] and _leftovers(tmp_path) == []
    plot.rmdir()
    assert main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-2:] == [str(csv), str(plot)]
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data.dtype.names == ("t", "x", "y", "theta", "x_ref", "y_ref", "theta_ref")
    assert len(data) == 1001 and data["t"][-1] == 10.0
    # the last row is the final pose printed, the reference is the circle of radius 1
    x, y, theta = (float(v) for v in re.findall(r"= (-?[0-9.]+)", out[-3]))
    assert (data["x"][-1], data["y"][-1], data["theta"][-1]) == pytest.approx(
        (x, y, theta), abs=1e-6)
    assert np.allclose(np.hypot(data["x_ref"], data["y_ref"] - 1.0), 1.0)
    assert plot.read_bytes().startswith(SIGNATURES["png"]) and _leftovers(tmp_path) == []


def test_csv_and_plot_on_one_file_are_refused(capsys, tmp_path):
    path = tmp_path / "same.png"
    code = main(["simulate", "diffdrive", "--primitive", "forward", "--csv", str(path),
                 "--plot", str(path)])
    assert code == 2 and "--csv and --plot name the same file" in capsys.readouterr().err
    assert not path.exists()


def _ids(svg: bytes) -> list[str]:
    """The ids of an SVG figure's elements, in document order."""
    return [e.get("id") for e in ET.fromstring(svg).iter() if e.get("id")]


def _inside(points: np.ndarray, body: np.ndarray) -> bool:
    """All points inside the convex polygon ``body`` (counter-clockwise corners)."""
    edges = np.roll(body, -1, axis=0) - body
    rel = points[:, None, :] - body[None, :, :]
    return bool(np.all(edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0] >= 0))


def test_wheels_are_drawn_from_the_description():
    """Rectangles of diameter 2 r by width 0.25 r at each contact point, long side along the
    rolling direction alpha + beta - pi/2; the body encloses them."""
    cases = {"diffdrive": [(0.0, 0.2, 0.0), (0.0, -0.2, 0.0)],  # (x, y, rolling direction)
             "ackermann": [(0.0, 0.2, 0.0), (0.0, -0.2, 0.0), (0.6, 0.0, 0.0)],
             "omni3": [(0.2 * math.cos(a), 0.2 * math.sin(a), a + math.pi / 2)
                       for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)],
             "mecanum": [(0.2, 0.225, 0.0), (0.2, -0.225, 0.0), (-0.2, 0.225, 0.0),
                         (-0.2, -0.225, 0.0)]}
    radius = {"diffdrive": 0.1, "ackermann": 0.15, "omni3": 0.075, "mecanum": 0.0895}
    for name, expected in cases.items():
        robot = plots.footprint(model_of(name))
        assert [w.name for w in robot.wheels] == [w.name for w in model_of(name).robot.wheels]
        for wheel, (x, y, heading), outline in zip(robot.wheels, expected,
                                                   robot.wheel_outlines()):
            assert (wheel.x, wheel.y) == pytest.approx((x, y), abs=1e-12), name
            assert math.remainder(wheel.heading - heading, math.pi) == pytest.approx(0, abs=1e-12)
            long_side = outline[1] - outline[0]
            assert np.linalg.norm(long_side) == pytest.approx(2 * radius[name])
            assert np.linalg.norm(outline[3] - outline[0]) == pytest.approx(0.25 * radius[name])
            assert math.remainder(math.atan2(long_side[1], long_side[0]) - heading,
                                  math.pi) == pytest.approx(0, abs=1e-12)
            assert outline.mean(axis=0) == pytest.approx([x, y], abs=1e-12)
        assert _inside(np.vstack(robot.wheel_outlines()), robot.body), name


def test_the_body_is_round_about_the_origin_or_the_wheels_bounding_box():
    for name in ("diffdrive", "omni3"):  # wheels equidistant from the origin: a circle
        body = plots.footprint(model_of(name)).body
        distance = np.hypot(body[:, 0], body[:, 1])
        assert np.ptp(distance) < 1e-12 and body.mean(axis=0) == pytest.approx([0, 0], abs=1e-12)
    # the differential drive's body is deeper than its wheels (2 r = 0.2 m) and wider than L
    body = plots.footprint(model_of("diffdrive")).body
    assert np.ptp(body[:, 0]) > 0.2 and np.ptp(body[:, 1]) > 0.4 + 0.025
    for name in ("ackermann", "mecanum"):  # a rectangle around the wheels, margin r / 5
        robot = plots.footprint(model_of(name))
        corners = np.vstack(robot.wheel_outlines())
        margin = 0.1 * max(w.diameter for w in robot.wheels)
        assert robot.body.min(axis=0) == pytest.approx(corners.min(axis=0) - margin)
        assert robot.body.max(axis=0) == pytest.approx(corners.max(axis=0) + margin)


def test_misaligned_and_steered_wheels_are_turned():
    model = model_of("diffdrive")
    robot = plots.footprint(model, {"delta_left": math.radians(5), "delta_right": math.radians(2)})
    for wheel, delta in zip(robot.wheels, (5, 2)):
        outline = wheel.outline()
        angle = math.degrees(math.atan2(*(outline[1] - outline[0])[::-1]))
        assert angle == pytest.approx(delta)  # positive delta: counter-clockwise
        nominal = wheel.outline(misaligned=False)
        assert nominal[1, 1] == pytest.approx(nominal[0, 1])  # along x
    assert np.array_equal(robot.body, plots.footprint(model).body)  # the body stays
    car = plots.footprint(model_of("ackermann"))
    front = car.wheel_outlines(np.array([math.radians(30)]))[2]
    assert math.degrees(math.atan2(*(front[1] - front[0])[::-1])) == pytest.approx(30)
    assert np.allclose(car.wheel_outlines(np.array([0.5]))[:2], car.wheel_outlines()[:2])


def test_the_layout_figure_draws_every_wheel_of_every_robot():
    names = ("diffdrive", "ackermann", "omni3", "mecanum", "omni4", "swerve4")
    robots = [(name, plots.footprint(model_of(name))) for name in names]
    ids = _ids(plots.plot_layouts("robots", robots, fmt="svg"))
    assert [i for i in ids if i.startswith("layout-")] == [f"layout-{k}" for k in range(6)]
    for name in names:
        wheels = [i for i in ids if i.startswith(f"wheel-{name}-")]
        assert wheels == [f"wheel-{name}-{w.name}" for w in model_of(name).robot.wheels], name
    assert sum(i.startswith("wheel-") for i in ids) == 2 + 3 + 3 + 4 + 4 + 4


def test_error_panels_per_path_and_heading_panels_where_the_path_is_a_point():
    t = np.linspace(0.0, 10.0, 101)
    line = np.column_stack([0.5 * t, 0 * t, 0 * t])
    turning = np.column_stack([0 * t, 0 * t, 0.5 * t])
    drift = line + [0.0, 0.01, 0.0]
    panels = [Panel("line", [Curve("ideal", line, t), Curve("kinematic", drift, t),
                             Curve("physics", line * 1.01, t)]),
              Panel("turn", [Curve("kinematic", turning, t)]),
              Panel("no times", [("ideal", line), ("kinematic", drift)])]
    assert [p.kinds() for p in panels] == [["path", "error"], ["path", "heading"], ["path"]]
    ids = _ids(plots.plot_panels("panels", panels, fmt="svg"))
    assert [i for i in ids if re.fullmatch(r"(path|error|heading|layout)-\d", i)] == [
        "path-0", "error-0", "path-1", "heading-1", "path-2"]
    assert plots.curve_errors(Curve("k", drift, t), Curve("ideal", line, t)) == \
        pytest.approx(np.full(101, 0.01))
    # sampled differently (a physics run at its own rate): the reference is interpolated
    fine = np.linspace(0.0, 10.0, 1001)
    fine_drift = np.column_stack([0.5 * fine, 0 * fine + 0.01, 0 * fine])
    assert plots.curve_errors(Curve("k", fine_drift, fine), Curve("ideal", line, t)) == \
        pytest.approx(np.full(1001, 0.01))


def test_in_place_rotation_is_told_from_a_path():
    t = np.linspace(0.0, 10.0, 1001)
    assert plots.turns_in_place(Curve("c", np.column_stack([0 * t, 0 * t, 0.5 * t]), t))
    assert not plots.turns_in_place(Curve("c", np.column_stack([0.5 * t, 0 * t, 0 * t]), t))
    assert not plots.turns_in_place(Curve("c", np.zeros((1001, 3)), t))  # standing still
    # a rotation about a point 0.1 m away draws a circle: the path shows it
    circle = np.column_stack([0.1 * np.sin(0.5 * t), 0.1 * (1 - np.cos(0.5 * t)), 0.5 * t])
    assert not plots.turns_in_place(Curve("c", circle, t))


def test_a_single_panel_puts_its_error_and_robot_beside_the_path():
    t = np.linspace(0.0, 10.0, 101)
    poses = np.column_stack([np.sin(t), 1 - np.cos(t), t])
    robot = plots.footprint(model_of("diffdrive"), {"delta_left": 0.1})
    curves = [Curve("ideal", poses, t)] + [Curve(f"run {k}", poses * (1 + k / 100), t)
                                           for k in range(4)]  # any number of curves
    panel = Panel("paths", curves, robot, robot_on="run 3", layout=True)
    assert panel.kinds() == ["path", "error", "layout"]
    svg = plots.plot_panels("one", [panel], fmt="svg")
    ids = _ids(svg)
    assert [i for i in ids if re.fullmatch(r"(path|error|layout)-0", i)] == [
        "path-0", "error-0", "layout-0"]
    assert [i for i in ids if i.startswith("wheel-")] == ["wheel-diffdrive-left",
                                                          "wheel-diffdrive-right"]
    assert svg.count(b"delta = +5.73 deg") == 1  # the misaligned wheel, in the layout
