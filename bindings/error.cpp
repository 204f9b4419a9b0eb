// uavrelay::Error -> uavrelay.Error (a RuntimeError subclass).
// std::invalid_argument -> ValueError and std::out_of_range -> IndexError are
// pybind11's built-in translations.
#include "uavrelay/error.hpp"

#include "bindings.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterError(py::module_& m) {
  py::register_exception<uavrelay::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<uavrelay::NotFittedError>(m, "NotFittedError", PyExc_ValueError);
}

}  // namespace uavrelay::bindings
