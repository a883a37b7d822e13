"""A local dask cluster shared by the module's tests (two single-threaded worker processes)."""

import pytest

from tests.conftest import require_module


@pytest.fixture(scope="module")
def client():
    require_module("distributed")
    require_module("mujoco")
    from symkin.sweep.cluster import open_cluster

    with open_cluster(workers=2) as client:
        yield client
