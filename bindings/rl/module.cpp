// The pybind11 module uavrelay._rl: the agents (libuavrelay_rl.so, LibTorch)
// from Python. Importing it loads LibTorch, so uavrelay imports it on first
// use of the trainer, a trained agent or a checkpoint
// (python/uavrelay/_rl_loader.py).
//
// It shares libuavrelay.so with uavrelay._core: one copy of the core and of
// its process-wide switches (set_simd), and the types it takes and returns
// (Config, Terrain, uavrelay.Error, TrainingError) are the ones
// uavrelay._core registers, which it imports first.
#include <pybind11/pybind11.h>

#include <cstdint>
#include <exception>

#include "bindings.hpp"
#include "uavrelay/rl/trainer.hpp"
#include "uavrelay/runtime.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_rl, m) {
  m.doc() = "uavrelay agents: TD3 / TD3-PCA / E-TD3 training, trained agents, checkpoints";
  const py::module_ core = py::module_::import("uavrelay._core");
  // rl::TrainingError -> the uavrelay.TrainingError class _core made
  // (bindings/error.cpp). Registered after _core's translators, so it is
  // tried before the one of its base class uavrelay::Error. The class lives
  // as long as the process.
  static PyObject* training_error = py::object(core.attr("TrainingError")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const uavrelay::rl::TrainingError& e) {
      PyErr_SetString(training_error, e.what());
    }
  });
  uavrelay::bindings::RegisterCheckpoint(m);
  uavrelay::bindings::RegisterTrainer(m);
  uavrelay::bindings::RegisterTrainedAgent(m);
  m.def(
      "_core_symbol_address",
      [] { return reinterpret_cast<std::uintptr_t>(&uavrelay::SimdEnabled); },
      "The address of a core function (uavrelay::SimdEnabled) as this module sees it: equal to "
      "uavrelay._core._core_symbol_address() when both use one libuavrelay.so.");
}
