// numpy / sequence <-> C++ conversions shared by the binding files.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/geometry.hpp"

namespace uavrelay::bindings {

// (n, 3) points from a sequence of 3 numbers, an array of shape (3,) or an
// array of shape (n, 3). Throws std::invalid_argument naming `name`.
inline std::vector<Point3> ToPoints(pybind11::handle obj, const std::string& name,
                                    bool allow_many) {
  namespace py = pybind11;
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) {
    throw std::invalid_argument(name + ": must be numbers (x, y, z) in metres, got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  const bool single = a.ndim() == 1 && a.shape(0) == 3;
  const bool many = a.ndim() == 2 && a.shape(1) == 3 && a.shape(0) >= 1;
  if (!single && !(allow_many && many)) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) {
      shape += (d ? ", " : "") + std::to_string(a.shape(d));
    }
    shape += a.ndim() == 1 ? ",)" : ")";
    throw std::invalid_argument(name + ": must have shape (3,)" +
                                std::string(allow_many ? " or (n, 3)" : "") + ", got " + shape);
  }
  std::vector<Point3> out(single ? 1 : a.shape(0));
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k] = {a.data()[3 * k], a.data()[3 * k + 1], a.data()[3 * k + 2]};
  }
  return out;
}

inline Point3 ToPoint(pybind11::handle obj, const std::string& name) {
  return ToPoints(obj, name, /*allow_many=*/false)[0];
}

}  // namespace uavrelay::bindings
