// The pybind11 module uavrelay._core. Thin: numpy in, numpy out; all logic
// lives in the C++ library. Long calls release the GIL.
//
// _core holds everything but the agents, and loads neither LibTorch nor
// GDAL: the agents are uavrelay._rl (bindings/rl/module.cpp), imported on
// first use, and GeoTIFF / DEM access goes through libuavrelay_gdal.so
// (bindings/terrain/gdal_entry.cpp), loaded on first use (docs/usage.md,
// "Python modules").
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "uavrelay/io/run_folder.hpp"
#include "uavrelay/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "uavrelay C++ core: terrain, radio model, coverage maps, incremental PCA and the "
      "environment (the agents are uavrelay._rl)";
  m.attr("__version__") = uavrelay::kVersion;
  uavrelay::bindings::RegisterError(m);
  uavrelay::bindings::RegisterFolderLock(m);
  uavrelay::bindings::RegisterTerrain(m);
  uavrelay::bindings::RegisterRadio(m);
  uavrelay::bindings::RegisterCoverage(m);
  uavrelay::bindings::RegisterPca(m);
  uavrelay::bindings::RegisterMapCompressor(m);
  uavrelay::bindings::RegisterPcaAnalysis(m);
  uavrelay::bindings::RegisterConfig(m);
  uavrelay::bindings::RegisterAgentOptions(m);
  uavrelay::bindings::RegisterTrainOptions(m);
  uavrelay::bindings::RegisterEnv(m);
  // The run folder's file names and episodes.csv's columns (io/run_folder.hpp).
  m.attr("CHECKPOINT_FILE") = uavrelay::kCheckpointFile;
  m.attr("EPISODES_FILE") = uavrelay::kEpisodesFile;
  m.attr("RUN_FILE") = uavrelay::kRunFile;
  pybind11::list columns;
  for (const std::string& c : uavrelay::EpisodeCsvColumns()) columns.append(c);
  m.attr("EPISODE_COLUMNS") = pybind11::tuple(columns);
#ifdef UAVRELAY_WITH_RL
  m.attr("has_rl") = true;  // uavrelay._rl was built beside this module
#else
  m.attr("has_rl") = false;  // built with UAVRELAY_BUILD_RL=OFF
#endif
}
