// numpy <-> coverage maps for the MapCompressor and PCA-analysis bindings:
// float32 or float64 arrays in (converted at the boundary), float32 out.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/pca/pca.hpp"

namespace uavrelay::bindings {

using FloatArray = pybind11::array_t<float, pybind11::array::c_style>;

inline std::string ShapeOf(const pybind11::array& a) {
  std::string s = "(";
  for (pybind11::ssize_t d = 0; d < a.ndim(); ++d) {
    s += (d ? ", " : "") + std::to_string(a.shape(d));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A C-contiguous float32 view (or converted copy) of a numeric array with
// `ndim` dimensions; throws std::invalid_argument naming `name`.
inline FloatArray ToFloatArray(pybind11::handle obj, const std::string& name, int ndim) {
  namespace py = pybind11;
  py::array raw = py::array::ensure(obj);
  if (!raw) {
    throw std::invalid_argument(name + ": must be a numeric array, got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw std::invalid_argument(name + ": must be numeric, got dtype " +
                                std::string(py::str(raw.dtype())));
  }
  if (raw.ndim() != ndim) {
    throw std::invalid_argument(name + ": must be a " + std::to_string(ndim) +
                                "-D array, got shape " + ShapeOf(raw));
  }
  return py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(raw);
}

inline Eigen::Map<const RowMatrixXf> AsMatrix(const FloatArray& a) {
  return {a.data(), a.shape(0), a.shape(1)};
}

// Maps from an (n, G, G) array or a sequence of 2-D arrays (copied).
inline std::vector<RowMatrixXf> ToMapList(pybind11::handle obj, const std::string& name) {
  namespace py = pybind11;
  std::vector<RowMatrixXf> maps;
  if (py::isinstance<py::array>(obj)) {
    const FloatArray a = ToFloatArray(obj, name, 3);
    maps.reserve(a.shape(0));
    const std::size_t cells = static_cast<std::size_t>(a.shape(1)) * a.shape(2);
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      maps.emplace_back(
          Eigen::Map<const RowMatrixXf>(a.data() + i * cells, a.shape(1), a.shape(2)));
    }
    return maps;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj)) {
    throw std::invalid_argument(name +
                                ": must be an (n, G, G) array or a list of (G, G) "
                                "arrays, got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  maps.reserve(seq.size());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const FloatArray a = ToFloatArray(seq[i], name + "[" + std::to_string(i) + "]", 2);
    maps.emplace_back(AsMatrix(a));
  }
  return maps;
}

// A float32 numpy copy of a row-major float matrix.
inline pybind11::array_t<float> ToFloatNumpy(const RowMatrixXf& m) {
  pybind11::array_t<float> out(
      {static_cast<pybind11::ssize_t>(m.rows()), static_cast<pybind11::ssize_t>(m.cols())});
  std::copy(m.data(), m.data() + m.size(), out.mutable_data());
  return out;
}

}  // namespace uavrelay::bindings
