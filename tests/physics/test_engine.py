"""Open-loop runs in MuJoCo against the kinematic model and against closed-form physics
expectations (the issue's acceptance cases)."""

import math

import numpy as np
import pytest

from symkin.cli import main
from symkin.errors import SymkinError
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
    physics = study.run_primitive_in(_engine().Simulator, model, module, prim, 0.01, 10.0)
    exact = study.run_primitive(module, prim, 0.01, 10.0, "exact")
    assert np.max(study.position_errors(physics.poses, exact.poses)) < 1e-3
    # the 1 m circle: commands from the IK; the exact arc integrates the same held commands
    run = study.run_trajectory_in(_engine().Simulator, model, module, circle(1.0, 10.0))
    kinematic = study.run_trajectory(model, module, circle(1.0, 10.0), 0.01, "exact")
    assert np.max(study.position_errors(run.poses, kinematic.poses)) < 5e-3
    assert float(run.metrics()["rmse"]) < 5e-3


@pytest.mark.parametrize(("name", "prim_name"), [("omni3", "plus_y"), ("mecanum", "left")])
def test_lateral_moves_reach_95_percent_without_drift_or_yaw(name, prim_name, numpy_of):
    """Real passive rollers: the commanded distance (3 m, 5 m) at 95 % or more (measured:
    99.9 % omni3, 98.3 % mecanum with 12 rollers), sideways drift under 1 % of it."""
    model, module, prim = _primitive(name, numpy_of, prim_name)
    end = study.run_primitive_in(_engine().Simulator, model, module, prim, 0.01, 10.0).poses[-1]
    commanded = study.run_primitive(module, prim, 0.01, 10.0, "exact").poses[-1]
    assert commanded[1] > 2.9 and abs(commanded[0]) < 1e-9
    assert end[1] >= 0.95 * commanded[1]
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
                                   params=parallel).poses[-1]
    scrub = study.run_primitive_in(engine.Simulator, model, module, prim, 0.01, 10.0,
                                   params=toe_in).poses[-1]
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
    kinematic, physics = tmp_path / "k.csv", tmp_path / "p.csv"
    assert main(["simulate", "diffdrive", "--trajectory", "circle", "--csv", str(kinematic),
                 "-q"]) == 0
    assert main(["simulate", "diffdrive", "--trajectory", "circle", "--engine", "mujoco",
                 "--csv", str(physics), "-q"]) == 0
    out = capsys.readouterr().out
    assert "diffdrive, circle, mujoco, dt = 0.01 s: position RMSE" in out
    k, p = (np.genfromtxt(f, delimiter=",", names=True) for f in (kinematic, physics))
    assert k.dtype.names == p.dtype.names == ("t", "x", "y", "theta", "x_ref", "y_ref",
                                              "theta_ref")
    assert np.array_equal(k["x_ref"], p["x_ref"]) and len(p) == 1001
    assert np.max(np.hypot(p["x"] - p["x_ref"], p["y"] - p["y_ref"])) < 5e-3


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
