// uavrelay::Error -> uavrelay.Error (a RuntimeError subclass), and the
// Python class uavrelay.TrainingError (a subclass of it) of the agents'
// rl::TrainingError. The class is made here, in uavrelay._core, so that the
// name exists before the agents' module uavrelay._rl (which throws it) is
// imported; _rl translates the C++ exception into it (bindings/rl/module.cpp),
// so _core includes no agent header.
// std::invalid_argument -> ValueError and std::out_of_range -> IndexError are
// pybind11's built-in translations.
#include "uavrelay/error.hpp"

#include "bindings.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterError(py::module_& m) {
  py::register_exception<uavrelay::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<uavrelay::NotFittedError>(m, "NotFittedError", PyExc_ValueError);
  PyObject* training_error =
      PyErr_NewException("uavrelay._core.TrainingError", m.attr("Error").ptr(), nullptr);
  if (training_error == nullptr) throw py::error_already_set();
  m.attr("TrainingError") = py::reinterpret_steal<py::object>(training_error);
}

}  // namespace uavrelay::bindings
