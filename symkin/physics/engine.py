r"""Open-loop execution in MuJoCo: the wheel commands applied to the joints of the
generated MJCF model, the pose read from the simulator.

A run compiles the robot at the simulated parameters (misalignments mounted physically), lets
it settle for ``SETTLE`` s with the wheels held and the steering at its first command, sets
it in motion with the reference's initial twist (the kinematic model has no acceleration
phase: a start from rest would measure the motors' torque limit, not the kinematics), then
feeds the commands :math:`u(t_k)` at the study's ticks :math:`t_k = k\,\Delta t` (held over
each tick, as the kinematic integrators do): wheel speeds through the velocity servos (joint
speed = wheel speed / the radius the commanding model assumes, as a motor controller converts
them), steering through the position servos: each steered wheel's servo target is its steering angle
at the commanded steering inputs (its own input, or its coupling, e.g. exact Ackermann
geometry, evaluated at the simulated robot's parameters: the linkage is part of the physical
robot). The pose after each tick is the free joint's position and yaw, expressed relative to
the settled start pose and composed with the run's initial pose, so the kinematic and physics
runs start at the same :math:`q_0`. MuJoCo is deterministic: the same run gives the same poses, bit
for bit.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping

import numpy as np
import sympy as sp

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.errors import SymkinError
from symkin.targets.mjcf.layout import Steering
from symkin.targets.mjcf.readback import mujoco_module
from symkin.targets.mjcf.settings import Changes
from symkin.targets.mjcf.writer import (
    drive_actuator,
    mjcf_xml,
    physical_model,
    spin_ratio,
    steer_actuator,
)
from symkin.timegrid import step_count
from symkin.wheels import WheelBody

__all__ = ["SETTLE", "mujoco_module", "mujoco_version", "Simulator"]

SETTLE = 0.3  # s the robot rests on its wheels before the first command
MAX_TILT = math.radians(30.0)  # a chassis tilted more has tipped over


@functools.cache
def _blow_ups() -> tuple[tuple[str, int], ...]:
    """MuJoCo's warnings of a state it reset (checked after every tick), with their
    indices."""
    warning = mujoco_module().mjtWarning
    return tuple((name, int(getattr(warning, name)))
                 for name in ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL"))


def mujoco_version() -> str:
    return mujoco_module().mj_versionString()


def _values(model: KinematicModel, params: Mapping[str, float] | None) -> dict[sp.Symbol, float]:
    """Parameter values (SI units): ``params`` where given, else the defaults (the nominal
    values, calibrated ones where the description's [calibration] gives them)."""
    params = params or {}
    defaults = model.robot.defaults()
    return {p.symbol: float(params.get(p.name, defaults[p.symbol]))
            for p in model.robot.parameters}


def _yaw(quaternion: np.ndarray) -> float:
    w, x, y, z = quaternion
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


class Simulator:
    """``model``'s robot in MuJoCo at parameters ``params`` (name -> value; default the
    nominal ones, misalignments included), commanded by a model with ``command_params``
    (default ``params``; only the radii matter here: they turn wheel speeds into joint
    speeds); ``swedish_contact`` replaces the description's, ``changes`` are made to the
    physics settings (``symkin.targets.mjcf.settings.vary``)."""

    def __init__(self, model: KinematicModel, params: Mapping[str, float] | None = None,
                 command_params: Mapping[str, float] | None = None,
                 swedish_contact: SwedishContact | None = None, changes: Changes = ()
                 ) -> None:
        mujoco = mujoco_module()
        self.model = model
        values = _values(model, params)
        self.xml = mjcf_xml(model, values, label="simulated parameters",
                            swedish_contact=swedish_contact, changes=changes)
        try:
            self.mj = mujoco.MjModel.from_xml_string(self.xml)
        except ValueError as exc:  # a model MuJoCo refuses: say what, in one line
            first = (str(exc).strip().splitlines() or ["error"])[0]
            raise SymkinError(f"{model.robot.source}: MuJoCo refuses the robot's MJCF model "
                              f"at these parameters: {first}") from None
        self.data = mujoco.MjData(self.mj)
        self._step = mujoco.mj_step
        robot = model.robot
        commanding = _values(model, params if command_params is None else command_params)
        angular = model.wheel_speed == "angular"
        self._scale = np.array([1.0 if angular else 1.0 / float(w.radius.xreplace(commanding))
                                for w in robot.driven])
        ids = [mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_ACTUATOR, drive_actuator(w.name))
               for w in robot.driven]
        ids += [mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_ACTUATOR, steer_actuator(w.name))
                for w in robot.steered]
        self._actuators = np.array(ids, dtype=int)
        self._speeds = len(robot.driven)
        self._steering = Steering(robot, values)  # steering inputs -> the wheels' angles
        self._layout, self.settings = physical_model(model, values, swedish_contact, changes)
        joint = {w.name: mujoco.mj_name2id(self.mj, mujoco.mjtObj.mjOBJ_JOINT, f"spin_{w.name}")
                 for w in self._layout.wheels if w.kind.body is not WheelBody.BALL}
        # spin hinge rate / wheel rate (an ideal Swedish wheel's hinge turns slower)
        self._ratio = {w.name: spin_ratio(w, self.settings) for w in self._layout.wheels}
        self._spin_dof = {name: int(self.mj.jnt_dofadr[j]) for name, j in joint.items()}
        self._spin_qpos = {name: int(self.mj.jnt_qposadr[j]) for name, j in joint.items()}

    @property
    def timestep(self) -> float:
        return float(self.mj.opt.timestep)

    def wheel_speeds(self) -> np.ndarray:
        """The driven wheels' tangential speeds now (spin rate x the physical radius, m/s;
        rad/s for a model with angular wheel speeds), in ``robot.driven``'s order."""
        radii = {w.name: w.radius for w in self._layout.wheels}
        angular = self.model.wheel_speed == "angular"
        return np.array([self.data.qvel[self._spin_dof[w.name]] / self._ratio[w.name]
                         * (1.0 if angular else radii[w.name]) for w in self.model.robot.driven])

    def wheel_angles(self) -> np.ndarray:
        """The driven wheels' spin-joint positions now (rad, unwrapped: hinge joints
        accumulate), in ``robot.driven``'s order: what their encoders read."""
        return np.array([self.data.qpos[self._spin_qpos[w.name]] / self._ratio[w.name]
                         for w in self.model.robot.driven])

    def _apply(self, u: np.ndarray) -> None:
        u = np.asarray(u, dtype=float)
        ctrl = np.concatenate([u[:self._speeds] * self._scale,
                               self._steering.angles(u[self._speeds:])])
        self.data.ctrl[self._actuators] = ctrl

    def _launch(self, twist: np.ndarray, u: np.ndarray) -> None:
        """Start moving with the body twist (vx, vy, omega) at the commands u: the chassis'
        velocity, and every wheel's spin to roll with it (driven wheels at their command,
        steered wheels at their actual angles)."""
        vx, vy, omega = (float(v) for v in twist)
        yaw = self._pose()[2]
        c, s = math.cos(yaw), math.sin(yaw)
        self.data.qvel[0:2] = (c * vx - s * vy, s * vx + c * vy)  # world frame
        self.data.qvel[5] = omega  # body frame (level chassis)
        driven = {w.name: i for i, w in enumerate(self.model.robot.driven)}
        steering = dict(zip((w.name for w in self.model.robot.steered),
                            self._steering.angles(u[self._speeds:])))
        for w in self._layout.wheels:
            if w.name not in self._spin_dof:
                continue
            if w.name in driven:
                spin = u[driven[w.name]] * self._scale[driven[w.name]]
            else:  # a passive wheel rolls with its contact point: its own rolling row
                angle = w.psi + w.gamma + float(steering.get(w.name, 0.0))
                px, py = w.position
                spin = (math.sin(angle) * (vx - omega * py) - math.cos(angle)
                        * (vy + omega * px)) / (w.radius * math.cos(w.gamma))
            self.data.qvel[self._spin_dof[w.name]] = spin * self._ratio[w.name]

    def _require_stable(self) -> None:
        """A SymkinError when the simulation went wrong: MuJoCo resets a state whose
        accelerations, positions or velocities blew up (and says so only in its warning
        counters), and a chassis tilted beyond MAX_TILT has tipped over."""
        name = self.model.robot.name
        for warning, index in _blow_ups():
            if self.data.warning[index].number:
                raise SymkinError(f"{name}: the physics simulation became unstable at "
                                  f"{self.data.time:.3f} s of simulated time ({warning[7:]}): "
                                  "lower physics.timestep or the servo gains")
        w, x, y, z = self.data.qpos[3:7]
        up = 1 - 2 * (x * x + y * y)  # the chassis' z axis, vertical component
        if up < math.cos(MAX_TILT):
            raise SymkinError(f"{name}: the robot tipped over at {self.data.time:.3f} s of "
                              "simulated time (chassis "
                              f"tilted {math.degrees(math.acos(max(-1.0, up))):.0f} deg): "
                              "check physics.com_height and the footprint")

    def _pose(self) -> tuple[float, float, float]:
        q = self.data.qpos
        return float(q[0]), float(q[1]), _yaw(q[3:7])

    def run(self, commands: Callable[[float], np.ndarray], dt: float, duration: float,
            q0: np.ndarray | None = None, twist0: np.ndarray | None = None,
            progress: Callable[[float, float], None] | None = None,
            observe: Callable[[float], None] | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
        """Times (K + 1,) and poses (K + 1, 3) of ``duration`` s commanded every ``dt`` s,
        starting at pose ``q0`` (default 0) with body twist ``twist0`` (m/s, m/s, rad/s;
        default at rest). ``observe(t)`` is called after every tick (e.g. to read
        ``wheel_speeds()``)."""
        steps = step_count(dt, duration)
        substeps = int(round(dt / self.timestep))
        if substeps < 1 or abs(substeps * self.timestep - dt) > 1e-9 * dt:
            raise SymkinError(f"dt = {dt} s is not a whole number of physics steps of "
                              f"{self.timestep} s")
        mujoco = mujoco_module()
        mujoco.mj_resetData(self.mj, self.data)  # every run from the same state
        # MuJoCo's own warnings go to stderr; _require_stable reads its counters instead
        mujoco.set_mju_user_warning(lambda message: None)
        try:
            return self._run(commands, dt, steps, substeps, q0, twist0, progress, observe)
        finally:
            mujoco.set_mju_user_warning(None)

    def _run(self, commands: Callable[[float], np.ndarray], dt: float, steps: int,
             substeps: int, q0: np.ndarray | None, twist0: np.ndarray | None,
             progress: Callable[[float, float], None] | None,
             observe: Callable[[float], None] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        first = np.asarray(commands(0.0), dtype=float)
        self._apply(np.concatenate([np.zeros(self._speeds), first[self._speeds:]]))
        for _ in range(int(round(SETTLE / self.timestep))):
            self._step(self.mj, self.data)
        x0, y0, yaw0 = self._pose()
        if twist0 is not None:
            self._launch(np.asarray(twist0, dtype=float), first)
        c0, s0 = math.cos(yaw0), math.sin(yaw0)
        start = np.zeros(3) if q0 is None else np.asarray(q0, dtype=float)
        cs, ss = math.cos(start[2]), math.sin(start[2])
        poses = np.empty((steps + 1, 3))
        yaw_prev, turns = yaw0, 0.0
        report = max(1, int(round(1.0 / dt)))
        for k in range(steps + 1):
            if k:
                self._apply(commands((k - 1) * dt))
                for _ in range(substeps):
                    self._step(self.mj, self.data)
            self._require_stable()
            x, y, yaw = self._pose()
            turns += round((yaw_prev - yaw) / (2 * math.pi))  # unwrap
            yaw_prev = yaw
            dx, dy = x - x0, y - y0
            bx, by = c0 * dx + s0 * dy, -s0 * dx + c0 * dy  # in the settled start frame
            poses[k] = (start[0] + cs * bx - ss * by, start[1] + ss * bx + cs * by,
                        start[2] + yaw + 2 * math.pi * turns - yaw0)
            if observe is not None:
                observe(k * dt)
            if progress is not None and k % report == 0:
                progress(k * dt, steps * dt)
        if not np.all(np.isfinite(poses)):
            raise SymkinError(f"{self.model.robot.name}: the physics simulation became "
                              "unstable (non-finite poses)")
        return np.arange(steps + 1) * dt, poses
