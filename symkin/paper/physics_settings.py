"""The report's *Physics* paragraph: the MuJoCo version and every robot's model settings."""

from __future__ import annotations

from symkin.derivation.model import KinematicModel
from symkin.paper.settings import ROBOTS, Models
from symkin.physics import engine
from symkin.targets.mjcf.writer import physical_model


def section(models: Models) -> list[str]:
    """The MuJoCo model settings of every robot, for the report."""
    md = ["", f"**Physics.** The physics columns come from MuJoCo {engine.mujoco_version()} "
          "(not Gazebo: neither ROS 2 nor Gazebo is packaged for this platform), running each "
          "robot's MJCF model (`symkin derive ROBOT --emit mjcf`) with the same open-loop "
          "commands held over each 0.01 s tick, the pose read from the simulator. A run "
          "settles the robot for 0.3 s and starts it with the reference's initial twist. "
          "MuJoCo is deterministic: the same run gives the same numbers. Settings:", "",
          "| robot | " + " | ".join(k for k, _ in _settings_rows(models[ROBOTS[0]])) + " |",
          "|---|" + "---|" * len(_settings_rows(models[ROBOTS[0]]))]
    for name in ROBOTS:
        md.append(f"| {name} | " + " | ".join(v for _, v in _settings_rows(models[name]))
                  + " |")
    return md + ["", "Wheels: driven wheels are velocity servos with armature, Swedish wheels "
                 "carry 12 passive rollers of five spheres each (barrel profile), the "
                 "differential drive stands on two frictionless balls."]


def _settings_rows(model: KinematicModel) -> list[tuple[str, str]]:
    values = {k: float(v) for k, v in model.robot.defaults().items()}
    return physical_model(model, values)[1].rows()
