"""``symkin calibrate``: a CSV log and a bag through the command to the report, the
calibrated description and the figure; the plan; bad logs and bad options refused in one
line with exit 2 and nothing written."""

from __future__ import annotations

import math
import re
import tomllib

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin

from symkin import derive, load_robot
from symkin.calibration import Options, calibrate, read_log
from symkin.calibration.synthetic import synthetic_log
from symkin.cli import main
from tests.calibration.test_logs import BAD_CSV, BAD_LOGS, joint_state, odometry, write_bag

TRUTH = {"radius_left": 0.1008, "radius_right": 0.0995, "L": 0.405}


@pytest.fixture(scope="module")
def diffdrive_log(tmp_path_factory):
    """60 s of the diffdrive at 50 Hz as a CSV with wheel angles (and an extra column)."""
    model = derive(load_robot("diffdrive"))
    log = synthetic_log(model, TRUTH, 60.0, rate=50, seed=11, time_offset=0.04)
    path = tmp_path_factory.mktemp("logs") / "run1.csv"
    rows = ["t,phi_left,phi_right,x,y,theta,battery"]
    for k in range(log.wheels.time.size):
        rows.append(",".join(f"{v:.12g}" for v in (log.wheels.time[k], *log.wheels.values[k],
                                                    *log.pose.pose[k], 12.0)))
    path.write_text("\n".join(rows) + "\n")
    return path, log


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_a_csv_log_calibrates_to_a_description_and_a_figure(tmp_path, capsys, diffdrive_log):
    path, log = diffdrive_log
    out, fig = tmp_path / "calibrated.toml", tmp_path / "residuals.png"
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(path), "--out", str(out),
                                      "--plot", str(fig), "-q"])
    assert code == 0, err
    expected = calibrate(derive(load_robot("diffdrive")), read_log(str(path), derive(
        load_robot("diffdrive"))), Options())
    assert "calibration of diffdrive from " + str(path) in stdout
    assert "held at their nominal values (not identifiable):" in stdout
    assert "delta_left: its effect on the odometry is the same as changing radius_left" in stdout
    for name in ("radius_left", "radius_right", "L", "time_offset"):
        assert name in stdout
    table = tomllib.loads(out.read_text())["calibration"]
    assert table["source"] == str(path)
    for name in ("radius_left", "radius_right", "L"):
        assert table[name] == expected.estimate[name]
        assert abs(table[name] - TRUTH[name]) < 3 * expected.stderr[name]
    assert "time_offset" not in table
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the description loads, and it is the preset's with the table appended
    robot = load_robot(str(out))
    assert robot.calibration["L"] == pytest.approx(expected.estimate["L"], rel=1e-15)
    # twice: the same bytes
    first = (out.read_bytes(), fig.read_bytes())
    assert _run(capsys, ["calibrate", "diffdrive", str(path), "--out", str(out), "--plot",
                         str(fig), "-q"])[0] == 0
    assert (out.read_bytes(), fig.read_bytes()) == first


def test_the_contact_model_states_its_rule_in_the_calibrated_description(tmp_path, capsys,
                                                                        diffdrive_log):
    path, _ = diffdrive_log
    out = tmp_path / "contact.toml"
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(path), "--model",
                                      "contact", "--out", str(out), "-q"])
    assert code == 0, err
    text = out.read_text()
    assert 'forward = "contact"  # the model calibrated (symkin calibrate)' in text
    data = tomllib.loads(text)
    assert data["robot"]["forward"] == "contact"
    assert {"delta_left", "delta_right"} <= set(data["calibration"])
    assert load_robot(str(out)).forward.value == "contact"


def test_a_bag_log_calibrates(tmp_path, capsys, diffdrive_log):
    """The same run as a rosbag2 (JointState positions, Odometry poses)."""
    _, log = diffdrive_log
    t0 = 1_700_000_000 * 10**9
    stamps = [t0 + int(round(t * 1e9)) for t in log.wheels.time]
    joints = [(s, joint_state(s, ["left", "right"], position=list(v)))
              for s, v in zip(stamps, log.wheels.values)]
    poses = [(s, odometry(s, *map(float, p))) for s, p in zip(stamps, log.pose.pose)]
    bag = write_bag(tmp_path / "run1_bag", StoragePlugin.MCAP,
                    {"/joint_states": joints, "/mocap/odom": poses})
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(bag), "--pose-topic",
                                      "/mocap/odom", "-q"])
    assert code == 0, err
    line = next(x for x in stdout.splitlines() if x.strip().startswith("L "))
    assert abs(float(line.split()[3]) - TRUTH["L"]) < 1e-3
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(bag), "-q"])
    assert code == 2 and "/ground_truth" in err and len(err.splitlines()) == 1


def test_the_plan_prints_what_no_run_identifies_and_its_csv_is_a_perfect_log(tmp_path, capsys):
    """The plan's CSV (reference poses and the nominal model's inputs) is itself a log of the
    nominal robot: calibrating it returns the nominal values (to 1e-5: the CSV has 10
    digits and speeds are integrated by the trapezoidal rule)."""
    csv = tmp_path / "plan.csv"
    code, stdout, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--side", "2",
                                      "--csv", str(csv), "-q"])
    assert code == 0, err
    assert stdout.startswith("no run identifies delta_left: ")
    assert "UMBmark (Borenstein & Feng 1996)" in stdout
    assert "parameters: radius_left, radius_right, L" in stdout
    assert csv.read_text().splitlines()[0] == "t,x,y,theta,v_left,v_right"
    model = derive(load_robot("diffdrive"))
    cal = calibrate(model, read_log(str(csv), model), Options(time_offset=0.0))
    assert [u.name for u in cal.unknowns] == ["radius_left", "radius_right", "L", "body_x",
                                              "body_y", "body_yaw"]
    for u in cal.unknowns:  # the tracked body is the base itself: nominal 0
        assert cal.estimate[u.name] == pytest.approx(u.nominal, rel=1e-5, abs=1e-6), u.name
    # its squares (wheel speeds, no rests' noise): UMBmark finds the nominal robot too
    check = cal.umbmark
    assert (check.clockwise, check.counter_clockwise) == (5, 5)
    assert [s.side for s in check.squares] == pytest.approx([2.0] * 10, rel=1e-6)
    nominal = {u.name: u.nominal for u in cal.unknowns}
    assert check.values.keys() == {"radius_left", "radius_right", "L"}
    for name, value in check.values.items():
        assert value == pytest.approx(nominal[name], rel=1e-5), name
    assert check.e_max["nominal"] < 1e-4


@pytest.mark.parametrize("name", sorted(BAD_CSV))
def test_bad_logs_are_refused_by_the_command(tmp_path, capsys, name):
    out = tmp_path / "out.toml"
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(BAD_LOGS / name), "--out",
                                      str(out), "-q"])
    assert code == 2
    assert err.startswith(f"symkin: error: {BAD_LOGS / name}: ") and len(err.splitlines()) == 1
    assert BAD_CSV[name] in err
    assert not out.exists() and stdout == ""


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--window", "0"], "--window must be a positive number of seconds"),
    (["--max-offset", "-1"], "--max-offset must be a non-negative number"),
    (["--time-offset", "soon"], "--time-offset 'soon': expected 'auto' or a number"),
    (["--time-offset", "nan"], "not a finite number"),
    (["--params", ","], "--params: name at least one parameter"),
    (["--params", "track"], "--params: 'track' is not a parameter"),
    (["--csv", "x.csv"], "--csv applies to --plan only"),
    (["--out", "x.yaml"], "a description is a .toml file"),
    (["--plot", "x.bmp"], "unsupported figure format"),
    (["--counts-per-rev", "0"], "--counts-per-rev must be a positive number"),
])
def test_bad_options_are_refused(tmp_path, capsys, diffdrive_log, argv, fragment):
    path, _ = diffdrive_log
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(path), *argv, "-q"])
    assert code == 2 and fragment in err and len(err.splitlines()) == 1, err
    assert stdout == ""


def test_a_log_without_motion_is_refused(tmp_path, capsys):
    path = tmp_path / "still.csv"
    rows = ["t,v_left,v_right,x,y,theta"] + [f"{k * 0.02:.2f},0,0,0,0,0" for k in range(500)]
    path.write_text("\n".join(rows) + "\n")
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(path), "--time-offset", "0",
                                 "-q"])
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"symkin: error: {path}: the log identifies none of the parameters")
    assert "does not move" in err


def test_encoder_ticks_with_counts_per_revolution(tmp_path, capsys, diffdrive_log):
    """The same run as 4096-count encoder ticks (rounded to whole counts): the estimates
    agree with the angle log's within a few standard errors."""
    path, log = diffdrive_log
    ticks = tmp_path / "ticks.csv"
    rows = ["t,ticks_left,ticks_right,x,y,theta"]
    for k in range(log.wheels.time.size):
        counts = [round(v * 4096 / (2 * math.pi)) for v in log.wheels.values[k]]
        rows.append(",".join([f"{log.wheels.time[k]:.12g}", *map(str, counts),
                              *(f"{v:.12g}" for v in log.pose.pose[k])]))
    ticks.write_text("\n".join(rows) + "\n")
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(ticks), "--counts-per-rev",
                                      "4096", "-q"])
    assert code == 0, err
    model = derive(load_robot("diffdrive"))
    angles = calibrate(model, read_log(str(path), model))
    line = next(x for x in stdout.splitlines() if x.strip().startswith("L "))
    assert abs(float(line.split()[3]) - angles.estimate["L"]) < 3 * angles.stderr["L"]
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(ticks), "-q"])
    assert code == 2 and "give the counts per revolution" in err


def test_recalibrating_keeps_what_it_does_not_estimate_again(tmp_path, capsys, diffdrive_log):
    """A calibrated description calibrated again for L only: the radii stay (marked as kept),
    the new L replaces the old, the tool's comment block appears once, and the report starts
    from the earlier values ("before")."""
    path, _ = diffdrive_log
    first, second = tmp_path / "cal1.toml", tmp_path / "cal2.toml"
    assert _run(capsys, ["calibrate", "diffdrive", str(path), "--out", str(first), "-q"])[0] == 0
    code, stdout, err = _run(capsys, ["calibrate", str(first), str(path), "--params", "L",
                                      "--time-offset", "0.04", "--out", str(second), "-q"])
    assert code == 0, err
    assert "  parameter  before" in stdout
    old = tomllib.loads(first.read_text())["calibration"]
    new = tomllib.loads(second.read_text())["calibration"]
    assert new["radius_left"] == old["radius_left"]
    assert new["radius_right"] == old["radius_right"]
    assert set(new) == {"source", "radius_left", "radius_right", "L"}
    text = second.read_text()
    assert text.count("# Calibrated by symkin calibrate from") == 1
    assert "radius_left = " in text and "# kept from the earlier calibration" in text


def test_plan_options(tmp_path, capsys):
    """--plan honours --model (the contact model identifies the misalignments) and refuses the
    calibration's outputs; --max-offset 0 means no time offset."""
    code, stdout, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--model", "contact",
                                      "-q"])
    assert code == 0, err
    assert "parameters: radius_left, radius_right, L, delta_left, delta_right\n" in stdout
    assert "no run identifies" not in stdout and stdout.endswith("\n")
    code, _, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--out", "x.toml", "-q"])
    assert code == 2 and "--out applies to a calibration, not to --plan" in err
    code, _, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--side", "0", "-q"])
    assert code == 2 and "--side must be a positive number of metres, got 0" in err


def test_max_offset_zero_estimates_no_time_offset(capsys, diffdrive_log):
    path, _ = diffdrive_log
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(path), "--max-offset", "0",
                                      "-q"])
    assert code == 0, err
    assert "time_offset" not in stdout


def _ticks_csv(path, log, counts_per_rev: int, bits: int | None) -> None:
    """The run as encoder counts; with ``bits``, read off a counter that wraps at 2^bits
    (unsigned, as a microcontroller's timer counts)."""
    rows = ["t,ticks_left,ticks_right,x,y,theta"]
    for k in range(log.wheels.time.size):
        counts = [round(v * counts_per_rev / (2 * math.pi)) for v in log.wheels.values[k]]
        if bits is not None:
            counts = [c % 2**bits for c in counts]
        rows.append(",".join([f"{log.wheels.time[k]:.12g}", *map(str, counts),
                              *(f"{v:.12g}" for v in log.pose.pose[k])]))
    path.write_text("\n".join(rows) + "\n")


def test_a_wrapping_counter_is_named_and_unwrapped_with_its_width(tmp_path, capsys,
                                                                  diffdrive_log):
    path, log = diffdrive_log
    travel = float(np.max(np.abs(log.wheels.values - log.wheels.values[0]))) * 1024 / (
        2 * math.pi)
    assert travel > 2**14  # the 14-bit counter wraps during the run
    wrapped = tmp_path / "wrapped.csv"
    _ticks_csv(wrapped, log, 1024, 14)
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(wrapped), "--counts-per-rev",
                                 "1024", "-q"])
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "ticks_" in err and "jumps by" in err and "about 2^14: a 14-bit counter " \
        "wrapping; give --counter-bits 14" in err
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(wrapped), "--counts-per-rev",
                                      "1024", "--counter-bits", "14", "-q"])
    assert code == 0, err
    unwrapped = tmp_path / "unwrapped.csv"
    _ticks_csv(unwrapped, log, 1024, None)
    code, reference, err = _run(capsys, ["calibrate", "diffdrive", str(unwrapped),
                                         "--counts-per-rev", "1024", "-q"])
    assert code == 0 and stdout == reference.replace(str(unwrapped), str(wrapped))


@pytest.mark.parametrize("argv, fragment", [
    (["--counter-bits", "16"], "--counter-bits applies to encoder counts (ticks_<wheel> "
     "columns)"),
    (["--counter-bits", "99"], "--counter-bits 99: expected a width of 2 to 64 bits")])
def test_counter_width_options_are_checked(capsys, diffdrive_log, argv, fragment):
    path, _ = diffdrive_log
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(path), *argv, "-q"])
    assert code == 2 and fragment in err and len(err.splitlines()) == 1, err


def test_an_absurd_wheel_angle_is_refused(tmp_path, capsys, diffdrive_log):
    path, _ = diffdrive_log
    lines = path.read_text().splitlines()
    cells = lines[40].split(",")
    cells[1] = "1e300"
    lines[40] = ",".join(cells)
    bad = tmp_path / "absurd.csv"
    bad.write_text("\n".join(lines) + "\n")
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(bad), "-q"])
    assert code == 2 and len(err.splitlines()) == 1
    assert "wheel sample 40: phi_left is 1e+300 rad" in err and "not a wheel angle" in err


def test_a_bag_of_wrapping_counts_is_unwrapped_with_its_width(tmp_path, capsys, diffdrive_log):
    """JointState positions as a 14-bit counter's readings (1024 counts a revolution)."""
    _, log = diffdrive_log
    t0 = 1_700_000_000 * 10**9
    stamps = [t0 + int(round(t * 1e9)) for t in log.wheels.time]
    counts = [[float(round(v * 1024 / (2 * math.pi)) % 2**14) for v in row]
              for row in log.wheels.values]
    joints = [(s, joint_state(s, ["left", "right"], position=c)) for s, c in zip(stamps, counts)]
    poses = [(s, odometry(s, *map(float, p))) for s, p in zip(stamps, log.pose.pose)]
    bag = write_bag(tmp_path / "counts_bag", StoragePlugin.MCAP,
                    {"/joint_states": joints, "/ground_truth": poses})
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(bag), "--counts-per-rev", "1024",
                                 "-q"])
    assert code == 2 and "a 14-bit counter wrapping; give --counter-bits 14" in err
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(bag), "--counts-per-rev",
                                      "1024", "--counter-bits", "14", "-q"])
    assert code == 0, err
    line = next(x for x in stdout.splitlines() if x.strip().startswith("L "))
    assert abs(float(line.split()[3]) - TRUTH["L"]) < 2e-3
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(bag), "--counter-bits", "14",
                                 "-q"])
    assert code == 2 and "--counter-bits applies to encoder counts (give --counts-per-rev" in err


def test_a_wrong_counts_per_revolution_is_named_as_the_likely_cause(tmp_path, capsys,
                                                                    diffdrive_log):
    """A 4096-count log read with --counts-per-rev 1024: the radii come out a quarter of
    nominal, and the warning says which counts per revolution the log has."""
    _, log = diffdrive_log
    ticks = tmp_path / "ticks4096.csv"
    _ticks_csv(ticks, log, 4096, None)
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(ticks), "--counts-per-rev",
                                      "1024", "-q"])
    assert code == 0
    (warning,) = [line for line in err.splitlines() if "radii came out" in line]
    assert "0.25 x nominal" in warning and "a log of 4096 counts per revolution read with " \
        "--counts-per-rev 1024" in warning
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(ticks), "--counts-per-rev",
                                 "4096", "-q"])
    assert code == 0 and "radii came out" not in err


def _csv_of(path, log) -> None:
    rows = ["t,phi_left,phi_right,x,y,theta"]
    rows += [",".join(f"{v:.12g}" for v in (log.wheels.time[k], *log.wheels.values[k],
                                             *log.pose.pose[k]))
             for k in range(log.wheels.time.size)]
    path.write_text("\n".join(rows) + "\n")


@pytest.mark.parametrize("duration, rate, noise, fit, fragment", [
    (16.0, 50, (0.002, 0.002), "windows",
     "the standard errors come from 7 windows of 2 s (at least 20"),
    (8.0, 50, (0.002, 0.002), "run",
     "the standard errors come from 17 keyframes of the whole-run fit (at least 20"),
    (60.0, 50, (0.0, 0.0), "run", "below any sensor's noise (a noise-free or simulated log?)"),
    (80.0, 1.25, (0.002, 0.002), "windows",
     "the wheel samples are 0.8 s apart under windows of 2 s")])
def test_standard_errors_that_mean_little_are_said_to(tmp_path, capsys, duration, rate, noise,
                                                      fit, fragment):
    model = derive(load_robot("diffdrive"))
    log = synthetic_log(model, TRUTH, duration, rate=rate, seed=5, pose_noise=noise)
    path = tmp_path / "run.csv"
    _csv_of(path, log)
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(path), "--time-offset", "0",
                                 "--fit", fit, "-q"])
    assert code == 0, err
    assert any(fragment in line for line in err.splitlines()), err
    # the ordinary log of the other tests carries none of these warnings
    good = tmp_path / "good.csv"
    _csv_of(good, synthetic_log(model, TRUTH, 60.0, rate=50, seed=5))
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(good), "--time-offset", "0",
                                 "-q"])
    assert code == 0 and "warning" not in err, err


def test_wheel_positions_normalised_to_pi_are_refused(tmp_path, capsys, diffdrive_log):
    """A driver that publishes wheel positions wrapped to [-pi, pi): one revolution's jump."""
    _, log = diffdrive_log
    wrapped = log.wheels.values.copy()
    wrapped[:, 0] = np.remainder(wrapped[:, 0] + math.pi, 2 * math.pi) - math.pi
    path = tmp_path / "normalised.csv"
    rows = ["t,phi_left,phi_right,x,y,theta"]
    rows += [",".join(f"{v:.12g}" for v in (log.wheels.time[k], *wrapped[k], *log.pose.pose[k]))
             for k in range(log.wheels.time.size)]
    path.write_text("\n".join(rows) + "\n")
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(path), "-q"])
    assert code == 2 and len(err.splitlines()) == 1
    assert "phi_left jumps by" in err and "positions that wrap at +-pi" in err


def test_the_plan_keeps_to_the_robots_top_speed(tmp_path, capsys):
    """--speed 0.22 (a TurtleBot3 Burger): no wheel of the plan rolls faster, straight or
    turning; the run takes longer than at the default 0.5 m/s."""
    fast, slow = tmp_path / "fast.csv", tmp_path / "slow.csv"
    code, out_fast, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--csv", str(fast),
                                        "-q"])
    assert code == 0, err
    code, out_slow, err = _run(capsys, ["calibrate", "--plan", "diffdrive", "--speed", "0.22",
                                        "--csv", str(slow), "-q"])
    assert code == 0, err
    table = np.loadtxt(slow, delimiter=",", skiprows=1)
    assert np.max(np.abs(table[:, 4:6])) <= 0.22 + 1e-9
    assert np.max(np.abs(np.loadtxt(fast, delimiter=",", skiprows=1)[:, 4:6])) > 0.4
    seconds = [float(re.search(r"; ([0-9.]+) s in all", o).group(1))
               for o in (out_fast, out_slow)]
    assert seconds[1] > 1.5 * seconds[0]
    code, _, err = _run(capsys, ["calibrate", "diffdrive", "log.csv", "--speed", "0.2", "-q"])
    assert code == 2 and "--speed applies to --plan only" in err


def test_wheel_speeds_held_between_updates_are_said_to_be(tmp_path, capsys):
    """A log whose v_ columns hold each value for four samples (a 12.5 Hz controller logged
    at 50 Hz): a warning naming the holding; the same log sampled fresh has none."""
    model = derive(load_robot("diffdrive"))
    log = synthetic_log(model, TRUTH, 60.0, rate=50, seed=5)
    t = log.wheels.time
    speeds = np.diff(log.wheels.values, axis=0) / np.diff(t)[:, None] * 0.1  # m/s, r = 0.1
    speeds = np.vstack([speeds[:1], speeds])
    held = speeds[(np.arange(t.size) // 4) * 4]

    def write(path, v):
        rows = ["t,v_left,v_right,x,y,theta"]
        rows += [",".join(f"{x:.12g}" for x in (t[k], *v[k], *log.pose.pose[k]))
                 for k in range(t.size)]
        path.write_text("\n".join(rows) + "\n")

    write(tmp_path / "held.csv", held)
    write(tmp_path / "fresh.csv", speeds)
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(tmp_path / "held.csv"),
                                 "--time-offset", "0", "-q"])
    assert code == 0, err
    assert "the wheel speeds repeat the previous sample in 75% of the samples" in err
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(tmp_path / "fresh.csv"),
                                 "--time-offset", "0", "-q"])
    assert code == 0 and "repeat the previous sample" not in err, err


def test_swapped_wheel_columns_are_named_as_the_likely_cause(tmp_path, capsys, diffdrive_log):
    """The left and right wheel columns swapped: the robot seems to turn the other way, the
    windowed fit lands kilometres from nominal and the whole run cannot start there; one line
    (exit 2) names the estimates and the wheel order; --fit windows warns the same."""
    _, log = diffdrive_log
    swapped = tmp_path / "swapped.csv"
    rows = ["t,phi_left,phi_right,x,y,theta"]
    rows += [",".join(f"{v:.12g}" for v in (log.wheels.time[k], *log.wheels.values[k][::-1],
                                             *log.pose.pose[k]))
             for k in range(log.wheels.time.size)]
    swapped.write_text("\n".join(rows) + "\n")
    code, stdout, err = _run(capsys, ["calibrate", "diffdrive", str(swapped), "-q"])
    assert code == 2 and stdout == ""
    (line,) = err.strip().splitlines()
    assert line.startswith(f"symkin: error: {swapped}: the windowed fit ends far from any "
                           "tolerance (")
    assert "in the robot's wheel order" in line and "L " in line
    code, _, err = _run(capsys, ["calibrate", "diffdrive", str(swapped), "--fit", "windows",
                                 "-q"])
    assert code == 0
    (warning,) = [x for x in err.splitlines() if "far beyond any tolerance" in x]
    assert "in the robot's wheel order" in warning
