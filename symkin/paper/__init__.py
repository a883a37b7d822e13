"""``symkin paper --out DIR``: the kinematic part of the paper's Section 5, reproduced with the
generated models: the robots' geometry (the paper's Figure 12 and Appendix A), Tables 1-6 in
``report.md``, Figures 8-16 as PNG, and the CSV data behind every figure. The physics columns
(ROS 2 + Gazebo in the paper) come from MuJoCo (``symkin.physics``) running the robots' MJCF
models with the same open-loop commands; a section beyond the paper uses those runs to
referee the kinematic models of misaligned robots.

Every output is computed in memory first and the whole set is written at the end in one
``symkin.files.write_set``: a run that fails or is interrupted leaves no partial set and no
temporary file.

The report sits above ``symkin.sim`` and ``symkin.physics`` (it uses both; neither imports
it): one module per section (``geometry``, ``motion_primitives``, ``open_loop``,
``misalignment``, ``model_referee``, ``skid_steer``, ``physics_settings``, ``swedish``,
``sensitivity``, ``tolerance``, ``claims``), the physics referee's computations
(``referee``), and ``report``, which assembles them. The sensitivity sweep's MuJoCo runs are
tasks on a dask cluster (``symkin.sweep``).
"""

from symkin.paper.geometry import geometry_rows, input_names, wheel_rows
from symkin.paper.motion_primitives import primitive_panels
from symkin.paper.report import write_paper
from symkin.paper.settings import PaperSettings

__all__ = ["PaperSettings", "write_paper", "geometry_rows", "wheel_rows", "primitive_panels",
           "input_names"]
