"""uavrelay: relay-UAV path planning with reinforcement learning over terrain.

The C++ core (``uavrelay._core``) holds the radio model of the paper
(eqs. 1-4: path loss, knife-edge terrain diffraction, forest loss), terrain
grids (synthetic, numpy arrays, or rasters through GDAL) and coverage maps
(eqs. 6 and 8) and the environment; the TD3 / TD3-PCA / E-TD3 agents
(training with ``uavrelay.train``, trained agents with ``uavrelay.Agent``)
are ``uavrelay._rl``. ``import uavrelay`` loads neither LibTorch nor GDAL:
``uavrelay._rl`` is imported when an agent, the trainer or a checkpoint is
first used, and GDAL (``lib/libuavrelay_gdal.so``) when a
raster file is first read or written.
This package re-exports it and adds plotting and the ``uavrelay`` command
line.

Quick start::

    import uavrelay
    terrain = uavrelay.Terrain.synthetic(size_m=28000, cells=128, seed=0)
    radio = uavrelay.RadioModel(diffraction="bullington")
    cmap = uavrelay.coverage_map(terrain, radio, (14000, 14000, 120))
    uavrelay.coverage_summary(cmap, threshold_dbm=-90)

    history = uavrelay.train("configs/quick.yaml", algo="etd3", out="runs/quick")
    agent = uavrelay.Agent.load("runs/quick")
    uavrelay.evaluate("runs/quick", episodes=10)["summary"]   # against the oracle
    uavrelay.benchmark("runs/quick", "layouts")               # held-out scenarios
"""
from ._core import (  # noqa: F401
    Config,
    Error,
    FolderBusyError,
    IncrementalPCA,
    MapCompressor,
    NotFittedError,
    RadioModel,
    Terrain,
    __version__,
    blas_core,
    channel_gain_db,
    coverage_defaults,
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
    raster_plugin_loaded,
    raster_plugin_path,
    reconstruction_mae_db,
    terrain_defaults,
    set_simd,
    simd_available,
    simd_kernel,
    terrain_profile,
    write_geotiff,
)

from .env import (  # noqa: E402
    BASELINE_POLICIES,
    UavRelayEnv,
    VectorUavRelayEnv,
    baseline_returns,
    best_position,
)
# The agents (uavrelay_rl): training and trained agents. Without them (a
# build with UAVRELAY_BUILD_RL=OFF) the names exist and raise uavrelay.Error.
from .training import (  # noqa: E402
    ALGORITHMS,
    EPISODE_COLUMNS,
    RunFolderError,
    TrainingError,
    agent_defaults,
    agent_options,
    check_run_folder,
    checkpoint_info,
    episode_columns,
    read_history,
    train,
    train_options,
    tune_allocator,
)
from .agent import Agent  # noqa: E402
from .per_relay import PerRelayPolicy  # noqa: E402
from . import partition  # noqa: E402,F401
from .evaluation import evaluate  # noqa: E402
from . import _core as _core_module  # noqa: E402

# Whether this build has the agents (CMake option UAVRELAY_BUILD_RL).
HAS_RL = bool(getattr(_core_module, "has_rl", False))

DIFFRACTION_METHODS = tuple(_core_module.diffraction_methods())
OBSERVATION_MODES = tuple(_core_module.observation_modes())
del _core_module

__all__ = [
    "ALGORITHMS",
    "Agent",
    "BASELINE_POLICIES",
    "Config",
    "Error",
    "FolderBusyError",
    "HAS_RL",
    "IncrementalPCA",
    "MapCompressor",
    "OBSERVATION_MODES",
    "NotFittedError",
    "PerRelayPolicy",
    "RadioModel",
    "RunFolderError",
    "Terrain",
    "TrainingError",
    "DIFFRACTION_METHODS",
    "EPISODE_COLUMNS",
    "UavRelayEnv",
    "VectorUavRelayEnv",
    "best_position",
    "__version__",
    "agent_defaults",
    "baseline_returns",
    "blas_core",
    "agent_options",
    "channel_gain_db",
    "check_run_folder",
    "checkpoint_info",
    "coverage_defaults",
    "coverage_map",
    "config_from_dict",
    "config_from_yaml",
    "config_keys",
    "coverage_summary",
    "default_config",
    "episode_columns",
    "evaluate",
    "load_config",
    "knife_edge_loss_db",
    "path_loss_db",
    "pca_variance_curve",
    "read_history",
    "reconstruction_mae_db",
    "set_simd",
    "raster_plugin_loaded",
    "raster_plugin_path",
    "simd_available",
    "simd_kernel",
    "terrain_defaults",
    "terrain_profile",
    "train",
    "train_options",
    "tune_allocator",
    "write_geotiff",
]


def __getattr__(name):
    # uavrelay.experiments (sweeps of training runs on Dask) is imported on
    # first use: it is not needed to train, evaluate or map, and importing it
    # (logging, socket, hashlib) would add to every `import uavrelay`.
    # uavrelay.benchmark (suites, a policy against the oracle) likewise.
    if name in ("experiments", "benchmark"):
        import importlib

        return importlib.import_module("." + name, __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
