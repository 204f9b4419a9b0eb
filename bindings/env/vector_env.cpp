// uavrelay._core.VectorEnvironment: N environments stepped on threads
// (vector_env.hpp), with batched numpy observations.
#include "uavrelay/env/vector_env.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "convert.hpp"
#include "env/env_info.hpp"
#include "int_arg.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::tuple Batched(const VectorEnvironment& v, bool with_rewards) {
  const int n = v.num_envs();
  const auto [rows, cols] = v.env(0).map_shape();
  const int vec = v.env(0).vector_size();
  py::array_t<float> maps({n, rows, cols});
  py::array_t<float> vectors({n, vec});
  py::list infos;
  for (int i = 0; i < n; ++i) {
    const Observation& o = v.observation(i);
    std::copy(o.map.data(), o.map.data() + o.map.size(),
              maps.mutable_data() + static_cast<std::size_t>(i) * rows * cols);
    std::copy(o.vector.begin(), o.vector.end(),
              vectors.mutable_data() + static_cast<std::size_t>(i) * vec);
    py::dict info = InfoDict(v.info(i));
    if (with_rewards && v.truncated()[i]) {
      py::dict final_obs;
      final_obs["map"] = MapArray(v.final_observation(i));
      final_obs["vector"] = VectorArray(v.final_observation(i));
      info["final_observation"] = final_obs;
    }
    infos.append(info);
  }
  if (!with_rewards) return py::make_tuple(maps, vectors, infos);
  py::array_t<bool> terminated(n), truncated(n);
  for (int i = 0; i < n; ++i) {
    terminated.mutable_data()[i] = v.terminated()[i] != 0;
    truncated.mutable_data()[i] = v.truncated()[i] != 0;
  }
  return py::make_tuple(maps, vectors, VecArray(v.rewards()), terminated, truncated, infos);
}

}  // namespace

void RegisterVectorEnvironment(py::module_& m) {
  py::class_<VectorEnvironment>(m, "VectorEnvironment",
                                "N environments stepped in parallel threads (vector_env.hpp).")
      .def(py::init([](const Config& config, const IntArg& num_envs, const IntArg& num_threads) {
             return std::make_unique<VectorEnvironment>(config, num_envs.As<int>("num_envs"),
                                                        num_threads.As<int>("num_threads"));
           }),
           py::arg("config"), py::arg("num_envs"), py::arg("num_threads") = 0)
      .def_property_readonly("num_envs", &VectorEnvironment::num_envs)
      .def_property_readonly("action_size",
                             [](const VectorEnvironment& v) { return v.env(0).action_size(); })
      .def_property_readonly("vector_size",
                             [](const VectorEnvironment& v) { return v.env(0).vector_size(); })
      .def_property_readonly("map_shape",
                             [](const VectorEnvironment& v) {
                               const auto [r, c] = v.env(0).map_shape();
                               return py::make_tuple(r, c);
                             })
      .def(
          "reset",
          [](VectorEnvironment& v, const std::optional<IntArg>& seed_arg) {
            const std::optional<std::uint64_t> seed = OptionalAs<std::uint64_t>(seed_arg, "seed");
            {
              py::gil_scoped_release release;
              v.Reset(seed);
            }
            return Batched(v, /*with_rewards=*/false);
          },
          py::arg("seed") = py::none())
      .def(
          "step",
          [](VectorEnvironment& v, py::handle actions) {
            const std::vector<float> a = ActionVector(actions, "actions");
            {
              py::gil_scoped_release release;
              v.Step(a.data(), a.size());
            }
            return Batched(v, /*with_rewards=*/true);
          },
          py::arg("actions"));
}

}  // namespace uavrelay::bindings
