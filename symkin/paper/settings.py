"""What the report is computed for: the robots, its settings, and the types its sections pass."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

from symkin.derivation.model import KinematicModel
from symkin.sim import plots

__all__ = ["ROBOTS", "PHYSICS_ROBOTS", "FOUR_WHEEL_CAR", "REFEREE_ANGLE", "FIGURE", "NARROW_A",
           "PaperSettings", "Models", "Modules", "Robots", "Files", "Findings"]

ROBOTS = ("diffdrive", "ackermann", "omni3", "mecanum")
FOUR_WHEEL_CAR = "car4"  # the paper's Ackermann robot with its four wheels (variants.paper_car)
# the robots of the physics tables: the four, and the car's four wheels beside its bicycle model
PHYSICS_ROBOTS = ("diffdrive", "ackermann", FOUR_WHEEL_CAR, "omni3", "mecanum")
REFEREE_ANGLE = math.radians(2.0)  # rad, the misalignment of the sign cases
FIGURE = {"diffdrive": 8, "ackermann": 9, "omni3": 10, "mecanum": 11}
NARROW_A = 1.0  # m: the narrower lemniscate the report shows a car cannot steer


Models = dict[str, KinematicModel]  # preset name -> model
Modules = dict[str, ModuleType]  # preset name -> its generated NumPy module
Robots = dict[str, plots.Footprint]  # preset name -> the robot as drawn
Files = dict[str, str | bytes]  # output file name -> contents
# numbers the sections found, for the claims table: "robot/trajectory/run" -> value (SI)
Findings = dict[str, float]


@dataclass(frozen=True)
class PaperSettings:
    dt: float = 0.01  # s, as the authors' code
    primitive_duration: float = 10.0  # s
    misalignment: tuple[float, float] = (math.radians(5.0), math.radians(2.0))  # delta_L, _R
    monte_carlo_spread: float = math.radians(1.0)
    monte_carlo_samples: int = 2000
    # the forward model of the Monte Carlo analysis (study.MODELS; None: each preset's own
    # rule, the paper model for the four presets); Table 6 is computed under both models
    model: str | None = None
    # how the physics runs start (study.STARTS): Tables 5 and 6 give both starts, everything
    # else this one
    start: str = "rest"
    # the Swedish wheels' contact in the physics runs (None: each description's, rollers);
    # the Swedish wheel table gives both
    swedish_contact: str | None = None
    # where the sensitivity sweep's MuJoCo runs go (symkin.sweep.cluster.open_cluster): a
    # local cluster of ``workers`` processes (None: one per core) or ``scheduler``'s cluster
    workers: int | None = None
    scheduler: str | None = None

    @property
    def other_start(self) -> str:
        """The start Tables 5 and 6 give beside ``start``."""
        return "moving" if self.start == "rest" else "rest"

    def monte_carlo_model(self) -> str:
        """The Monte Carlo analysis' model in words."""
        return "contact model" if self.model == "contact" else "paper model"
