"""Calibration logs recorded in MuJoCo: the robot built at its physical parameters, commanded
open loop by a model with other (nominal) parameters, logged as a real robot would be.

At every tick t_k = k dt (k = 0 after the settling, as ``Simulator.run``): the driven wheels'
spin-joint angles (rad, what their encoders read: wheel kind "angle"), the chassis pose
(x, y, theta unwrapped: the reference a motion-capture system gives), and, for a robot with
steering inputs, the steering inputs commanded over the tick that ends at t_k (the first
command at k = 0; the steering servos hold them). The log's ``source`` names the run in
messages.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from types import ModuleType

import numpy as np

from symkin.calibration.log import Log, PoseStream, SteeringStream, WheelStream
from symkin.derivation.model import KinematicModel
from symkin.physics.engine import Simulator
from symkin.sim.study import check_steering, open_loop_commands, tabulated_commands
from symkin.sim.trajectories import Trajectory
from symkin.timegrid import step_count

__all__ = ["record_log"]


def record_log(model: KinematicModel, trajectory_or_commands: Trajectory
               | Callable[[float], np.ndarray], dt: float,
               params: Mapping[str, float] | None, command_params: Mapping[str, float] | None,
               source: str, *, duration: float | None = None,
               module: ModuleType | None = None) -> Log:
    """Run ``model``'s robot at ``params`` in MuJoCo and log it every ``dt`` s.

    ``trajectory_or_commands``: a reference (commands from the global IK of ``module``, the
    model's generated NumPy module, with ``command_params``, default ``params``; the run
    starts at its q0 with its initial twist, over its duration) or ``commands(t)`` -> u (N,)
    (from q0 = 0 at rest, for ``duration`` s). ``command_params`` also give the radii that
    turn the commanded wheel speeds into joint speeds (``Simulator``). Returns a ``Log``:
    wheels (K + 1, n_driven) rad, poses (K + 1, 3), steering (K + 1, n_steer) rad or None.
    """
    command_params = params if command_params is None else command_params
    if isinstance(trajectory_or_commands, Trajectory):
        trajectory = trajectory_or_commands
        if module is None:
            from symkin.runtime import numpy_module as numpy_target

            module = numpy_target(model, None)
        check_steering(model, module, trajectory, command_params)
        # every tick's commands in one vectorised call (the physics run and the steering log
        # look them up)
        commands = tabulated_commands(open_loop_commands(module, trajectory, command_params),
                                      dt, step_count(dt, trajectory.duration))
        q0, _ = trajectory.state(0.0)
        twist0 = trajectory.initial_twist()
        if not np.any(twist0):  # a reference that starts at rest: no launch
            twist0 = None
        duration = trajectory.duration
    else:
        if duration is None:
            raise ValueError("commands need a duration")
        commands, q0, twist0 = trajectory_or_commands, None, None
    sim = Simulator(model, params, command_params)
    angles: list[np.ndarray] = []
    times, poses = sim.run(commands, dt, duration, q0, twist0,
                           observe=lambda t: angles.append(sim.wheel_angles()))
    robot = model.robot
    wheels = WheelStream(times, np.array(angles), "angle",
                         tuple(f"spin_{w.name}" for w in robot.driven))
    steering = None
    if robot.steer_inputs:
        n = len(model.speeds)
        with warnings.catch_warnings():  # within the limits (checked) or the caller's choice
            warnings.simplefilter("ignore")
            held = np.array([np.asarray(commands(max(k - 1, 0) * dt), dtype=float)[n:]
                             for k in range(len(times))])
        steering = SteeringStream(times, held, tuple(s.name for s in robot.steer_inputs))
    return Log(source, wheels, PoseStream(times, poses), steering)
