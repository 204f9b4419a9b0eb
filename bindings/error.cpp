// uavrelay::Error -> uavrelay.Error (a RuntimeError subclass), and its
// subclass rl::TrainingError -> uavrelay.TrainingError. TrainingError is
// registered here, in uavrelay._core, so that the name exists before the
// agents' module uavrelay._rl (which throws it) is imported; trainer.hpp
// declares it without LibTorch.
// std::invalid_argument -> ValueError and std::out_of_range -> IndexError are
// pybind11's built-in translations.
#include "uavrelay/error.hpp"

#include "bindings.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterError(py::module_& m) {
  py::register_exception<uavrelay::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<uavrelay::NotFittedError>(m, "NotFittedError", PyExc_ValueError);
  py::register_exception<rl::TrainingError>(m, "TrainingError", m.attr("Error"));
}

}  // namespace uavrelay::bindings
