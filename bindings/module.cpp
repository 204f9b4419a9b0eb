// The pybind11 module uavrelay._core. Thin: numpy in, numpy out; all logic
// lives in the C++ library. Long calls release the GIL.
//
// _core holds everything but the agents, and loads neither LibTorch nor
// GDAL: it links libuavrelay.so, which loads the GDAL raster plug-in
// libuavrelay_gdal.so on the first raster call (terrain/raster_backend.hpp);
// the agents are uavrelay._rl (bindings/rl/module.cpp), imported on first
// use (docs/usage.md, "Python modules").
#include <pybind11/pybind11.h>

#include <cstdint>

#include "bindings.hpp"
#include "uavrelay/io/run_folder.hpp"
#include "uavrelay/runtime.hpp"
#include "uavrelay/terrain/raster_backend.hpp"
#include "uavrelay/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "uavrelay C++ core: terrain, radio model, coverage maps, incremental PCA and the "
      "environment (the agents are uavrelay._rl)";
  m.attr("__version__") = uavrelay::kVersion;
  uavrelay::bindings::RegisterError(m);
  uavrelay::bindings::RegisterFile(m);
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
  m.def(
      "_core_symbol_address",
      [] { return reinterpret_cast<std::uintptr_t>(&uavrelay::SimdEnabled); },
      "The address of a core function (uavrelay::SimdEnabled) as this module sees it.");
  m.def(
      "raster_plugin_path", [] { return uavrelay::RasterPluginPath(); },
      "Where the GDAL raster plug-in is loaded from: $UAVRELAY_RASTER_PLUGIN, else "
      "libuavrelay_gdal.so beside libuavrelay.so.");
  m.def(
      "raster_plugin_loaded", [] { return uavrelay::RasterPluginLoaded(); },
      "Whether this process has loaded the raster plug-in (on the first raster call).");
#ifdef UAVRELAY_WITH_RL
  m.attr("has_rl") = true;  // uavrelay._rl was built beside this module
#else
  m.attr("has_rl") = false;  // built with UAVRELAY_BUILD_RL=OFF
#endif
}
