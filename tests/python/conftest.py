"""Shared fixtures for the Python tests of uavrelay's bindings."""
import os

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import uavrelay  # noqa: E402


@pytest.fixture(scope="session")
def terrain():
    return uavrelay.Terrain.synthetic(size_m=8000.0, cells=32, seed=3, relief_m=250.0,
                                      forest_fraction=0.3)


@pytest.fixture
def flat():
    def make(cells=40, cell=50.0, height=0.0, forest=None):
        return uavrelay.Terrain.from_array(np.full((cells, cells), height, np.float32), cell,
                                           forest=forest)
    return make


@pytest.fixture(scope="session")
def repo_root():
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory, repo_root):
    """A tiny E-TD3 run of 4 episodes (evaluated after episodes 2 and 4)."""
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    from training_config import TINY, quick_yaml

    out = tmp_path_factory.mktemp("runs") / "etd3"
    history = uavrelay.train(quick_yaml(repo_root), algo="etd3", seed=3, episodes=4, out=out,
                             progress=False, overrides=TINY)
    return out, history
