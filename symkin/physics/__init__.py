"""Physics-based execution in MuJoCo: open-loop wheel and steering commands applied to the
robot's generated MJCF model, the pose read from the simulator (``engine``; needs the
optional ``physics`` dependencies, i.e. the ``mujoco`` bindings). physics does not import
``symkin.sim``: the study passes its commands in (``sim.study.run_trajectory_in`` with
``engine.Simulator``)."""
