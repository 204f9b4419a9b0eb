"""Coverage maps from random UAV positions, shared by the PCA-related tests."""
import numpy as np

import uavrelay


def coverage_maps(n, cells=16, seed=0, size_m=4000.0):
    """n coverage maps (n, cells, cells) in dBm over seeded synthetic terrain."""
    rng = np.random.default_rng(seed)
    t = uavrelay.Terrain.synthetic(size_m=size_m, cells=cells, seed=seed)
    r = uavrelay.RadioModel()
    return np.stack([uavrelay.coverage_map(t, r, (rng.uniform(0, size_m), rng.uniform(0, size_m),
                                                  rng.uniform(20, 300))) for _ in range(n)])
