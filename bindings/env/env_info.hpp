// The numpy arrays and info dicts of the environment's bindings
// (bindings/env/*.cpp): points, observations, power terms, scenarios and a
// step's info (env.hpp's StepInfo), with interned keys.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <vector>

#include "uavrelay/env/env.hpp"

namespace uavrelay::bindings {

// (n, 3) and (3,) float64 arrays of points.
pybind11::array PointsArray(const std::vector<Point3>& points);
pybind11::array PointArray(const Point3& p);

// A 1-D array of v, in one allocation (py::array_t(size, data) would wrap
// `data` in an array and then copy that into a second one).
template <typename T>
pybind11::array VecArray(const std::vector<T>& v) {
  pybind11::array_t<T> out(static_cast<pybind11::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return std::move(out);
}

// {"user_power_dbm", "user_server", "backhaul_power_dbm", "r3",
// "min_user_power_dbm", "mean_user_power_dbm"}, added to d.
pybind11::dict PowerDict(const PowerEvaluation& p, pybind11::dict d = pybind11::dict());
// {"bs", "users", "uavs"}.
pybind11::dict ScenarioDict(const Scenario& s);
// A step's info: step, reward terms, power terms, coverage, out_of_bounds, scenario.
pybind11::dict InfoDict(const StepInfo& info);

pybind11::array MapArray(const Observation& obs);
pybind11::array VectorArray(const Observation& obs);

// An action array as float32 values; std::invalid_argument naming `name`.
std::vector<float> ActionVector(pybind11::handle obj, const char* name);

}  // namespace uavrelay::bindings
