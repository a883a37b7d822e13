"""Physics runs by the hundred: the Monte Carlo tolerance analysis in MuJoCo and the
sensitivity sweep of the physics settings, as tasks on ``dask.distributed``.

``cluster`` opens a local cluster of worker processes (``--workers N``) or connects to an
existing scheduler (``--scheduler tcp://HOST:PORT``) and runs a list of tasks on it with a
bounded number in flight, retries and a progress bar; ``runs`` is the task itself (one open-loop
physics run, described by values a worker can unpickle, the model derived once per worker);
``tolerance`` draws the misaligned robots (a seed per sample, so the statistics do not depend
on the workers) and ``sensitivity`` the settings' variations.

The package sits above ``symkin.sim`` and ``symkin.physics`` (it runs the one in the other)
and below ``symkin.simulate`` and ``symkin.paper``, which use it. ``dask.distributed`` is an
optional dependency (``symkin[distributed]``), imported when a cluster is opened.
"""
