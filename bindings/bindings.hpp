// Registration functions of the pybind11 modules uavrelay._core and
// uavrelay._rl, one per C++ header (bindings/<module>/<name>.cpp mirrors
// cpp/include/uavrelay/<module>/<name>.hpp).
#pragma once

#include <pybind11/pybind11.h>

#include "uavrelay/pca/pca.hpp"

namespace uavrelay {
struct CoverageSummary;
}  // namespace uavrelay

namespace uavrelay::bindings {

// {"mean_power_dbm", "total_power_dbm", "covered_fraction", "min_dbm",
// "max_dbm", "threshold_dbm"} (bindings/coverage/coverage.cpp).
pybind11::dict CoverageSummaryDict(const CoverageSummary& summary);

void RegisterError(pybind11::module_& m);
void RegisterFile(pybind11::module_& m);
void RegisterFolderLock(pybind11::module_& m);  // after RegisterError (FolderBusyError)
void RegisterTerrain(pybind11::module_& m);
void RegisterRadio(pybind11::module_& m);
void RegisterCoverage(pybind11::module_& m);
void RegisterPca(pybind11::module_& m);
void RegisterMapCompressor(pybind11::module_& m);
void RegisterPcaAnalysis(pybind11::module_& m);
void RegisterConfig(pybind11::module_& m);
// The env module: RegisterEnv calls the four below (bindings/env/).
void RegisterEnv(pybind11::module_& m);
void RegisterEnvironment(pybind11::module_& m);
void RegisterVectorEnvironment(pybind11::module_& m);
void RegisterOracle(pybind11::module_& m);
void RegisterBaselines(pybind11::module_& m);

// uavrelay.agent_defaults / agent_options / train_options (bindings/config/).
void RegisterAgentOptions(pybind11::module_& m);
void RegisterTrainOptions(pybind11::module_& m);

#ifdef UAVRELAY_WITH_RL
// The agents (uavrelay_rl), bindings/rl/ mirroring cpp/include/uavrelay/rl/.
void RegisterCheckpoint(pybind11::module_& m);
void RegisterTrainer(pybind11::module_& m);  // after RegisterError (TrainingError)
void RegisterTrainedAgent(pybind11::module_& m);
#endif

// A uavrelay.IncrementalPCA (Python) holding a copy of `pca`, for
// MapCompressor.pca (defined in bindings/pca/pca.cpp, which owns that class).
pybind11::object PcaToPython(const IncrementalPCA& pca);

}  // namespace uavrelay::bindings
