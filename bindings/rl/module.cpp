// The pybind11 module uavrelay._rl: the agents (uavrelay_rl, LibTorch) from
// Python. Importing it loads LibTorch, so uavrelay imports it on first use of
// the trainer, a trained agent or a checkpoint (python/uavrelay/_lazy.py).
//
// It links its own copy of the core library, so the core's process-wide
// switches live twice: set_simd (the coverage kernels of the environments the
// trainer builds) is applied to both by uavrelay.set_simd. The types it takes
// and returns (Config, Terrain, uavrelay.Error, TrainingError) are the ones
// uavrelay._core registers, which it imports first.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "uavrelay/runtime.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_rl, m) {
  m.doc() = "uavrelay agents: TD3 / TD3-PCA / E-TD3 training, trained agents, checkpoints";
  py::module_::import("uavrelay._core");
  uavrelay::bindings::RegisterCheckpoint(m);
  uavrelay::bindings::RegisterTrainer(m);
  uavrelay::bindings::RegisterTrainedAgent(m);
  m.def(
      "set_simd",
      [](bool enabled) {
        const bool before = uavrelay::SimdEnabled();
        uavrelay::SetSimdEnabled(enabled);
        return before;
      },
      py::arg("enabled"), "uavrelay.set_simd for this module's copy of the core.");
  m.def(
      "simd_kernel", [] { return std::string(uavrelay::SimdKernel()); },
      "The coverage kernel this module's environments use.");
}
