"""Physics-based execution in MuJoCo: the robot description as an MJCF model (``mjcf``), its
numeric layout and physical settings (``layout``, ``settings``), and open-loop runs of the
study's wheel commands with the pose read from the simulator (``engine``; needs the optional
``physics`` dependencies, i.e. the ``mujoco`` bindings)."""
