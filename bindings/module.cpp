// The pybind11 module uavrelay._core. Thin: numpy in, numpy out; all logic
// lives in the C++ library. Long calls release the GIL.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "uavrelay/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "uavrelay C++ core: terrain, radio model, coverage maps, incremental PCA, environment, "
      "and (with uavrelay_rl) the TD3 / TD3-PCA / E-TD3 agents";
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
#ifdef UAVRELAY_WITH_RL
  m.attr("has_rl") = true;
  uavrelay::bindings::RegisterCheckpoint(m);
  uavrelay::bindings::RegisterTrainer(m);
  uavrelay::bindings::RegisterTrainedAgent(m);
#else
  m.attr("has_rl") = false;  // built with UAVRELAY_BUILD_RL=OFF
#endif
}
