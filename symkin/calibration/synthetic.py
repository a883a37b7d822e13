"""Synthetic calibration logs from the model itself: known parameters, known noise.

The robot is commanded with wheel speeds u(t) (tangential, at the nominal radius: a motor
controller turns them into joint speeds phi_dot = u / r_nominal) and steering angles; it moves
as the model says at the *true* values (each wheel's true radius, misalignments, lengths),
integrated with exact arcs on ``substeps`` sub-intervals per sample. The log records the
encoders' wheel angles phi (rad, plus noise), the steering inputs, and the true pose (plus
noise) delayed by ``time_offset`` s. Used by the tests (the estimates must recover the truth
within their standard errors) and by ``make bench``.
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

import numpy as np

from symkin.calibration.log import Log, PoseStream, SteeringStream, WheelStream
from symkin.calibration.odometry import integrate
from symkin.calibration.unknowns import nominal_radii
from symkin.derivation.model import KinematicModel
from symkin.runtime import casadi_module

__all__ = ["excitation_twist", "synthetic_log"]


def excitation_twist(model: KinematicModel, seed: int = 0) -> Callable[[np.ndarray], np.ndarray]:
    """A smooth body-twist profile t (n,) -> (3, n) (m/s, m/s, rad/s) that turns both ways,
    changes speed, and moves sideways when the robot can (incommensurate sines per component,
    random phases); a steered robot that is not holonomic turns along a curvature of at most
    0.9 1/m."""
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0, 2 * np.pi, (3, 3))
    sideways = model.structure.mobility == 3
    steered = bool(model.steers) and model.structure.mobility < 3

    def twist(t: np.ndarray) -> np.ndarray:
        vx = 0.35 + 0.25 * np.sin(0.37 * t + phases[0, 0]) + 0.1 * np.sin(1.3 * t + phases[0, 1])
        vy = (0.25 * np.sin(0.29 * t + phases[1, 0]) + 0.1 * np.sin(0.9 * t + phases[1, 1])
              if sideways else 0.0 * t)
        om = 0.5 * np.sin(0.23 * t + phases[2, 0]) + 0.3 * np.sin(0.71 * t + phases[2, 1])
        if steered:  # a car turns along a curvature within its steering: omega = kappa vx
            om = vx * (0.6 * np.sin(0.23 * t + phases[2, 0]) + 0.3 * np.sin(0.71 * t
                                                                              + phases[2, 1]))
        return np.vstack([vx, vy, om])

    return twist


def synthetic_log(model: KinematicModel, truth: dict[str, float], duration: float,
                  rate: float = 100.0, pose_noise: tuple[float, float] = (0.002, 0.002),
                  angle_noise: float = 0.0, time_offset: float = 0.0, seed: int = 0,
                  substeps: int = 8, twist: Callable | None = None,
                  source: str = "synthetic.csv", module: ModuleType | None = None) -> Log:
    """A log of ``duration`` s sampled at ``rate`` Hz: ``truth`` maps parameter names and
    ``radius_<wheel>`` (m) to their true values (others nominal); ``pose_noise`` = (position
    sigma in m, heading sigma in rad), ``angle_noise`` the encoder angle sigma (rad), each
    i.i.d. per sample; commands from the nominal IK of ``twist`` (default
    ``excitation_twist(model, seed)``); ``module``: the model's generated CasADi module."""
    rng = np.random.default_rng(seed + 1)
    module = casadi_module(model) if module is None else module
    nominal = dict(module.DEFAULT_PARAMS)
    true_params = dict(nominal)
    true_params.update({k: v for k, v in truth.items() if k in nominal})
    radii = np.array(nominal_radii(model.robot))
    true_radii = np.array([truth.get(f"radius_{w.name}", r)
                           for w, r in zip(model.robot.driven, radii)])
    twist = twist or excitation_twist(model, seed)
    n = int(round(duration * rate))
    fine_n = n * substeps
    fine_t = np.linspace(0.0, n / rate, fine_n + 1)
    middle = 0.5 * (fine_t[1:] + fine_t[:-1])
    p_nom = module.params_vector(nominal)
    ik = module.functions("SX")["ik_local"].map(fine_n, "serial")
    u = np.array(ik(twist(middle), np.repeat(np.array(p_nom), fine_n, axis=1)))
    n_speed = len(model.speeds)
    phi_rate = u[:n_speed] / radii[:, None]  # the motor controllers' joint speeds
    actual = u.copy()
    actual[:n_speed] = phi_rate * true_radii[:, None]
    fk = module.functions("SX")["fk_local"].map(fine_n, "serial")
    p_true = np.array(module.params_vector(true_params))
    twists = np.array(fk(actual, np.repeat(p_true, fine_n, axis=1)))
    dt = np.diff(fine_t)
    path = integrate(twists, dt, np.zeros(3))
    phi = np.vstack([np.zeros((1, n_speed)), np.cumsum((phi_rate * dt).T, axis=0)])
    keep = np.arange(0, fine_n + 1, substeps)
    t = fine_t[keep]
    angles = phi[keep] + angle_noise * rng.standard_normal((keep.size, n_speed))
    # the pose recorded at t is the robot's at t - time_offset (interpolated on the fine path)
    shifted = np.clip(t - time_offset, 0.0, fine_t[-1])
    pose = np.column_stack([np.interp(shifted, fine_t, path[:, k]) for k in range(3)])
    pose[:, :2] += pose_noise[0] * rng.standard_normal((keep.size, 2))
    pose[:, 2] += pose_noise[1] * rng.standard_normal(keep.size)
    wheels = WheelStream(t, angles, "angle", tuple(f"phi_{w.name}" for w in model.robot.driven))
    steering = None
    if model.steers:
        steer_fine = u[n_speed:]
        steer = np.column_stack([np.interp(t, middle, steer_fine[k])
                                 for k in range(len(model.steers))])
        steering = SteeringStream(t, steer, tuple(s.name for s in model.steers))
    return Log(source, wheels, PoseStream(t, pose), steering)
