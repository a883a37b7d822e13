"""Record examples/calibration/diffdrive_squares.csv: the diffdrive preset's excitation run
(UMBmark squares of 2 m, clockwise and counter-clockwise) driven in MuJoCo by a robot whose
wheels are not the nominal ones (radii 100.8 and 99.5 mm, track 405 mm, both wheels yawed by
0.3 deg), commanded with the nominal values, as a robot with encoders and a motion-capture
system would log it: wheel angles and poses at 50 Hz.

    python examples/calibration/record_squares.py   (needs symkin[physics]; deterministic)
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from symkin import derive, load_robot
from symkin.calibration.plan import excitation_plan
from symkin.calibration.recorder import record_log
from symkin.description.loader import preset_path
from symkin.files import write_set
from symkin.runtime import numpy_module as numpy_target

HERE = Path(__file__).resolve().parent
PHYSICAL = {"r_left": 0.1008, "r_right": 0.0995, "L": 0.405,
            "delta_left": math.radians(0.3), "delta_right": math.radians(0.3)}


def physical_description(folder: Path) -> Path:
    """The diffdrive preset with a radius parameter per wheel, so that they can differ."""
    text = preset_path("diffdrive").read_text()
    text = text.replace("[parameters.r]", "[parameters.r_left]")
    text = text.replace("[parameters.L]", '[parameters.r_right]\nvalue = 0.10\nunit = "m"\n'
                        'latex = "r_R"\ndescription = "right wheel radius"\n\n[parameters.L]')
    left, right = text.split('name = "right"')
    text = left.replace('radius = "r"', 'radius = "r_left"') + 'name = "right"' + \
        right.replace('radius = "r"', 'radius = "r_right"')
    path = folder / "diffdrive_physical.toml"
    path.write_text(text)
    return path


def main() -> None:
    plan = excitation_plan(derive(load_robot("diffdrive")), runs=1, side=2.0)
    with tempfile.TemporaryDirectory() as folder:
        physical = derive(load_robot(str(physical_description(Path(folder)))))
        log = record_log(physical, plan.trajectory, 0.02, PHYSICAL, {},
                         "diffdrive_squares.csv", module=numpy_target(physical, None))
    lines = ["t,phi_left,phi_right,x,y,theta"]
    for k in range(log.wheels.time.size):
        values = (log.wheels.time[k], *log.wheels.values[k], *log.pose.pose[k])
        lines.append(",".join(f"{v + 0.0:.9g}" for v in values))
    write_set([(HERE / "diffdrive_squares.csv", "\n".join(lines) + "\n")])


if __name__ == "__main__":
    main()
