"""The report's *Physics* paragraph: the MuJoCo version, how a run starts, and every robot's
model settings, all from the settings the runs use (no value written in the text)."""

from __future__ import annotations

import functools

from symkin.derivation.model import KinematicModel
from symkin.description.schema import SwedishContact
from symkin.paper.settings import PHYSICS_ROBOTS, Models, PaperSettings
from symkin.physics import engine
from symkin.targets.mjcf.layout import Layout
from symkin.targets.mjcf.settings import PhysicsSettings
from symkin.targets.mjcf.writer import ROLLER_SPHERES, physical_model
from symkin.wheels.kind import WheelBody

START_WORDS = {"rest": "from rest", "moving": "moving"}


def simulator(settings: PaperSettings) -> functools.partial:
    """The physics engine of the report's runs: ``engine.Simulator`` with the settings'
    Swedish wheel contact (a ``study.EngineFactory``)."""
    return functools.partial(engine.Simulator, swedish_contact=settings.swedish_contact)


def start_text(start: str) -> str:
    """How a physics run starts, in words."""
    return ("at rest, standing on its wheels (as a robot spawned in a simulator starts: the "
            "motors' torque limit and the wheels' slip while it accelerates count)"
            if start == "rest" else "moving at the reference's initial twist (what the "
            "kinematic model assumes: it measures the kinematics alone)")


def section(models: Models, settings: PaperSettings) -> list[str]:
    """The MuJoCo model settings of every robot, for the report: how a run starts (the
    settings' ``start``) and each command is held (over each ``dt`` s tick)."""
    physical = {name: _physical(models[name], settings) for name in PHYSICS_ROBOTS}
    rows = {name: physical[name][1].rows() for name in PHYSICS_ROBOTS}
    md = ["", f"**Physics.** The physics columns come from MuJoCo {engine.mujoco_version()} "
          "(not Gazebo: neither ROS 2 nor Gazebo is packaged for this platform), running each "
          "robot's MJCF model (`symkin derive ROBOT --emit mjcf`) with the same open-loop "
          f"commands held over each {settings.dt:g} s tick, the pose read from the simulator. "
          f"A run settles the robot for {engine.SETTLE:g} s and then starts "
          f"{start_text(settings.start)} (`--start {settings.start}`); Tables 5 and 6 also "
          f"give the runs started {START_WORDS[settings.other_start]}. MuJoCo is "
          "deterministic: the same run gives the same numbers. Settings:", "",
          "| robot | " + " | ".join(k for k, _ in rows[PHYSICS_ROBOTS[0]]) + " |",
          "|---|" + "---|" * len(rows[PHYSICS_ROBOTS[0]])]
    for name in PHYSICS_ROBOTS:
        md.append(f"| {name} | " + " | ".join(v for _, v in rows[name]) + " |")
    return md + ["", _wheels(models, physical)]


def _physical(model: KinematicModel, settings: PaperSettings
              ) -> tuple[Layout, PhysicsSettings]:
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return physical_model(model, values, settings.swedish_contact)


def _wheels(models: Models, physical: dict[str, tuple[Layout, PhysicsSettings]]) -> str:
    """The wheels in words, from each robot's wheels, supports and settings."""
    rollers, ideal, supports = [], [], []
    for name in PHYSICS_ROBOTS:
        layout, settings = physical[name]
        counts = sorted({p.rollers for w, p in zip(models[name].robot.wheels, settings.wheels)
                         if w.kind.body is WheelBody.ROLLERS})
        if counts and settings.swedish_contact is SwedishContact.IDEAL:
            ideal.append(name)
        elif counts:
            rollers.append(f"{name} {'/'.join(str(c) for c in counts)}")
        if layout.supports:
            supports.append(f"{name} stands on {len(layout.supports)} frictionless balls")
    text = "Wheels: driven wheels are velocity servos with armature"
    if rollers:
        text += (f"; Swedish wheels carry passive rollers of {ROLLER_SPHERES} spheres each "
                 f"(barrel profile), per wheel: {', '.join(rollers)}")
    if ideal:
        text += (f"; the Swedish wheels of {', '.join(ideal)} are ideal: one contact per "
                 "wheel with friction along the roller axis only")
    return text + "".join(f"; {s}" for s in supports) + "."
