"""``symkin.simulate``: options validated before any work, the dispatch between the kinematic
and the MuJoCo engine, the Monte Carlo summary (the command's output: tests/cli)."""

import pytest

from symkin import simulate
from symkin.description import load_robot
from symkin.errors import SymkinError
from symkin.simulate import SimulateOptions


@pytest.mark.parametrize(("options", "outputs", "message"), [
    (SimulateOptions(), (), "give exactly one of --primitive NAME and --trajectory NAME"),
    (SimulateOptions(primitive="forward", dt=0.3), (), "not a whole number of --dt 0.3"),
    (SimulateOptions(primitive="forward", duration=-1.0), (), "--T must be a positive"),
    (SimulateOptions(primitive="forward", misalign_spread="1deg"), ("--plot",),
     "--plot is not available with --misalign-spread"),
    (SimulateOptions(primitive="forward", misalign_spread="-1deg"), (),
     "--misalign-spread must be a positive angle"),
    (SimulateOptions(primitive="forward", engine="mujoco", integrator="rk4"), (),
     "--integrator applies to the kinematic engine"),
])
def test_bad_options_are_refused_before_any_work(options, outputs, message):
    with pytest.raises(SymkinError, match=message):
        simulate.validate(options, outputs)


def test_a_primitive_and_a_trajectory_run_on_the_kinematic_engine():
    options = SimulateOptions(primitive="left")
    simulate.validate(options)
    result = simulate.simulate(simulate.prepare(load_robot("mecanum"), options), options)
    assert result.how == "euler" and result.trajectory is None
    assert result.run.poses[-1] == pytest.approx([0.0, 5.0, 0.0], abs=1e-9)
    assert result.csv_text().splitlines()[0] == "t,x,y,theta"
    options = SimulateOptions(trajectory="circle", assignments=("delta_left=5deg",),
                              neglect_misalignment=True)
    setup = simulate.prepare(load_robot("diffdrive"), options)
    assert setup.params == {"delta_left": pytest.approx(0.0872664626)}
    result = simulate.simulate(setup, options)
    assert result.trajectory == "circle" and result.run.reference is not None
    assert result.figure("svg")[:5] == b"<?xml"


def test_the_monte_carlo_summary():
    options = SimulateOptions(trajectory="circle", misalign_spread="1deg", samples=50)
    simulate.validate(options)
    summary = simulate.monte_carlo(simulate.prepare(load_robot("diffdrive"), options), options)
    assert summary.samples == 50 and summary.spread == pytest.approx(0.0174532925)
    assert {"mean", "p95", "max"} <= set(summary.statistics)
    assert simulate.monte_carlo_chunk(options) == 50
