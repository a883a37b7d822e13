"""symkin.sim.integrators: the block integration (twists of many steps from one fk_local call,
headings and positions by cumulative sums) against the step-by-step definitions written out
here with the generated fk_global, for every integrator, on robots of every kind, single and
batched; and the identity it rests on, fk_global(q, u) = R(theta) fk_local(u)."""

from __future__ import annotations

import numpy as np
import pytest

from symkin.sim import study
from symkin.sim.integrators import INTEGRATORS, integrate, integrate_final
from symkin.sim.trajectories import circle, lemniscate
from tests.conftest import model_of

ROBOTS = ("diffdrive", "mecanum", "ackermann", "omni3")


def _step_by_step(module, q0, commands, dt, steps, integrator, params):
    """The definitions: Euler q + dt f(q, u_k); RK4 with f = fk_global; the exact arc."""
    q = np.asarray(q0, dtype=float) + 0.0 * module.fk_global(q0, commands(0.0), params)
    out = [q]
    for k in range(steps):
        u = commands(k * dt)
        if integrator == "euler":
            q = q + dt * module.fk_global(q, u, params)
        elif integrator == "rk4":
            k1 = module.fk_global(q, u, params)
            k2 = module.fk_global(q + dt / 2 * k1, u, params)
            k3 = module.fk_global(q + dt / 2 * k2, u, params)
            k4 = module.fk_global(q + dt * k3, u, params)
            q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            xi = module.fk_local(u, params)
            phi = xi[..., 2] * dt
            a = np.sin(phi) / phi if np.all(phi != 0) else 1.0 - phi**2 / 6
            b = (1 - np.cos(phi)) / phi if np.all(phi != 0) else phi / 2
            dx, dy = (a * xi[..., 0] - b * xi[..., 1]) * dt, (b * xi[..., 0] + a * xi[..., 1]) * dt
            c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
            q = np.stack([q[..., 0] + c * dx - s * dy, q[..., 1] + s * dx + c * dy,
                          q[..., 2] + phi], axis=-1)
        out.append(q)
    return np.stack(out)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_global_model_is_the_rotated_body_twist(robot, numpy_of):
    module = numpy_of(robot)
    rng = np.random.default_rng(1)
    q = rng.normal(size=(50, 3)) * (1.0, 1.0, 3.0)
    trajectory = circle(duration=5.0)
    u = study.open_loop_commands(module, trajectory, None)(np.linspace(0, 5.0, 50))
    xi = module.fk_local(u, None)
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    rotated = np.stack([c * xi[:, 0] - s * xi[:, 1], s * xi[:, 0] + c * xi[:, 1], xi[:, 2]], -1)
    assert np.allclose(module.fk_global(q, u, None), rotated, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_blocks_integrate_as_the_steps_do(robot, integrator, numpy_of):
    """A lemniscate's open-loop commands over 700 steps (several blocks, the last one short):
    the same poses as the step-by-step definitions to rounding."""
    model, module = model_of(robot), numpy_of(robot)
    trajectory = study.commanded_trajectory(model, module, lemniscate(duration=7.0), None)
    commands = study.open_loop_commands(module, trajectory, None)
    q0, _ = trajectory.state(0.0)
    _, poses = integrate(module, q0, commands, 0.01, 7.0, integrator)
    expected = _step_by_step(module, q0, commands, 0.01, 700, integrator, None)
    assert poses.shape == expected.shape == (701, 3)
    assert np.allclose(poses, expected, rtol=0, atol=1e-11)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_batch_of_robots_with_their_own_parameters(integrator, numpy_of):
    """Per-robot misalignments (a batch of 7 mecanums), a command held constant, and a
    per-time callable that takes no array: the same poses as step by step."""
    model, module = model_of("mecanum"), numpy_of("mecanum")
    names = [p.name for p in model.robot.parameters if p.misalignment_of is not None]
    rng = np.random.default_rng(2)
    params = {name: rng.normal(0.0, 0.02, 7) for name in names}
    u = np.array([1.0, 2.0, -0.5, 0.3])
    constant = integrate_final(module, np.zeros(3), lambda t: u, 0.02, 6.0, integrator, params)
    expected = _step_by_step(module, np.zeros(3), lambda t: u, 0.02, 300, integrator, params)
    assert constant.shape == (7, 3)
    assert np.allclose(constant, expected[-1], rtol=0, atol=1e-11)

    def one_time_only(t):
        return u * (1.0 + 0.1 * np.sin(float(t)))  # float(t) refuses an array of times

    _, poses = integrate(module, np.zeros(3), one_time_only, 0.02, 6.0, integrator, params)
    expected = _step_by_step(module, np.zeros(3), one_time_only, 0.02, 300, integrator, params)
    assert np.allclose(poses, expected, rtol=0, atol=1e-11)
