"""``symkin simulate``: primitives, trajectories, the Monte Carlo run, one-line errors."""

import numpy as np
import pytest

from tests.cli.conftest import assert_refused, run


def test_simulate_primitive_and_trajectory_with_csv_and_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "simulate", "mecanum", "--primitive", "left")
    assert code == 0 and "x = 0.000000 m, y = 5.000000 m" in out
    csv, png = tmp_path / "run.csv", tmp_path / "run.png"
    code, out, _ = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                       "--set", "delta_left=5deg", "--set", "delta_right=2deg",
                       "--neglect-misalignment", "--csv", str(csv), "--plot", str(png))
    assert code == 0 and "position RMSE 2.819e-02 m" in out
    assert csv.read_text().splitlines()[0] == "t,x,y,theta,x_ref,y_ref,theta_ref"
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_monte_carlo(capsys):
    code, out, err = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                         "--misalign-spread", "1deg", "--samples", "500")
    assert code == 0 and "500 robots" in out and "p95" in out and "rollouts" in err


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "diffdrive"], "exactly one of --primitive"),
    (["simulate", "diffdrive", "--primitive", "jump"], "unknown primitive 'jump'"),
    (["simulate", "omni4", "--primitive", "jump"], "unknown primitive 'jump' for omni4 "
     "(available: forward, backward, left, right, rotate_ccw, rotate_cw)"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--set", "delta_nose=1deg"],
     "has no parameter 'delta_nose'"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--set", "L"], "expected NAME=VALUE"),
    (["simulate", "ackermann", "--trajectory", "lemniscate", "--T", "40", "--set", "W=1.5"],
     "would need a steering angle"),
    # a physics Monte Carlo run whose commands no sample can follow: before any cluster
    (["simulate", "car4", "--engine", "mujoco", "--trajectory", "lemniscate",
      "--misalign-spread", "1deg"], "lemniscate is infeasible for car4: steering input steer "
     "would need a steering angle of 38.6 deg, its limit is 35.0 deg"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--hold-heading"],
     "needs a holonomic robot"),
    (["simulate", "diffdrive", "--trajectory", "circle", "--ik", "contact"],
     "diffdrive: --ik contact inverts the contact model, and diffdrive is simulated with "
     "forward = 'least-squares' (give --model contact, or describe it with forward = "
     "'contact')"),
    (["simulate", "swerve4", "--trajectory", "circle", "--model", "contact", "--ik", "contact"],
     "swerve4: --ik contact: 'contact' with steered wheels is derived for one or two steering "
     "inputs and two driven wheels or more (this robot: 4, 4)"),
])
def test_simulate_mistakes_are_one_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1


@pytest.mark.parametrize(("argv", "message"), [
    (["--T", "0"], "--T must be a positive"),
    (["--T", "-1"], "--T must be a positive"),
    (["--dt", "nan"], "--dt must be a positive"),
    (["--T", "1e12"], "at most"),
    (["--dt", "0.3"], "not a whole number"),
    (["--T", "10.005", "--dt", "0.01"], "not a whole number"),
    (["--seed", "-1"], "--seed must be >= 0"),
    (["--set", "L=0"], "L must be positive"),
    (["--misalign-spread", "1deg", "--csv", "x.csv"], "--csv is not available"),
    (["--workers", "2"], "--workers applies to a physics Monte Carlo run (--engine mujoco "
     "--misalign-spread)"),
    (["--misalign-spread", "1deg", "--scheduler", "tcp://127.0.0.1:8786"],
     "--scheduler applies to a physics Monte Carlo run"),
    (["--engine", "mujoco", "--misalign-spread", "1deg", "--workers", "0"],
     "--workers must be at least 1, got 0"),
    (["--engine", "mujoco", "--misalign-spread", "1deg", "--workers", "1", "--scheduler",
      "tcp://127.0.0.1:8786"], "give --workers (a local cluster) or --scheduler"),
])
def test_simulate_refuses_bad_numbers(capsys, argv, message):
    code, _, err = run(capsys, "simulate", "diffdrive", "--primitive", "forward", *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_signed_option_values_reach_the_validation(capsys):
    """'--misalign-spread -1deg' is a value, not an option: symkin's own message, not
    argparse's 'expected one argument'."""
    code, _, err = run(capsys, "simulate", "diffdrive", "--trajectory", "circle",
                       "--misalign-spread", "-1deg")
    assert code == 2 and "--misalign-spread must be a positive angle" in err


def test_simulate_model_contact_rolls_a_parallel_yaw_sideways_and_says_so(capsys):
    """Both wheels turned by +2 deg, 0.5 m/s for 10 s: the contact model rolls the robot 5 m
    along the wheels (5 sin 2 deg = 0.174497 m to the left), the paper model 5 / cos 2 deg
    along x."""
    common = ("simulate", "diffdrive", "--primitive", "forward", "--set", "delta_left=2deg",
              "--set", "delta_right=2deg")
    code, out, _ = run(capsys, *common, "--model", "contact")
    assert code == 0
    assert out.splitlines() == [
        "final pose: x = 4.996954 m, y = 0.174497 m, theta = 0.000000 rad",
        "simulated with the contact model (forward = contact: J# = (A^T A + w B^T B)^-1 A^T: "
        "the twist minimising the squared contact-velocity residuals (rolling rows A of the "
        "driven wheels, sliding rows B of the fixed and steered wheels at their actual angles, "
        "weighted by w = lateral_weight))"]
    code, out, _ = run(capsys, *common, "--model", "paper")
    assert code == 0 and out.splitlines() == [
        "final pose: x = 5.003048 m, y = 0.000000 m, theta = 0.000000 rad",
        "simulated with the paper model (forward = least-squares: J# = Sigma (J Sigma)^-1: "
        "admissible motions xi = Sigma eta)"]
    code, out, _ = run(capsys, *common)  # the description's own rule, stated as before
    assert code == 0 and out == "final pose: x = 5.003048 m, y = 0.000000 m, theta = " \
        "0.000000 rad\n"
    # the contact model's own parameter can be set
    code, out, _ = run(capsys, *common, "--model", "contact", "--set", "lateral_weight=4")
    assert code == 0 and "y = 0.174497 m" in out
    code, _, err = run(capsys, *common, "--set", "lateral_weight=4")
    assert code == 2 and "has no parameter 'lateral_weight'" in err


def test_simulate_inverts_the_contact_model_at_the_crab_heading_unless_ik_rolling(capsys):
    """Table 6's misalignment (+5, +2 deg) under --model contact: the contact inverse at the
    crab angle follows the circle within the Euler error (4.441e-3 m, the aligned robot's);
    --ik rolling gives the commands that ignore the drift (0.107 m)."""
    common = ("simulate", "diffdrive", "--trajectory", "circle", "--set", "delta_left=5deg",
              "--set", "delta_right=2deg", "--model", "contact")
    code, out, _ = run(capsys, *common)
    lines = out.splitlines()
    assert code == 0 and "position RMSE 4.441e-03 m" in lines[0]
    assert lines[1].startswith("commands from the contact inverse (u = K^+ xi), heading offset "
                               "from the tangent by the crab angle (3.202 deg at t = 0; started "
                               "at it); FK of the commands misses the reference twist by at "
                               "most ")
    assert float(lines[1].split("at most ")[1].split()[0]) < 1e-12
    for ik in ("rolling", "contact"):  # explicit
        code, out, _ = run(capsys, *common, "--ik", ik)
        rmse = "1.074e-01" if ik == "rolling" else "4.441e-03"
        assert code == 0 and f"position RMSE {rmse} m" in out
        assert ("commands from the contact inverse" in out) == (ik == "contact")
    # skid4's own model is the contact model: its inverse by default, no crab
    code, out, _ = run(capsys, "simulate", "skid4", "--trajectory", "circle")
    assert code == 0 and "position RMSE 4.441e-03 m" in out and "heading along the tangent" in out
    code, out, _ = run(capsys, "simulate", "skid4", "--trajectory", "circle", "--ik", "rolling")
    assert code == 0 and "position RMSE 2.252e+00 m" in out


def _statistics(out: str) -> str:
    return next(line for line in out.splitlines() if line.startswith("  mean "))


def test_monte_carlo_states_the_model_it_simulates(capsys):
    common = ("--trajectory", "circle", "--misalign-spread", "1deg", "--samples", "200", "-q")
    code, out, _ = run(capsys, "simulate", "diffdrive", *common)
    assert code == 0 and out.splitlines()[-1] == (
        "  simulated with the paper model (forward = least-squares: J# = Sigma (J Sigma)^-1: "
        "admissible motions xi = Sigma eta)")
    paper_stats = _statistics(out)
    code, out, _ = run(capsys, "simulate", "diffdrive", *common, "--model", "contact")
    assert code == 0 and out.splitlines()[-1].startswith(
        "  simulated with the contact model (forward = contact: J# = (A^T A + w B^T B)^-1")
    assert _statistics(out) != paper_stats  # the misaligned wheels slip sideways
    # a skid-steer's own rule is the contact model; --model paper takes least squares
    code, out, _ = run(capsys, "simulate", "skid4", *common)
    assert code == 0 and "simulated with the contact model (forward = contact" in out
    code, out, _ = run(capsys, "simulate", "skid4", *common, "--model", "paper")
    assert code == 0 and "simulated with the paper model (forward = least-squares" in out


@pytest.mark.parametrize("robot", ["mecanum", "omni3"])
def test_monte_carlo_of_a_consistent_robot_is_the_same_under_both_models(capsys, robot):
    stats = {}
    for model in ("paper", "contact"):
        code, out, _ = run(capsys, "simulate", robot, "--trajectory", "circle",
                           "--misalign-spread", "2deg", "--samples", "300", "-q", "--model",
                           model)
        assert code == 0 and f"simulated with the {model} model" in out
        stats[model] = [float(v.split()[1]) for v in _statistics(out).split(",")]
    assert np.allclose(stats["paper"], stats["contact"], rtol=1e-12, atol=0)
    assert stats["paper"][0] > 1e-3


def test_model_is_refused_with_the_mujoco_engine(capsys):
    code, _, err = run(capsys, "simulate", "diffdrive", "--primitive", "forward", "--engine",
                       "mujoco", "--model", "contact")
    assert code == 2 and err.count("\n") == 1 and "--model chooses the kinematic model" in err


def test_simulate_car4_arc_ends_where_the_closed_form_says(capsys, tmp_path):
    """One Ackermann steering input at half its 35 deg limit: the bicycle's circle of radius
    W / tan(17.5 deg), W = 0.6 m, at 0.5 m/s for 10 s (exact arcs)."""
    csv, figure = tmp_path / "arc.csv", tmp_path / "arc.svg"
    code, out, _ = run(capsys, "simulate", "car4", "--primitive", "left_17.5deg",
                       "--integrator", "exact", "--csv", str(csv), "--plot", str(figure))
    assert code == 0
    radius = 0.6 / np.tan(np.radians(17.5))
    theta = 0.5 * 10 / radius
    x, y = radius * np.sin(theta), radius * (1 - np.cos(theta))
    assert out.splitlines()[0] == (f"final pose: x = {x:.6f} m, y = {y:.6f} m, theta = "
                                   f"{theta:.6f} rad")
    assert (x, y, theta) == pytest.approx((0.935786, 3.559927, 2.627490), abs=1e-6)
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert (data["x"][-1], data["y"][-1], data["theta"][-1]) == pytest.approx((x, y, theta),
                                                                             abs=1e-8)
    assert b'id="path-0"' in figure.read_bytes()
    code, out, _ = run(capsys, "simulate", "car4", "--trajectory", "circle", "--csv",
                       str(csv), "--plot", str(figure), "--model", "contact")
    assert code == 0 and "car4, circle, euler, dt = 0.01 s: position RMSE 4.441e-03 m" in out
    assert "simulated with the contact model" in out
    code, _, err = run(capsys, "simulate", "car4", "--trajectory", "lemniscate")
    assert code == 2 and err.count("\n") == 1
    assert "steering input steer would need a steering angle of 38.6 deg, its limit is " \
        "35.0 deg" in err


def test_simulate_skid4_turns_in_place_with_its_contact_model(capsys, tmp_path):
    csv, figure = tmp_path / "turn.csv", tmp_path / "turn.png"
    code, out, _ = run(capsys, "simulate", "skid4", "--primitive", "rotate_ccw", "--csv",
                       str(csv), "--plot", str(figure))
    assert code == 0 and out.splitlines() == [
        "final pose: x = 0.000000 m, y = 0.000000 m, theta = 5.000000 rad", str(csv),
        str(figure)]
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, err = run(capsys, "simulate", "skid4", "--primitive", "rotate_ccw", "--model",
                       "paper")
    assert code == 2 and "(available: forward, backward)" in err


@pytest.mark.parametrize(("argv", "message"), [
    (["--csv", ""], "--csv '': an empty path (name a file)"),
    (["--plot", ""], "--plot '': an empty path (name a file)"),
    (["--csv", "adir"], "--csv adir: is a folder, not a file"),
    (["--plot", "adir"], "--plot adir: is a folder, not a file"),
    (["--csv", "out/"], "--csv out/: names a folder, not a file"),
    (["--csv", "afile/run.csv"], "--csv afile/run.csv: {tmp}/afile is a file, not a folder"),
    (["--plot", "ro/run.png"], "--plot ro/run.png: {tmp}/ro is not writable"),
    (["--csv", "ro/new/run.csv"], "--csv ro/new/run.csv: {tmp}/ro is not writable"),
    (["--csv", "run.png", "--plot", "./run.png"],
     "--csv and --plot name the same file './run.png'"),
])
def test_a_bad_destination_is_refused_before_any_simulation(capsys, places, no_work, argv,
                                                            message):
    """An empty --csv used to write nothing and exit 0."""
    assert_refused(capsys, places, ["simulate", "diffdrive", "--primitive", "forward", *argv],
                   message)


def test_the_command_line_choices_are_the_simulations_own():
    """symkin.simulate names them without importing NumPy; they are symkin.sim's."""
    from symkin import simulate
    from symkin.sim import integrators, study, trajectories

    assert simulate.INTEGRATORS == integrators.INTEGRATORS
    assert simulate.TRAJECTORY_NAMES == tuple(trajectories.TRAJECTORIES)
    assert simulate.FORWARD_MODELS == study.MODELS
    assert simulate.IK_RULES == study.IK_RULES
