"""The study under either forward model (``--model paper|contact``) and with coupled
steering (car4) and skid-steer robots (skid4): runs against closed forms of the geometry."""

import functools
import math

import numpy as np
import pytest

from symkin import SymkinError, derive, load_robot, paper
from symkin.description.schema import ForwardRule
from symkin.sim import plots, study
from symkin.sim.primitives import primitives_for
from symkin.sim.trajectories import circle, lemniscate
from symkin.verify.check import numpy_target

T = 10.0  # s, a primitive's duration
DEG = math.pi / 180


@functools.cache
def variant(name: str, which: str | None = None, ik: str | None = None):
    """(model, module) of the preset ``name`` under ``which`` with the inverse ``ik``
    (study.model_robot)."""
    model = derive(study.model_robot(load_robot(name), which, ik))
    return model, numpy_target(model, None)


def test_the_models_switch_the_forward_rule_only_where_needed():
    diffdrive, skid = load_robot("diffdrive"), load_robot("skid4")
    assert study.model_robot(diffdrive) is diffdrive
    assert study.model_robot(diffdrive, "paper") is diffdrive  # its own rule is the paper's
    contact = study.model_robot(diffdrive, "contact")
    assert contact.forward is ForwardRule.CONTACT
    assert [p.name for p in contact.parameters] == ["r", "L", "lateral_weight", "delta_left",
                                                    "delta_right"]
    assert study.model_robot(skid) is skid and skid.forward is ForwardRule.CONTACT
    ideal = study.model_robot(skid, "paper")
    assert ideal.forward is ForwardRule.LEAST_SQUARES
    assert "lateral_weight" not in [p.name for p in ideal.parameters]
    car = load_robot("car4")
    assert study.model_robot(car, "paper").forward is ForwardRule.MEAN  # its own rule
    with pytest.raises(ValueError, match="model must be one of"):
        study.model_robot(diffdrive, "gazebo")
    assert study.model_name(variant("diffdrive", "contact")[0]) == "contact"
    assert study.model_label(variant("diffdrive")[0]).startswith(
        "paper model (forward = least-squares: J# = Sigma (J Sigma)^-1")


def test_parallel_yaw_drifts_sideways_under_the_contact_model_only():
    """Both wheels turned by +2 deg, 0.5 m/s each for 10 s: the contact model rolls the robot
    along the wheels, 5 m at 2 deg (the MuJoCo run's 0.174 m to the left); the paper model
    keeps vy = 0 and each wheel drives the body at v / cos(delta) along x."""
    yaw = {"delta_left": 2 * DEG, "delta_right": 2 * DEG}
    ends = {}
    for which in study.MODELS:
        model, mod = variant("diffdrive", which)
        run = study.run_primitive(mod, study.primitive(model, mod, "forward"), 0.01, T,
                                  "euler", yaw)
        ends[which] = run.poses[-1]
    assert ends["contact"] == pytest.approx([5 * math.cos(2 * DEG), 5 * math.sin(2 * DEG), 0],
                                            abs=1e-12)
    assert ends["contact"][1] == pytest.approx(0.17449748, abs=1e-8)
    assert ends["paper"] == pytest.approx([5 / math.cos(2 * DEG), 0, 0], abs=1e-12)


def _contact_twist(u: np.ndarray, d_left: float, d_right: float, length: float = 0.4):
    """The misaligned differential drive's contact FK at w = 1, docs/guide/model.md."""
    v_left, v_right = u
    return np.array([(math.cos(d_left) * v_left + math.cos(d_right) * v_right) / 2,
                     (math.sin(d_left) * v_left + math.sin(d_right) * v_right) / 2,
                     (math.cos(d_right) * v_right - math.cos(d_left) * v_left) / length])


def _euler(twist: np.ndarray, steps: int = 1000, dt: float = 0.01) -> np.ndarray:
    """Poses (steps + 1, 3) of explicit Euler for a constant body twist, from the origin."""
    q = np.zeros(3)
    out = [q]
    for _ in range(steps):
        c, s = math.cos(q[2]), math.sin(q[2])
        q = q + dt * np.array([c * twist[0] - s * twist[1], s * twist[0] + c * twist[1],
                               twist[2]])
        out.append(q)
    return np.array(out)


@pytest.mark.parametrize("case", ["modelled", "neglected"])
def test_table6_cases_under_the_contact_model_match_its_closed_form(case):
    """Table 6's robot (delta_L = +5, delta_R = +2 deg) on the circle, commanded with the
    rolling IK (Table 6c; the contact inverse is tests/sim/test_crab.py's), the same in both
    models: modelled, v_i = cos(delta_i) (v -+ L omega / 2); neglected, v -+ L omega / 2.
    The circle's twist is constant (v = omega = 2 pi / 10), so the run is Euler's on the
    contact FK's constant twist: it leaves the circle and ends to its left, while the paper
    model with the misalignment modelled is the ideal-mounting run."""
    d_left, d_right = 5 * DEG, 2 * DEG
    true = {"delta_left": d_left, "delta_right": d_right}
    command = None if case == "modelled" else {}
    v = omega = 2 * math.pi / 10
    cos = (math.cos(d_left), math.cos(d_right)) if case == "modelled" else (1.0, 1.0)
    u = np.array([cos[0] * (v - 0.2 * omega), cos[1] * (v + 0.2 * omega)])
    expected = _euler(_contact_twist(u, d_left, d_right))
    runs = {which: study.run_trajectory(*variant("diffdrive", which, "rolling"), circle(), 0.01,
                                        "euler", true, command) for which in study.MODELS}
    assert np.allclose(runs["contact"].poses, expected, atol=1e-12)
    final_y = {"modelled": 0.0063462122, "neglected": 0.0025567765}[case]
    assert runs["contact"].poses[-1, 1] == pytest.approx(final_y, abs=1e-9)
    rmse = {"modelled": 1.0743152e-01, "neglected": 8.9247607e-02}[case]
    assert float(runs["contact"].metrics()["rmse"]) == pytest.approx(rmse, rel=1e-6)
    paper_rmse = {"modelled": 4.4406656e-03, "neglected": 2.8185648e-02}[case]
    assert float(runs["paper"].metrics()["rmse"]) == pytest.approx(paper_rmse, rel=1e-6)
    assert abs(runs["contact"].poses[-1, 1] - runs["paper"].poses[-1, 1]) > 1e-3


@pytest.mark.parametrize("robot", ["mecanum", "omni3"])
def test_both_models_agree_on_a_robot_whose_constraints_hold(robot):
    """Swedish wheels have no sliding row: the contact model is the ideal one, misaligned or
    not, and the Monte Carlo analysis gives the same numbers."""
    runs = {}
    for which in study.MODELS:
        model, mod = variant(robot, which)
        runs[which] = study.monte_carlo_errors(model, mod, 1 * DEG, 300, seed=4,
                                               trajectory=circle(), chunk=128)
    assert np.allclose(runs["paper"].final, runs["contact"].final, rtol=0, atol=1e-12)
    assert np.allclose(runs["paper"].rmse, runs["contact"].rmse, rtol=0, atol=1e-12)
    assert runs["paper"].rmse.mean() > 1e-3  # the misalignments do act


def test_the_monte_carlo_analysis_of_the_diffdrive_depends_on_the_model():
    errors = {which: study.monte_carlo_errors(*variant("diffdrive", which), 1 * DEG, 300,
                                              seed=4, trajectory=circle())
              for which in study.MODELS}
    # the sideways slip of the turned wheels: the contact model's RMSE is larger
    assert errors["contact"].rmse.mean() > 2 * errors["paper"].rmse.mean()
    assert np.abs(errors["contact"].final - errors["paper"].final).max() > 1e-5


def test_car4_arcs_on_the_circle_of_radius_wheelbase_over_tan_steer():
    """car4's one steering input is limited to 35 deg: its derived arcs steer half of it,
    17.5 deg, on the bicycle's circle R = W / tan(17.5 deg) (W = 0.6 m); the rear wheels at
    y = +-T/2 = +-0.2 m run at v (1 -+ (T/2) / R)."""
    model, mod = variant("car4")
    table = {p.name: p for p in primitives_for(model, mod)}
    assert list(table) == ["forward", "backward", "left_17.5deg", "right_17.5deg"]
    radius = 0.6 / math.tan(17.5 * DEG)
    for name, side in (("left_17.5deg", 1), ("right_17.5deg", -1)):
        u = study.primitive_inputs(mod, table[name])
        assert u[2] == pytest.approx(side * 17.5 * DEG, abs=1e-12)
        assert u[:2] == pytest.approx([0.5 * (1 - side * 0.2 / radius),
                                       0.5 * (1 + side * 0.2 / radius)], abs=1e-12)
        run = study.run_primitive(mod, table[name], 0.01, T, "exact")
        theta = side * 0.5 * T / radius
        assert run.poses[-1] == pytest.approx(
            [radius * math.sin(abs(theta)), side * radius * (1 - math.cos(theta)), theta],
            abs=1e-9)
        distance = np.linalg.norm(run.poses[:, :2] - [0, side * radius], axis=1)
        assert np.allclose(distance, radius, atol=1e-9)


def test_car4_steering_is_checked_against_its_input_limit():
    model, mod = variant("car4")
    need = study.required_steering(model, mod, circle(), {})
    assert list(need) == ["steer"]  # by steering input, not by wheel
    assert need["steer"] == pytest.approx(math.atan(0.6), abs=1e-9)  # atan(W / R)
    assert study.steering_limits(model) == {"steer": pytest.approx(35 * DEG)}
    study.check_steering(model, mod, circle(), {})
    with pytest.raises(SymkinError, match=r"lemniscate is infeasible for car4: steering "
                                          r"input steer would need a steering angle of "
                                          r"38\.6 deg, its limit is 35\.0 deg"):
        study.check_steering(model, mod, lemniscate(), {})
    run = study.run_trajectory(model, mod, circle(), 0.01, "exact")  # the circle, exactly
    assert float(run.metrics()["max"]) < 1e-9


def test_car4_is_drawn_with_each_front_wheel_at_its_ackermann_angle():
    """One steering input sigma; the inner wheel steers more: tan(delta) = W tan(sigma) /
    (W -+ (T/2) tan(sigma)); the rear wheels stay straight."""
    model, _ = variant("car4")
    robot = plots.footprint(model)
    sigma = 20 * DEG
    outlines = robot.wheel_outlines(np.array([sigma]))
    angles = [math.atan2(*(o[1] - o[0])[::-1]) for o in outlines]
    w, t = 0.6, 0.4
    left = math.atan2(w * math.sin(sigma), w * math.cos(sigma) - t / 2 * math.sin(sigma))
    right = math.atan2(w * math.sin(sigma), w * math.cos(sigma) + t / 2 * math.sin(sigma))
    assert angles == pytest.approx([0.0, 0.0, left, right], abs=1e-12)
    assert math.degrees(left) == pytest.approx(22.5006, abs=1e-4)  # by hand, from tan
    assert math.degrees(right) == pytest.approx(17.9829, abs=1e-4)
    assert robot.steer_angles(np.array([sigma])) == pytest.approx([left, right], abs=1e-12)
    # the wheels' table of the report names the coupling and the input's limit
    rows = {r[1]: r[-1] for r in paper.wheel_rows(model)}
    assert rows["rear_left"] == "-"
    assert rows["front_left"] == ("coupled to input steer: atan2(W*sin(steer), "
                                  "-T*sin(steer)/2 + W*cos(steer)), limit 35 deg")
    assert rows["front_right"].startswith("coupled to input steer: atan2(W*sin(steer), ")


def test_skid4_rotates_in_place_with_the_contact_models_inputs():
    """The skid-steer's contact model turns it at omega = (v_R - v_L) / (chi T), chi = 1 +
    w L^2 / T^2: rotating in place at 0.5 rad/s needs each side at -+ chi (T/2) 0.5, what its
    IK (the contact inverse, issue 23) gives, chi times the rolling IK's; the paper model
    cannot turn it at all."""
    model, mod = variant("skid4")
    table = {p.name: p for p in primitives_for(model, mod)}
    assert list(table) == ["forward", "backward", "rotate_ccw", "rotate_cw"]
    length, track = 0.512, 0.555
    chi = 1 + length**2 / track**2
    side = chi * track / 2 * 0.5
    u = study.primitive_inputs(mod, table["rotate_ccw"])
    assert u == pytest.approx([-side, -side, side, side], abs=1e-12)
    assert np.asarray(mod.ik_local(table["rotate_ccw"].twist)) == pytest.approx(
        [-side, -side, side, side], abs=1e-12)
    assert study.run_primitive(mod, table["rotate_ccw"], 0.01, T, "euler").poses[-1] == \
        pytest.approx([0, 0, 5], abs=1e-12)
    # the IK's own inputs now (the contact inverse): no fallback to the FK's pseudo-inverse
    assert table["rotate_ccw"].u is None and "slipping" not in table["rotate_ccw"].description
    ideal, ideal_mod = variant("skid4", "paper")
    assert [p.name for p in primitives_for(ideal, ideal_mod)] == ["forward", "backward"]
