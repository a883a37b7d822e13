"""Beyond the paper: skid-steer turning, skid4 and skid6 in physics and under both models."""

from __future__ import annotations

from symkin.derivation import derive
from symkin.description import load_robot
from symkin.description.schema import Robot
from symkin.paper import referee, variants
from symkin.targets.mjcf.writer import physical_model


def section(dt: float) -> list[str]:
    """Skid-steer turning: skid4 and skid6 with the left wheels at 0.5 m/s and the right
    ones at 1.0 m/s, in physics and under both models."""
    v_left, v_right, duration = 0.5, 1.0, 8.0
    robots = {name: load_robot(name) for name in ("skid4", "skid6")}
    masses = {name: _mass(robot) for name, robot in robots.items()}
    md = ["", "## Beyond the paper: skid-steer turning", "",
          f"A skid-steer's fixed wheels on two or three axles forbid any rotation: it turns by "
          f"sliding them sideways. The presets skid4 (Husky geometry, {masses['skid4']:g} kg) "
          f"and skid6 ({masses['skid6']:g} kg) commanded with the left wheels at {v_left:g} "
          f"m/s and the right ones at "
          f"{v_right:g} m/s: the paper (ideal) model (least squares, Sigma from the sliding "
          "rows) has no rotation to give, omega = 0; the contact model (the presets' own "
          "rule, lateral_weight = 1) turns at omega = (v_R - v_L) / (chi T); MuJoCo measures "
          f"the steady turn (the means over the last {duration / 2:g} of {duration:g} s). "
          "*Effective track* (v_R - v_L) / omega [m] from the commanded speeds and, for "
          "physics, from the wheels' measured speeds; *chi* = effective track / T (physics: "
          "from the measured speeds).", "",
          "| robot | T [m] | omega, physics [rad/s] | omega, paper model | omega, contact "
          "model | effective track, physics (commanded / measured speeds) [m] | effective "
          "track, contact model [m] | chi, physics | chi, contact model | forward speed, "
          "physics [m/s] | forward speed, models [m/s] |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows, skids = [], []
    for name, robot in robots.items():
        model, module = variants.derived(robot)
        ideal = variants.derived(model.robot, "least-squares")
        row = referee.skid_turn(model, module, ideal, (model, module), v_left, v_right,
                                duration, dt)
        rows.append(row)
        skids.append(model)
        chi = "-" if row.chi is None else f"{row.chi:.4f}"
        md.append(f"| {name} | {row.track:g} | {row.omega_physics:.4f} | "
                  f"{row.omega_ideal:.4f} | {row.omega_contact:.4f} | "
                  f"{row.track_physics:.4f} / {row.track_measured:.4f} | "
                  f"{row.track_contact:.4f} | {row.chi_physics:.4f} | {chi} | "
                  f"{row.speed_physics:.4f} | {row.speed_contact:.4f} |")
    notes = []
    for r, model in zip(rows, skids):
        error = abs(r.omega_contact - r.omega_physics) / r.omega_physics
        ideal = abs(r.omega_ideal - r.omega_physics) / r.omega_physics
        geometric = (r.v_right - r.v_left) / r.track
        values = {k: float(v) for k, v in model.robot.defaults().items()}
        phys = physical_model(model, values)[1]
        notes.append(f"{r.robot} turns at {r.omega_physics:.3f} rad/s, "
                     f"{100 * r.omega_physics / geometric:.0f} % of the geometric "
                     f"(v_R - v_L) / T = {geometric:.3f} rad/s, its wheels measured at "
                     f"{r.wheels_left:.4f} and {r.wheels_right:.4f} m/s (motor torque limit "
                     f"{phys.torque_limit:.3g} N m, servo kv {phys.servo_gain:.3g} N m s/rad: "
                     "the full friction torque of a robot that turns by scrubbing); the contact "
                     f"model's omega is {100 * error:.1f} % off the physics run's, the paper "
                     f"model's {100 * ideal:.0f} %.")
    closest = all(abs(r.omega_contact - r.omega_physics) < abs(r.omega_ideal - r.omega_physics)
                  for r in rows)
    md += ["", " ".join(notes) + (" The contact model is the closer one for both robots: "
           if closest else " The contact model is not the closer one for every robot: ")
           + "the paper model's omega = 0 is the rigid constraints' answer, which a robot "
           "that must slip to turn does not follow. The contact model's chi = 1 + w L^2 / T^2 "
           "(skid4; 1 + (2/3) w L^2 / T^2 with a middle axle) at w = 1 is the "
           "isotropic-friction estimate; the measured chi is the number to calibrate w "
           "against (ROS 2's wheel_separation_multiplier)."]
    return md


def _mass(robot: Robot) -> float:
    """The robot's total mass in the physics runs, kg."""
    values = {k: float(v) for k, v in robot.defaults().items()}
    return physical_model(derive(robot), values)[1].mass
