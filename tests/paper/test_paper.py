"""`symkin paper`: every table filled (the physics columns from MuJoCo), every figure written,
and what the report states computed from the models and the physics runs."""

import contextlib
import io
import math
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from symkin.cli import main
from symkin.paper import PaperSettings, primitive_panels, tolerance, variants
from symkin.paper import report as report_module
from symkin.paper.settings import ROBOTS
from symkin.sim import plots, study
from symkin.sim.primitives import PRIMITIVES
from symkin.sim.trajectories import circle
from tests.conftest import model_of, require_module
from tests.docs import examples

WRITES: list[list[Path]] = []  # the paths of every write_set call of the module's paper run


# docs/guide/simulation.md's command, run here (once) as the page shows it
PAGE, COMMAND = "docs/guide/simulation.md", "symkin paper --out paper/ -q"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    require_module("mujoco")
    expected = examples.documented(PAGE, COMMAND)
    folder = tmp_path_factory.mktemp("paper")
    real = report_module.write_set

    def recording(files):
        WRITES.append([Path(path).absolute() for path, _ in files])  # the cwd is folder
        return real(files)

    printed = io.StringIO()
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stdout(printed):
        patch.setattr(report_module, "write_set", recording)
        patch.chdir(folder)
        status = main(shlex.split(COMMAND)[1:])
    assert status == 0 and examples.matches(expected, printed.getvalue().splitlines()), \
        f"{PAGE}: {COMMAND}\nexpected:\n" + "\n".join(expected) + "\ngot:\n" + printed.getvalue()
    out = folder / "paper"
    return out, (out / "report.md").read_text()


def test_every_output_is_written_in_one_set_at_the_end(report):
    out, text = report
    assert len(WRITES) == 1
    written = WRITES[0]
    assert written[-1] == out / "report.md"
    assert sorted(written) == sorted(out.iterdir())  # nothing else, nothing temporary
    referenced = set(re.findall(r"\((fig[^)]+\.png)\)", text)) | set(
        re.findall(r"`(fig[^`]+\.csv)`", text))
    assert {p.name for p in written} == referenced | {"report.md"}


def test_report_has_tables_1_to_6_filled(report):
    _, text = report
    for n in range(1, 7):
        assert f"**Table {n}.**" in text
    assert "nan" not in text.lower().replace("nanos", "")
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(rows) > 40
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert all(cells), line  # no empty cell
    # Table 5: robot, then the kinematic RMSE and the physics RMSE started from rest and
    # started moving, for the circle and the lemniscate
    table5 = text.split("**Table 5.**")[1].split("\n\n")[1].splitlines()
    assert table5[0].startswith("| robot | circle, kinematic | circle, physics from rest | "
                                "circle, physics moving | lemniscate, kinematic |")
    values = {r.split("|")[1].strip(): [float(c) for c in r.split("|")[2:8]]
              for r in table5[2:]}
    assert set(values) == {"diffdrive", "ackermann", "car4", "omni3", "mecanum"}
    for name, (kin_c, rest_c, phys_c, kin_l, rest_l, phys_l) in values.items():
        assert kin_c == pytest.approx(4.441e-3, rel=1e-3)  # Euler's error, every robot
        assert kin_l == pytest.approx(6.035e-3, rel=1e-3)
        assert 5e-4 < phys_c < 0.2 and 5e-4 < phys_l < 0.3, name
        # from rest the robot lags while it accelerates (the diff drive's circle: 208 mm)
        assert rest_c > 2 * phys_c and rest_l > phys_l, name
    # started moving: the rollers, and the car on the lemniscate, larger than the
    # integration error
    for name in ("omni3", "mecanum"):
        assert values[name][2] > values[name][0] and values[name][5] > values[name][3]
    assert values["ackermann"][5] > values["ackermann"][3]
    # the four-wheel car beside its bicycle model: the same kinematics; in physics within
    # 5 % from rest (the start decides), within 15 % started moving (millimetres)
    assert values["car4"][0] == values["ackermann"][0]
    for k, rel in ((1, 0.05), (4, 0.05), (2, 0.15), (5, 0.15)):
        assert values["car4"][k] == pytest.approx(values["ackermann"][k], rel=rel), k
    larger = sum(v[1] > v[0] for v in values.values()) + sum(v[4] > v[3] for v in values.values())
    assert f"(runs started from rest) is larger than the kinematic one in {larger} of 10 runs" \
        in text
    # Table 5b: the same runs by kind of error; the distance to the path is never more than
    # the distance to the reference at the same time, sample by sample, so neither its RMS
    rows5b = _table(text, "**Table 5b.**")
    assert len(rows5b) == 30
    column = {"kinematic": 0, "physics from rest": 1, "physics moving": 2}
    for name, trajectory, run, rmse, track, heading, _final in rows5b:
        assert float(track) <= float(rmse) * (1 + 1e-12), (name, trajectory, run)
        assert 0 <= float(heading) < 90
        assert float(rmse) == pytest.approx(values[name][column[run] + (
            0 if trajectory == "circle" else 3)], rel=1e-3)
    rows6 = _table(text, "**Table 6.**")
    for row in rows6:
        assert float(row[6]) <= float(row[1]) * (1 + 1e-12)  # cross-track <= RMSE, kinematic
        assert float(row[7]) <= float(row[2]) * (1 + 1e-12)  # and physics (from rest)


def test_figures_and_their_data_exist(report):
    out, text = report
    images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
    assert {"fig08_diffdrive_primitives.png", "fig09_ackermann_primitives.png",
            "fig10_omni3_primitives.png", "fig11_mecanum_primitives.png", "fig12_robots.png",
            "fig12b_layouts.png",
            "fig13_circle.png", "fig14_lemniscate.png", "fig15_misalignment.png",
            "fig16_sensitivity.png"} == set(images)
    for name in images:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, name
    circle = np.genfromtxt(out / "fig13_circle.csv", delimiter=",", names=True)
    assert len(circle) == 1001 and abs(circle["ideal_y"].max() - 2.0) < 1e-3


def test_misalignment_table_shows_the_papers_finding(report):
    _, text = report
    table6 = text.split("**Table 6.**")[1].split("**Table 6c.**")[0]  # the paper model's
    values = dict(re.findall(r"\| (misalignment [^|]*?|nominal mounting) \| ([0-9.e+-]+) \|",
                             table6))
    modelled = float(values["misalignment modelled in the IK"])
    neglected = float(values["misalignment present, neglected in the IK"])
    assert modelled == pytest.approx(float(values["nominal mounting"]), rel=1e-6)
    assert neglected > 5 * modelled
    # the verdict's physics column: the runs started moving (from rest: the start's lag)
    physics = dict(re.findall(r"\| (misalignment [^|]*?|nominal mounting) \| [0-9.e+-]+ \| "
                              r"[0-9.e+-]+ \| ([0-9.e+-]+) \|", table6))
    # physically, both wheels turned left make the robot drift whatever the IK does: the
    # verdict printed is the one the numbers give
    assert float(physics["nominal mounting"]) < 5e-3
    assert float(physics["misalignment modelled in the IK"]) > 10 * float(
        physics["nominal mounting"])
    assert "the paper's finding does not hold in physics" in table6
    assert "That kinematic result holds by construction" in table6
    # the consistent case: the contact inverse at the crab heading (3.20 deg), started at it
    inverted = "misalignment modelled by the contact model, inverted"
    assert float(values[inverted]) == pytest.approx(float(values["nominal mounting"]), rel=1e-6)
    assert float(physics[inverted]) < 0.04  # measured 2.230e-02 m
    assert float(physics[inverted]) < 0.5 * min(float(physics[k]) for k in (
        "misalignment modelled in the IK", "misalignment present, neglected in the IK"))
    assert "offset from the tangent by the crab angle 3.20 deg" in table6
    assert ("modelling the misalignment pays in physics only when the inverted model "
            "includes the sideways slip") in table6


def test_physics_is_stated_as_mujoco_with_its_version_and_settings(report):
    import mujoco

    _, text = report
    assert f"MuJoCo {mujoco.mj_versionString()} (not Gazebo" in text
    settings = text.split("**Physics.**")[1].split("\n\n")[1].splitlines()
    assert settings[0].startswith("| robot | total mass |")
    masses = {r.split("|")[1].strip(): r.split("|")[2].strip() for r in settings[2:]}
    assert masses == {"diffdrive": "14.1 kg", "ackermann": "15.3 kg", "car4": "15.3 kg",
                      "omni3": "10.9 kg", "mecanum": "15 kg"}


def test_referee_table_has_every_sign_case_for_both_robots(report):
    _, text = report
    section = text.split("which kinematic model to trust")[1].split("\n## ")[0]
    rows = [r for r in section.splitlines() if r.startswith("| diffdrive") or
            r.startswith("| mecanum")]
    cases = [(r.split("|")[1].strip(), r.split("|")[2].strip()) for r in rows]
    assert cases == [(n, c) for n in ("diffdrive", "mecanum")
                     for c in ("toe-in", "toe-out", "parallel yaw")
                     + (("Table 6 (+5, +2)",) if n == "diffdrive" else ())]
    explained = {case: float(r.split("|")[7]) for (name, case), r in zip(cases, rows)
                 if name == "diffdrive"}
    for r in rows:
        physics, effect, error = (float(c) for c in r.split("|")[4:7])
        assert physics > 0.01 and effect > 0.01
    # fixed wheels: the paper model explains (almost) none of what the misalignment does
    # (a negative share: its prediction is further from physics than no prediction)
    assert all(e < 0.2 for e in explained.values())
    mecanum = [r for r in rows if r.startswith("| mecanum | parallel yaw")][0]
    assert float(mecanum.split("|")[7]) > 0.8  # Swedish rows carry delta to first order
    assert "mecanum: the current model predicts the effect of parallel yaw but not" in text


def test_primitive_tables_match_their_motions(report):
    _, text = report
    assert "| (c) | lateral, to the left | (-0.5, 0.5, 0.5, -0.5) | 0.0000 | 5.0000 | 0.0000 |" \
        in text
    assert "| (a) | forward translation | (0.5, 0.5) | 5.0000 | 0.0000 | 0.0000 |" in text


def _table(text: str, start: str) -> list[list[str]]:
    """The cells of the markdown table that follows the line starting with ``start``."""
    lines = text.split(start, 1)[1].splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("| "))
    rows = []
    for line in lines[first + 2:]:  # past the header and its rule
        if not line.startswith("| "):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def test_geometry_tables_list_every_parameter_and_wheel_of_each_robot(report):
    _, text = report
    for index, name in enumerate(ROBOTS, start=1):
        robot = model_of(name).robot
        rows = _table(text, f"**Table A{index}.**")
        assert [r[0] for r in rows] == [p.name for p in robot.parameters], name
        for row, p in zip(rows, robot.parameters):
            assert float(row[1]) == pytest.approx(float(p.value), rel=1e-12)
            assert row[2:] == [p.unit, p.description]
        wheels = _table(text, f"Wheels of `{name}`")
        assert [r[1] for r in wheels] == [w.name for w in robot.wheels]
        values = robot.nominal()
        for row, w in zip(wheels, robot.wheels):
            x, y = (float(sp.sympify(e).xreplace(values)) for e in (w.x, w.y))
            assert float(row[4].split()[0]) == pytest.approx(x, abs=1e-4)
            assert float(row[5].split()[0]) == pytest.approx(y, abs=1e-4)
    table = {r[0]: r[1] for r in _table(text, "**Table A4.**")}
    assert (table["r"], table["L"], table["W"]) == ("0.0895", "0.2", "0.225")
    front = _table(text, "Wheels of `ackermann`")[2]
    assert front[:4] == ["3", "front", "steered", "no"] and front[4] == "0.6 (W)"
    assert front[-1] == "input steer, limit 40 deg"


def test_input_units_come_from_the_model(report):
    _, text = report
    headers = {n: text.split(f"**Table {n}.**")[1].splitlines()[0] for n in (1, 2, 3, 4)}
    assert "u = (v_left [m/s], v_right [m/s]) for 10 s" in headers[1]
    assert "(v_rear_left [m/s], v_rear_right [m/s], steer [rad])" in headers[2]
    assert "(v_w1 [m/s], v_w2 [m/s], v_w3 [m/s])" in headers[3]
    for n in (1, 3, 4):
        assert "rad" not in headers[n]


def test_steering_angles_are_computed_with_the_studys_ik(report):
    _, text = report
    assert "circle 31.0 deg, lemniscate 38.6 deg" in text  # atan(0.6 / 1 m) = 31.0 deg
    assert "A lemniscate with a = 1 m (b = 2 m) would need 78.7 deg and is refused." in text
    assert "70.8" not in text


def test_every_run_starts_at_q0_zero_and_the_lemniscate_phase_is_stated(report):
    _, text = report
    assert "Every run starts at q0 = (0, 0, 0)" in text
    assert ("circle: (x, y, theta) = (0 m, 0 m, 0 deg); lemniscate: (x, y, theta) = (0 m, "
            "0 m, 0 deg)") in text
    assert "phi = 0.7854 rad (45 deg)" in text and "heading 33.7 deg" in text


def test_misalignment_is_explained_from_the_model(report):
    _, text = report
    section = text.split("## 5.3")[1].split("**Table 6.**")[0]
    assert "beta -> beta + delta" in section and "counter-clockwise" in section
    # the IK and FK as the model derives them
    assert "v_left = -L*omega*cos(delta_left)/2 + vx*cos(delta_left) + vy*sin(delta_left)" \
        in section
    assert "omega = -v_left/(L*cos(delta_left)) + v_right/(L*cos(delta_right))" in section
    assert "Sigma = [[1, 0], [0, 0], [0, 1]]" in section


def test_monte_carlo_table_reports_final_errors_and_rmse(report):
    _, text = report
    rows = _table(text, "## Beyond the paper: mounting tolerance")
    assert [(r[0], r[1]) for r in rows] == [(n, t) for n in ROBOTS
                                            for t in ("circle", "lemniscate")]
    section = text.split("## Beyond the paper: mounting tolerance")[1]
    header = section.split("| robot")[1].splitlines()[0]
    assert "final: mean" in header and "RMSE: mean" in header
    model = model_of("diffdrive")
    from symkin.verify.check import numpy_target

    # the documented command's samples: the default
    errors = study.monte_carlo_errors(model, numpy_target(model, None), math.radians(1.0),
                                      PaperSettings().monte_carlo_samples, seed=1,
                                      trajectory=circle())
    expected = [f"{study.error_statistics(v)[k]:.3e}" for v in (errors.final, errors.rmse)
                for k in ("mean", "median", "p95", "max")]
    assert rows[0][2:] == expected


def test_primitive_panels_are_titled_in_words_with_heading_panels_for_rotations(numpy_of):
    for name in ROBOTS:
        model, mod = model_of(name), numpy_of(name)
        panels, runs = primitive_panels(model, mod, plots.footprint(model), 0.01, 10.0)
        assert [p.title for p in panels] == [f"({p.label}) {p.description}"
                                             for p in PRIMITIVES[name]]
        assert all("_" not in p.title for p in panels)
        turning = [p.title for p in panels if "heading" in p.kinds()]
        rotations = [f"({p.label}) {p.description}" for p in PRIMITIVES[name]
                     if "rotat" in p.description]
        assert turning == rotations, name
        assert len(turning) == {"diffdrive": 2, "ackermann": 0, "omni3": 1, "mecanum": 2}[name]
        for panel, run in zip(panels, runs):
            (curve,) = panel.curves
            assert np.array_equal(curve.poses, run.poses)
    # the Ackermann robot is drawn with its front wheel at the primitive's steering angle
    model, mod = model_of("ackermann"), numpy_of("ackermann")
    panels, _ = primitive_panels(model, mod, plots.footprint(model), 0.01, 10.0)
    assert panels[3].curves[0].steer[0] == pytest.approx([math.radians(30)])


def test_table6_is_also_computed_under_the_contact_model(report):
    _, text = report
    paper_rows = _table(text, "**Table 6.**")
    rows = _table(text, "**Table 6c.**")
    assert [r[0] for r in paper_rows[3:]] == [
        "misalignment modelled by the contact model, inverted"]
    paper_rows = paper_rows[:3]  # the cases whose commands Table 6c shares
    assert [r[0] for r in rows] == [r[0] for r in paper_rows] == [
        "nominal mounting", "misalignment modelled in the IK",
        "misalignment present, neglected in the IK"]
    cells = {r[0]: r for r in rows}
    # nominal mounting: the same run in both models; the physics runs are Table 6's
    assert cells["nominal mounting"][1] == paper_rows[0][1] == "4.441e-03"
    assert [r[2] for r in rows] == [r[2] for r in paper_rows]
    assert cells["nominal mounting"][-1] == cells["nominal mounting"][-2]
    # modelled in the IK, the contact model leaves the circle and ends to its left (final
    # y > 0, as the physics run); the paper model stays on it (tests/sim/test_models.py)
    modelled = cells["misalignment modelled in the IK"]
    assert (modelled[1], modelled[3], modelled[4], modelled[5]) == (
        "1.074e-01", "7.150e-02", "0.006346", "0")
    assert cells["misalignment present, neglected in the IK"][1] == "8.925e-02"
    assert "Under the contact model the paper's correction does not remove the error" in text
    assert "no commands cancel" not in text  # the contact inverse does: Table 6's last row
    assert ("`vy = (v_left*sin(delta_left) + v_right*sin(delta_right))/2`" in
            text.split("**Table 6c.**")[1])
    header = np.genfromtxt(Path(report[0]) / "fig15_misalignment.csv", delimiter=",",
                           names=True).dtype.names
    assert "contact_modelled_y" in header and "physics_modelled_y" in header
    assert "kinematic_inverted_y" in header and "physics_inverted_y" in header


def test_monte_carlo_section_states_its_model(report):
    _, text = report
    section = text.split("## Beyond the paper: mounting tolerance")[1]
    assert "Model: the robots are simulated with the paper model" in section
    assert "forward rules: diffdrive least-squares, ackermann mean, omni3 least-squares, " \
        "mecanum least-squares" in section


def test_monte_carlo_under_the_contact_model(numpy_of):
    settings = PaperSettings(model="contact", monte_carlo_samples=20)
    models = {name: variants.variant(model_of(name), "contact") for name in ROBOTS}
    from symkin.verify.check import numpy_target

    modules = {name: numpy_target(m, None) for name, m in models.items()}
    trajectories = {"circle": circle()}
    md = "\n".join(tolerance.section(models, modules, trajectories, settings))
    assert "Model: the robots are simulated with the contact model (`symkin paper --model " \
        "contact`; forward rules: diffdrive contact, ackermann contact" in md
    rows = {r[0]: r[2:] for r in _table(md, "## Beyond the paper: mounting tolerance")}
    for name in ("diffdrive", "mecanum"):
        errors = study.monte_carlo_errors(models[name], modules[name], math.radians(1.0), 20,
                                          seed=1, trajectory=circle())
        expected = [f"{study.error_statistics(v)[k]:.3e}" for v in (errors.final, errors.rmse)
                    for k in ("mean", "median", "p95", "max")]
        assert rows[name] == expected
    # Swedish wheels have no sliding rows: the same numbers as the paper model
    ideal = study.monte_carlo_errors(model_of("mecanum"), numpy_of("mecanum"),
                                     math.radians(1.0), 20, seed=1, trajectory=circle())
    assert rows["mecanum"][0] == f"{study.error_statistics(ideal.final)['mean']:.3e}"
    assert variants.variant(model_of("diffdrive"), None) is model_of("diffdrive")
    assert variants.variant(model_of("diffdrive"), "paper") is model_of("diffdrive")


def test_every_physics_number_of_table_5_has_its_sensitivity_band(report):
    _, text = report
    table5 = {r[0]: r for r in _table(text, "**Table 5.**")}
    rows = _table(text, "## Beyond the paper: sensitivity of the physics numbers")
    assert [(r[0], r[1]) for r in rows] == [(n, t) for n in table5
                                            for t in ("circle", "lemniscate")]
    header = text.split("## Beyond the paper: sensitivity")[1].split("| robot |")[1]
    assert "rollers per wheel (8/16)" in header.split("\n")[0]
    largest: dict[int, float] = {}
    for name, trajectory, rmse, band, *cells in rows:
        # the nominal run is Table 5's (from rest), bit for bit: the same printed number
        assert rmse == table5[name][2 if trajectory == "circle" else 5]
        lo, hi = (float(v) for v in band.split(" - "))
        nominal = float(rmse)
        assert lo <= nominal <= hi
        varied = []
        for k, cell in enumerate(cells):
            if cell == "-":  # rollers per wheel: robots with roller wheels only
                assert k == 4 and name not in ("omni3", "mecanum")
                continue
            changes = [float(c) for c in cell.rstrip(" %").split(" / ")]
            varied += [nominal * (1 + c / 100) for c in changes]
            largest[k] = max(largest.get(k, 0.0), *(abs(c) for c in changes))
        # the band is the extremes of the runs, each printed to 3 digits and 0.1 %
        assert min(varied + [nominal]) == pytest.approx(lo, rel=2e-3, abs=1e-6)
        assert max(varied + [nominal]) == pytest.approx(hi, rel=2e-3, abs=1e-6)
    verdict = text.split("From the numbers: ")[1].split(". A setting")[0]
    names = ["friction", "contact time constant", "contact margin", "torque limit",
             "rollers per wheel"]
    for k, name in enumerate(names):  # the verdict follows from the table
        rank = ("matters" if largest[k] >= 10 else "moves the numbers a little"
                if largest[k] >= 2 else "barely matters")
        assert re.search(rf"the {name} {rank} \(at most {largest[k]:.1f} %", verdict), name
    # from rest, the torque limit decides the numbers (the start's acceleration)
    assert "the torque limit matters" in verdict


def test_misalignment_size_runs_are_the_misaligned_robot_in_mujoco(report):
    _, text = report
    rows = _table(text, "**Misalignment size.**")
    assert [(r[0], r[1]) for r in rows] == [(k, s) for k in ("toe-in", "parallel yaw")
                                            for s in ("0.5", "1", "2", "5")]
    from symkin.physics.engine import Simulator

    model = model_of("diffdrive")
    module = require_module("symkin.runtime").numpy_module(model, None)
    angle = math.radians(2.0)
    # toe-in: the fronts turn towards the centre line (left wheel clockwise), unknown to the
    # commands; started moving
    run = study.run_trajectory_in(Simulator, model, module, circle(), 0.01,
                                  {"delta_left": -angle, "delta_right": angle}, {},
                                  start="moving")
    row = rows[2]
    assert float(row[2]) == pytest.approx(float(run.metrics()["rmse"]), rel=1e-3)
    assert float(row[3]) == pytest.approx(float(run.path_metrics()["cross_track"]), rel=1e-3)
    physics = [float(r[2]) for r in rows]
    assert physics[:4] == sorted(physics[:4]) and physics[4:] == sorted(physics[4:])  # grows


def test_the_papers_claims_are_checked_from_the_tables(report):
    _, text = report
    rows = _table(text, "## The paper's claims, checked")
    assert len(rows) == 10 and [r[0] for r in rows] == ["5.2"] * 6 + ["5.3"] * 3 + ["5.4"]
    assert all(r[1].startswith('"') and r[1].endswith('"') for r in rows)  # quoted
    verdicts = {r[1]: r[3] for r in rows}
    table5 = {r[0]: [float(c) for c in r[1:]] for r in _table(text, "**Table 5.**")}
    # the Ackermann robot deforms most on the lemniscate (physics from rest, the four robots)?
    worst = max(("diffdrive", "ackermann", "omni3", "mecanum"), key=lambda n: table5[n][4])
    claim = next(v for c, v in verdicts.items() if "Ackermann platform" in c)
    assert claim == ("holds" if worst == "ackermann" else "does not hold")
    # the kinematic RMSE grows from the circle to the lemniscate by a quarter or more
    growth = table5["diffdrive"][3] / table5["diffdrive"][0] - 1
    claim = next(v for c, v in verdicts.items() if "increase substantially" in c)
    assert claim.startswith("kinematic: " + ("holds" if growth >= 0.25 else "does not hold"))
    # physics significantly larger than kinematic: from rest every run at least twice
    claim = next(v for c, v in verdicts.items() if "significantly larger deviations" in c)
    rest = all(v[1] >= 2 * v[0] and v[4] >= 2 * v[3] for v in table5.values())
    moving = all(v[2] >= 2 * v[0] and v[5] >= 2 * v[3] for v in table5.values())
    assert claim == (f"{'holds' if rest else 'does not hold'} started from rest; "
                     f"{'holds' if moving else 'does not hold'} started moving")
    assert next(v for c, v in verdicts.items() if "remains bounded" in c) == "cannot be tested"
    # the mecanum's effective constraint: the rollers' geometry, not an ideal wheel's
    claim = next(v for c, v in verdicts.items() if "mecanum" in c)
    assert claim == "holds with rollers, as their geometry predicts; not with ideal wheels"
