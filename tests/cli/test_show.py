"""``symkin show``: the derived model in the terminal."""

from pathlib import Path

from tests.cli.conftest import run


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
    robot = Path(__file__).parents[1] / "corpus" / "good" / "omni5_polar.toml"
    code, out, _ = run(capsys, "show", str(robot))
    assert code == 0 and "J# through named terms:" in out
    assert "_det = _c00*_g00 + _c01*_g01 + _c02*_g02" in out
    assert max(len(line) for line in out.splitlines()) < 2000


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
