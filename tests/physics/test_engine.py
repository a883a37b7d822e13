"""Open-loop runs in MuJoCo against the kinematic model and against closed-form physics
expectations (the issue's acceptance cases)."""

import functools
import math
import re

import numpy as np
import pytest

from symkin.cli import main
from symkin.errors import SymkinError
from symkin.paper.swedish import geometric_fraction
from symkin.sim import study
from symkin.sim.primitives import primitives_for
from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module


@pytest.fixture(autouse=True)
def _mujoco():
    require_module("mujoco")


def _engine():
    from symkin.physics import engine

    return engine


def _primitive(name, numpy_of, prim_name):
    model, module = model_of(name), numpy_of(name)
    prim = next(p for p in primitives_for(model, module) if p.name == prim_name)
    return model, module, prim


def test_diffdrive_straight_and_1m_arc_follow_the_kinematic_path_within_millimetres(numpy_of):
    model, module, prim = _primitive("diffdrive", numpy_of, "forward")
    physics = study.run_primitive_in(_engine().Simulator, model, module, prim, 0.01, 10.0,
                                     start="moving")
    exact = study.run_primitive(module, prim, 0.01, 10.0, "exact")
    assert np.max(study.position_errors(physics.poses, exact.poses)) < 1e-3
    # the 1 m circle: commands from the IK; the exact arc integrates the same held commands
    run = study.run_trajectory_in(_engine().Simulator, model, module, circle(1.0, 10.0),
                                  start="moving")
    kinematic = study.run_trajectory(model, module, circle(1.0, 10.0), 0.01, "exact")
    assert np.max(study.position_errors(run.poses, kinematic.poses)) < 5e-3
    assert float(run.metrics()["rmse"]) < 5e-3


@pytest.mark.parametrize(("name", "prim_name"), [("omni3", "plus_y"), ("mecanum", "left")])
def test_lateral_moves_lose_what_the_roller_geometry_predicts_and_nothing_when_ideal(
        name, prim_name, numpy_of):
    """Passive rollers: the commanded distance (3 m, 5 m) less what the rollers' geometry
    gives away (``paper.swedish.geometric_fraction``: 98.30 % for the mecanum's
    12 rollers, 99.96 % for omni3's), within 0.2 %; ideal Swedish contact (one contact per
    wheel, friction along the roller axis only): at least 99.5 % (measured 100.02 % and
    100.03 %: the wheels sink a little into the floor). No sideways drift or yaw either way."""
    model, module, prim = _primitive(name, numpy_of, prim_name)
    engine = _engine()
    commanded = study.run_primitive(module, prim, 0.01, 10.0, "exact").poses[-1]
    assert commanded[1] > 2.9 and abs(commanded[0]) < 1e-9
    # the prediction against the numbers of an independent script (the lowest sphere of every
    # roller at 4,000 wheel angles, the sideways constraint along its axis): 98.30 %, 99.96 %
    predicted = geometric_fraction(model, module, prim)
    assert predicted == pytest.approx({"omni3": 0.9996, "mecanum": 0.9830}[name], abs=1e-4)
    for contact, fraction in (("rollers", predicted), ("ideal", 1.0)):
        simulator = functools.partial(engine.Simulator, swedish_contact=contact)
        end = study.run_primitive_in(simulator, model, module, prim, 0.01, 10.0,
                                     start="moving").poses[-1]
        assert end[1] / commanded[1] == pytest.approx(fraction, abs=2e-3)
        assert end[1] >= 0.995 * commanded[1] or contact == "rollers"
        assert abs(end[0]) < 0.01 * commanded[1] and abs(end[2]) < 0.01


@pytest.mark.parametrize("degrees", [10, 20, 30])
def test_ackermann_drives_a_circle_of_radius_wheelbase_over_tan_delta(degrees, numpy_of):
    model, module = model_of("ackermann"), numpy_of("ackermann")
    wheelbase, v, delta = 0.6, 0.5, math.radians(degrees)
    twist = np.array([v, 0.0, v * math.tan(delta) / wheelbase])
    u = module.ik_local(twist)
    assert u[2] == pytest.approx(delta)
    _, poses = _engine().Simulator(model).run(lambda t: u, 0.01, 20.0, None, twist)
    x, y = poses[:, 0], poses[:, 1]
    cx, cy, c = np.linalg.lstsq(np.c_[2 * x, 2 * y, np.ones_like(x)], x**2 + y**2,
                                rcond=None)[0]
    radius = math.sqrt(c + cx**2 + cy**2)
    assert radius == pytest.approx(wheelbase / math.tan(delta), rel=5e-3)
    assert abs(cx) < 0.01 and cy == pytest.approx(radius, rel=5e-3)


def test_misaligned_diffdrive_drifts_with_parallel_yaw_and_scrubs_with_toe_in(numpy_of):
    """Both wheels turned by +2 deg: the robot rolls along the turned wheels and drifts
    left by d sin(2 deg); toe-in (left -2 deg, right +2 deg): no drift, the wheels fight and
    the robot covers less than the commanded 5 m. The kinematic model (Sigma from the nominal
    wheels) predicts no drift in either case."""
    model, module, prim = _primitive("diffdrive", numpy_of, "forward")
    d = math.radians(2.0)
    parallel = {"delta_left": d, "delta_right": d}
    toe_in = {"delta_left": -d, "delta_right": d}
    engine = _engine()
    drift = study.run_primitive_in(engine.Simulator, model, module, prim, 0.01, 10.0,
                                   params=parallel, start="moving").poses[-1]
    scrub = study.run_primitive_in(engine.Simulator, model, module, prim, 0.01, 10.0,
                                   params=toe_in, start="moving").poses[-1]
    assert drift[1] == pytest.approx(5.0 * math.sin(d), rel=0.02)
    assert drift[0] == pytest.approx(5.0 * math.cos(d), rel=0.01)
    assert abs(scrub[1]) < 1e-3 and 4.5 < scrub[0] < 5.0 * math.cos(d)
    for params in (parallel, toe_in):
        kinematic = study.run_primitive(module, prim, 0.01, 10.0, "exact", params).poses[-1]
        assert abs(kinematic[1]) < 1e-12


def test_two_identical_runs_give_identical_poses(numpy_of):
    model, module = model_of("mecanum"), numpy_of("mecanum")
    runs = [study.run_trajectory_in(_engine().Simulator, model, module, circle(1.0, 2.0)).poses
            for _ in range(2)]
    assert np.array_equal(runs[0], runs[1])


def test_simulate_with_mujoco_prints_the_summary_and_writes_the_same_columns(tmp_path, capsys):
    """From rest (the default) the diff drive lags its circle while it accelerates: the
    printed RMSE and cross-track error are those of the written columns, the cross-track error
    smaller than the RMSE (a lag along the path does not count); started moving it follows
    the circle within 5 mm."""
    kinematic, rest, moving = tmp_path / "k.csv", tmp_path / "r.csv", tmp_path / "m.csv"
    assert main(["simulate", "diffdrive", "--trajectory", "circle", "--csv", str(kinematic),
                 "-q"]) == 0
    assert main(["simulate", "diffdrive", "--trajectory", "circle", "--engine", "mujoco",
                 "--csv", str(rest), "-q"]) == 0
    out = capsys.readouterr().out
    assert "diffdrive, circle, mujoco, dt = 0.01 s: position RMSE" in out
    assert "physics run started at rest" in out
    assert main(["simulate", "diffdrive", "--trajectory", "circle", "--engine", "mujoco",
                 "--start", "moving", "--csv", str(moving), "-q"]) == 0
    assert "started moving at the reference's initial twist" in capsys.readouterr().out
    k, r, m = (np.genfromtxt(f, delimiter=",", names=True) for f in (kinematic, rest, moving))
    assert k.dtype.names == m.dtype.names == r.dtype.names == (
        "t", "x", "y", "theta", "x_ref", "y_ref", "theta_ref")
    assert np.array_equal(k["x_ref"], m["x_ref"]) and len(m) == 1001
    assert np.max(np.hypot(m["x"] - m["x_ref"], m["y"] - m["y_ref"])) < 5e-3
    errors = np.hypot(r["x"] - r["x_ref"], r["y"] - r["y_ref"])
    rmse = math.sqrt(np.mean(errors**2))
    printed = re.findall(r"mujoco.*position RMSE (\S+) m.*cross-track RMS (\S+) m", out)[0]
    assert float(printed[0]) == pytest.approx(rmse, rel=1e-3) and rmse > 0.05
    assert float(printed[1]) < 0.5 * rmse


def test_without_mujoco_the_engine_says_how_to_install_it(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    with pytest.raises(SymkinError, match=r"pip install 'symkin\[physics\]'"):
        _engine().mujoco_module()
    assert main(["simulate", "diffdrive", "--primitive", "forward", "--engine", "mujoco"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "symkin[physics]" in err[0]


def test_an_unstable_simulation_is_one_line_and_leaves_no_mujoco_log(tmp_path, monkeypatch,
                                                                     capsys):
    """MuJoCo resets a state that blows up and only counts a warning (it would also write
    MUJOCO_LOG.TXT into the working folder): symkin reads the counters and refuses."""
    from tests.conftest import ROOT

    text = (ROOT / "symkin/description/presets/ackermann.toml").read_text()
    text = text.replace("mass = 15.30", "mass = 15.30\ntimestep = 0.01\nsteer_gain = 1e6\n"
                        "torque_limit = 1e6")
    path = tmp_path / "stiff.toml"
    path.write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(path), "--trajectory", "circle", "--engine", "mujoco",
                 "-q"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    (line,) = captured.err.strip().splitlines()
    assert "the physics simulation became unstable" in line and "physics.timestep" in line
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
