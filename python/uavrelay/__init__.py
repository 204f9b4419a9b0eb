"""uavrelay: relay-UAV path planning with reinforcement learning over terrain.

The C++ core (``uavrelay._core``) holds the radio model of the paper
(eqs. 1-4: path loss, knife-edge terrain diffraction, forest loss), terrain
grids (synthetic, numpy arrays, or rasters through GDAL) and coverage maps
(eqs. 6 and 8). This package re-exports it and adds plotting and the
``uavrelay`` command line.

Quick start::

    import uavrelay
    terrain = uavrelay.Terrain.synthetic(size_m=28000, cells=128, seed=0)
    radio = uavrelay.RadioModel(diffraction="bullington")
    cmap = uavrelay.coverage_map(terrain, radio, (14000, 14000, 120))
    uavrelay.coverage_summary(cmap, threshold_dbm=-90)
"""
from ._core import (  # noqa: F401
    Config,
    Error,
    IncrementalPCA,
    MapCompressor,
    NotFittedError,
    RadioModel,
    Terrain,
    __version__,
    channel_gain_db,
    coverage_map,
    config_from_dict,
    config_from_yaml,
    config_keys,
    coverage_summary,
    default_config,
    knife_edge_loss_db,
    load_config,
    path_loss_db,
    pca_variance_curve,
    reconstruction_mae_db,
    terrain_profile,
    write_geotiff,
)

from .env import UavRelayEnv, VectorUavRelayEnv, best_position  # noqa: E402

DIFFRACTION_METHODS = ("none", "single", "bullington", "deygout")

__all__ = [
    "Config",
    "Error",
    "IncrementalPCA",
    "MapCompressor",
    "NotFittedError",
    "RadioModel",
    "Terrain",
    "DIFFRACTION_METHODS",
    "UavRelayEnv",
    "VectorUavRelayEnv",
    "best_position",
    "__version__",
    "channel_gain_db",
    "coverage_map",
    "config_from_dict",
    "config_from_yaml",
    "config_keys",
    "coverage_summary",
    "default_config",
    "load_config",
    "knife_edge_loss_db",
    "path_loss_db",
    "pca_variance_curve",
    "reconstruction_mae_db",
    "terrain_profile",
    "write_geotiff",
]
