"""A local dask cluster shared by the package's tests (two single-threaded worker processes,
started once per test process: each start imports symkin and MuJoCo in both)."""

import pytest

from tests.conftest import require_module


@pytest.fixture(scope="session")
def client():
    require_module("distributed")
    require_module("mujoco")
    from symkin.sweep.cluster import open_cluster

    with open_cluster(workers=2) as client:
        yield client
