"""The command line: outputs, exit codes and one-line errors."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symkin.cli import main
from symkin.verify import check as check_module


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list_shows_presets_with_type_and_wheel_count(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0
    lines = {line.split()[0]: line.split() for line in out.splitlines()[1:]}
    assert set(lines) == {"ackermann", "car4", "diffdrive", "mecanum", "omni3", "omni4",
                          "skid4", "skid6", "swerve4", "tricycle"}
    assert lines["mecanum"][1:5] == ["(3,0)", "holonomic", "4", "4"]
    assert lines["ackermann"][1:5] == ["(1,1)", "non-holonomic", "3", "2"]
    assert lines["swerve4"][1] == "(1,2)"


def test_show_prints_the_model(capsys):
    code, out, _ = run(capsys, "show", "diffdrive")
    assert code == 0
    assert "type (2,0)" in out and "J# =" in out and "v_left [m/s]" in out
    code, out, _ = run(capsys, "show", "mecanum", "--misaligned")
    assert code == 0 and "_g00 = _j00**2 + _j10**2" in out and "sin(delta_front_left)" in out


def test_show_states_the_effective_track_and_the_coupled_wheels(capsys):
    code, out, _ = run(capsys, "show", "skid4")
    assert code == 0
    chi = 1 + 0.512**2 / 0.555**2  # the preset's wheelbase and track, lateral_weight 1
    assert (f"chi = L**2*lateral_weight/T**2 + 1 = {chi:.4g} at the nominal values" in out
            and "wheel_separation_multiplier" in out and "A^T A + w B^T B" in out)
    code, out, _ = run(capsys, "show", "car4")
    assert code == 0
    assert ("steering input steer: the angle of a virtual wheel at (W, 0); coupled wheels: "
            "front_left = atan2(W*sin(steer), -T*sin(steer)/2 + W*cos(steer))") in out
    assert "inputs u: v_rear_left [m/s], v_rear_right [m/s], steer [rad]" in out


def test_show_draws_a_large_nominal_form_through_its_named_terms(capsys):
    """Five uneven omniwheels: J# expanded has entries of thousands of nodes (drawing them
    took 12 s and gave a page of art); shown through the terms of the Gram inverse."""
    robot = Path(__file__).parent / "corpus" / "good" / "omni5_polar.toml"
    code, out, _ = run(capsys, "show", str(robot))
    assert code == 0 and "J# through named terms:" in out
    assert "_det = _c00*_g00 + _c01*_g01 + _c02*_g02" in out
    assert max(len(line) for line in out.splitlines()) < 2000


def test_derive_writes_every_target_into_robot_folder(capsys, tmp_path):
    code, out, err = run(capsys, "derive", "omni3", "--emit", "all", "--out", str(tmp_path))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "omni3").iterdir()) == [
        "omni3.h", "omni3.md", "omni3.tex", "omni3.xml", "omni3_casadi.py", "omni3_numpy.py"]
    assert "deriving omni3" in err and "rendering latex" in err
    assert str(tmp_path / "omni3" / "omni3_numpy.py") in out
    # no temporary files are left behind
    assert not list((tmp_path / "omni3").glob(".*"))


def test_derive_angular_speeds(capsys, tmp_path):
    code, _, _ = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(tmp_path),
                     "--wheel-speed", "angular", "-q")
    assert code == 0
    text = (tmp_path / "diffdrive" / "diffdrive_numpy.py").read_text()
    assert "phidot_left [rad/s]" in text


def test_user_description_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "mybot.toml"
    path.write_text(preset_path("tricycle").read_text().replace('name = "tricycle"',
                                                                 'name = "mybot"'))
    code, out, _ = run(capsys, "derive", str(path), "--emit", "numpy", "--out",
                       str(tmp_path / "out"), "-q")
    assert code == 0 and (tmp_path / "out" / "mybot" / "mybot_numpy.py").exists()
    code, out, _ = run(capsys, "check", str(path), "--samples", "4", "-q")
    assert code == 0 and "all" in out.splitlines()[-1]


@pytest.mark.parametrize(("argv", "message"), [
    (["derive", "hovercraft"], "unknown robot 'hovercraft'"),
    (["derive", "mecanum", "--emit", "numpy,fortran"], "unknown target 'fortran'"),
    (["show", "nothere.toml"], "nothere.toml: cannot read"),
    (["check", "mecanum", "--samples", "0"], "--samples must be at least 1"),
])
def test_user_mistakes_give_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and message in err and err.startswith("symkin: error:")


def test_bad_description_from_the_console_has_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[robot]\nname = "bad"\n[[wheels]]\nname = "w"\ntype = "hover"\n')
    result = subprocess.run([sys.executable, "-m", "symkin", "derive", str(path)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip() == (
        f"symkin: error: {path}: wheels[0] (w).type: unknown wheel type 'hover' "
        "(allowed: fixed, steered, castor, swedish)"
    )


def test_help_everywhere(capsys):
    for argv in (["--help"], ["derive", "--help"], ["check", "--help"], ["show", "--help"],
                 ["list", "--help"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 0
        assert "usage: symkin" in capsys.readouterr().out


def test_check_passes_and_prints_a_table(capsys):
    code, out, _ = run(capsys, "check", "ackermann", "--samples", "5", "--seed", "7", "-q")
    assert code == 0
    assert "fk_global" in out and "FK(IK(xi)) = xi" in out and "FAIL" not in out


def test_check_fails_naming_function_and_target_when_a_target_is_broken(capsys, monkeypatch):
    original = check_module.numpy_target

    def broken(model, generated):
        module = original(model, generated)
        good = module.fk_global
        module.fk_global = lambda pose, u, params=None: good(pose, u, params) * (1 + 1e-9)
        return module

    monkeypatch.setattr(check_module, "numpy_target", broken)
    code, out, _ = run(capsys, "check", "mecanum", "--samples", "3", "-q")
    assert code == 1
    assert "fk_global (numpy)" in out.splitlines()[-1]
    fk_line = next(line for line in out.splitlines() if line.split()[0] == "fk_global")
    assert "FAIL" in fk_line


def test_environment_errors_are_one_line_too(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(blocker),
                       "-q")
    assert code == 2 and err.count("\n") == 1 and str(blocker) in err
    (tmp_path / "gen" / "diffdrive").mkdir(parents=True)
    code, _, err = run(capsys, "check", "diffdrive", "--generated", str(tmp_path / "gen"), "-q")
    assert code == 2 and "diffdrive_numpy.py: not generated" in err


def test_steered_wheel_on_the_fixed_axle_is_refused_cleanly(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "odd.toml"
    path.write_text(preset_path("tricycle").read_text().replace('\nx = "W"', "\nx = 0"))
    code, _, err = run(capsys, "derive", str(path), "-q")
    assert code == 2 and "no regular parametrisation" in err


def test_generated_code_names_the_description_file_not_the_typed_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "sub" / "mybot.toml"
    path.parent.mkdir()
    path.write_text(preset_path("diffdrive").read_text().replace('name = "diffdrive"',
                                                                 'name = "mybot"'))
    run(capsys, "derive", str(path), "--emit", "numpy,c", "--out", str(tmp_path / "o"), "-q")
    text = (tmp_path / "o" / "mybot" / "mybot_numpy.py").read_text()
    assert "Generated from mybot.toml" in text and str(tmp_path) not in text


@pytest.mark.parametrize(("target", "runner"), [("casadi", "CasadiRunner"), ("c", "CRunner")])
def test_check_names_a_broken_casadi_or_c_target(capsys, monkeypatch, target, runner):
    from symkin.verify import runners

    cls = getattr(runners, runner)
    original = cls.call

    def broken(self, spec, args, params, prepared=False):
        status, value = original(self, spec, args, params, prepared=prepared)
        return status, value * (1 + 1e-8) if spec.name == "dfdu" else value

    monkeypatch.setattr(cls, "call", broken)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "3", "-q")
    assert code == 1 and f"dfdu ({target})" in out.splitlines()[-1]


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
    (["simulate", "diffdrive", "--trajectory", "circle", "--hold-heading"],
     "needs a holonomic robot"),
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
])
def test_simulate_refuses_bad_numbers(capsys, argv, message):
    code, _, err = run(capsys, "simulate", "diffdrive", "--primitive", "forward", *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_check_fails_a_nan_and_does_not_pass_it(capsys, monkeypatch):
    from symkin.verify import runners

    original = runners.NumpyRunner.call

    def nan_fk(self, spec, args, params, prepared=False):
        status, value = original(self, spec, args, params, prepared=prepared)
        return status, value * np.nan if spec.name == "fk_global" else value

    monkeypatch.setattr(runners.NumpyRunner, "call", nan_fk)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "2", "--targets", "numpy",
                       "-q")
    assert code == 1 and "fk_global (numpy)" in out.splitlines()[-1]


def test_version(capsys):
    import symkin

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"symkin {symkin.__version__}"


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


def test_paper_model_option_reaches_the_monte_carlo_and_is_stated(capsys, monkeypatch,
                                                                  tmp_path):
    from symkin.sim import paper

    seen = []

    def fake(out, settings, progress):
        seen.append(settings)
        return out / "report.md"

    monkeypatch.setattr(paper, "write_paper", fake)
    code, out, err = run(capsys, "paper", "--out", str(tmp_path), "--model", "contact")
    assert code == 0 and out == f"{tmp_path / 'report.md'}\n"
    assert seen[-1].model == "contact" and seen[-1].monte_carlo_model() == "contact model"
    assert "Table 6 under the paper and the contact model, the Monte Carlo analysis under " \
        "the contact model" in err
    code, _, err = run(capsys, "paper", "--out", str(tmp_path))
    assert code == 0 and seen[-1].model is None and "analysis under the paper model" in err
    code, _, err = run(capsys, "paper", "--out", str(tmp_path), "-q")
    assert code == 0 and err == ""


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


def test_show_lists_the_calibrated_values(capsys, tmp_path):
    from tests.conftest import calibrated_diffdrive

    code, out, _ = run(capsys, "show", str(calibrated_diffdrive(tmp_path)))
    assert code == 0
    for line in ("L = 0.405 m (calibrated from run1.csv; nominal 0.4)",
                 "radius_left = 0.1008 m (calibrated from run1.csv; nominal 0.1)",
                 "radius_right = 0.0995 m (calibrated from run1.csv; nominal 0.1)",
                 "delta_left = 0.01 rad (calibrated from run1.csv; nominal 0)"):
        assert line in out.splitlines(), out
    code, out, _ = run(capsys, "show", "diffdrive")
    assert code == 0 and "calibrated from" not in out


def test_check_passes_on_a_calibrated_description(capsys, tmp_path):
    from tests.conftest import calibrated_diffdrive

    code, out, err = run(capsys, "check", str(calibrated_diffdrive(tmp_path)), "--samples", "4")
    assert code == 0, err
    assert "checks pass" in out


def test_check_refuses_generated_files_with_the_nominal_defaults(capsys, tmp_path):
    """The files of the uncalibrated description are stale once [calibration] is added."""
    from tests.conftest import calibrated_diffdrive

    path = calibrated_diffdrive(tmp_path, "")
    assert run(capsys, "derive", str(path), "--emit", "numpy", "--out",
               str(tmp_path / "gen"))[0] == 0
    generated = tmp_path / "gen" / "diffdrive" / "diffdrive_numpy.py"
    stale = generated.read_text()
    calibrated_diffdrive(tmp_path)
    assert run(capsys, "derive", str(path), "--emit", "numpy", "--out",
               str(tmp_path / "gen"))[0] == 0
    fresh = generated.read_text()
    # the stale module with the calibrated file's digest: only its defaults differ
    digest = fresh.split("(sha256 ")[1][:16]
    old = stale.split("(sha256 ")[1][:16]
    generated.write_text(stale.replace(old, digest))
    code, _, err = run(capsys, "check", str(path), "--targets", "numpy", "--generated",
                       str(tmp_path / "gen"), "--samples", "2")
    assert code == 2 and "the numpy target's default for L is 0.4" in err, err


@pytest.mark.parametrize("table, fragment", [
    ("radius_middle = 0.1", "calibration.radius_middle: not a declared parameter, and no wheel"),
    ("radius_left = -0.1", "calibration.radius_left: must be positive"),
])
def test_bad_calibration_keys_exit_2_with_one_line(capsys, tmp_path, table, fragment):
    from tests.conftest import calibrated_diffdrive

    path = calibrated_diffdrive(tmp_path, f"\n[calibration]\n{table}\n")
    for command in ("derive", "show", "check"):
        code, _, err = run(capsys, command, str(path))
        lines = [line for line in err.splitlines() if not line.startswith(("deriving", "  "))]
        assert code == 2 and len(lines) == 1 and fragment in lines[0], err
