"""The report's *Physics* paragraph: the MuJoCo version, how a run starts, and every robot's
model settings, all from the settings the runs use (no value written in the text)."""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.paper.settings import ROBOTS, Models
from symkin.physics import engine
from symkin.targets.mjcf.layout import Layout
from symkin.targets.mjcf.settings import PhysicsSettings
from symkin.targets.mjcf.writer import ROLLER_SPHERES, physical_model
from symkin.wheels.kind import WheelBody


def section(models: Models, dt: float) -> list[str]:
    """The MuJoCo model settings of every robot, for the report; ``dt`` (s) the tick over
    which each command is held."""
    physical = {name: _physical(models[name]) for name in ROBOTS}
    rows = {name: _rows(physical[name][1]) for name in ROBOTS}
    md = ["", f"**Physics.** The physics columns come from MuJoCo {engine.mujoco_version()} "
          "(not Gazebo: neither ROS 2 nor Gazebo is packaged for this platform), running each "
          "robot's MJCF model (`symkin derive ROBOT --emit mjcf`) with the same open-loop "
          f"commands held over each {dt:g} s tick, the pose read from the simulator. A run "
          f"settles the robot for {engine.SETTLE:g} s and starts it with the reference's "
          "initial twist. MuJoCo is deterministic: the same run gives the same numbers. "
          "Settings:", "",
          "| robot | " + " | ".join(k for k, _ in rows[ROBOTS[0]]) + " |",
          "|---|" + "---|" * len(rows[ROBOTS[0]])]
    for name in ROBOTS:
        md.append(f"| {name} | " + " | ".join(v for _, v in rows[name]) + " |")
    return md + ["", _wheels(models, physical)]


def _physical(model: KinematicModel) -> tuple[Layout, PhysicsSettings]:
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return physical_model(model, values)


def _rows(settings: PhysicsSettings) -> list[tuple[str, str]]:
    """The settings table's row of one robot: ``PhysicsSettings.rows`` and its torque limit."""
    return settings.rows() + [("motor torque limit", f"{settings.torque_limit:.3g} N m")]


def _wheels(models: Models, physical: dict[str, tuple[Layout, PhysicsSettings]]) -> str:
    """The wheels in words, from each robot's wheels, supports and settings."""
    rollers, supports = [], []
    for name in ROBOTS:
        layout, settings = physical[name]
        counts = sorted({p.rollers for w, p in zip(models[name].robot.wheels, settings.wheels)
                         if w.kind.body is WheelBody.ROLLERS})
        if counts:
            rollers.append(f"{name} {'/'.join(str(c) for c in counts)}")
        if layout.supports:
            supports.append(f"{name} stands on {len(layout.supports)} frictionless balls")
    text = "Wheels: driven wheels are velocity servos with armature"
    if rollers:
        text += (f"; Swedish wheels carry passive rollers of {ROLLER_SPHERES} spheres each "
                 f"(barrel profile), per wheel: {', '.join(rollers)}")
    return text + "".join(f"; {s}" for s in supports) + "."
