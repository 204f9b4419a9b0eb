// uavrelay._core.Environment: numpy observations and dict infos over the
// C++ environment (env.hpp); RegisterEnv registers the whole env module.
#include "uavrelay/env/env.hpp"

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

void RegisterEnvironment(py::module_& m) {
  py::class_<Environment>(m, "Environment",
                          "The C++ relay environment (env.hpp); see uavrelay.UavRelayEnv.")
      .def(py::init<const Config&>(), py::arg("config"))
      .def(
          "reset",
          [](Environment& e, const std::optional<IntArg>& seed_arg, py::handle start) {
            const std::optional<std::uint64_t> seed = OptionalAs<std::uint64_t>(seed_arg, "seed");
            if (start.is_none()) {
              py::gil_scoped_release release;
              e.Reset(seed);
            } else {
              const std::vector<Point3> points = ToPoints(start, "start", /*allow_many=*/true);
              py::gil_scoped_release release;
              e.Reset(seed, points);
            }
            return py::make_tuple(MapArray(e.observation()), VectorArray(e.observation()),
                                  InfoDict(e.info()));
          },
          py::arg("seed") = py::none(), py::arg("start") = py::none(),
          "Starts an episode; start ((3,) or (n, 3)) places the UAVs instead of env.uavs.start.")
      .def(
          "step",
          [](Environment& e, py::handle action) {
            const std::vector<float> a = ActionVector(action, "action");
            double reward;
            bool terminated, truncated;
            {
              py::gil_scoped_release release;
              const Environment::StepResult r = e.Step(a.data(), static_cast<int>(a.size()));
              reward = r.reward;
              terminated = r.terminated;
              truncated = r.truncated;
            }
            return py::make_tuple(MapArray(e.observation()), VectorArray(e.observation()), reward,
                                  terminated, truncated, InfoDict(e.info()));
          },
          py::arg("action"))
      .def_property_readonly("action_size", &Environment::action_size)
      .def_property_readonly("map_shape",
                             [](const Environment& e) {
                               const auto [r, c] = e.map_shape();
                               return py::make_tuple(r, c);
                             })
      .def_property_readonly("map_channels", &Environment::map_channels,
                             "Channels stacked along the map's rows (env.observation.channels).")
      .def_property_readonly("terrain_index", &Environment::terrain_index,
                             "The pool member the current scenario uses (env.terrain.pool_size).")
      .def_property_readonly("terrain_pool_size", &Environment::terrain_pool_size)
      .def_property_readonly("vector_size", &Environment::vector_size)
      .def_property_readonly("num_uavs", &Environment::num_uavs)
      .def_property_readonly("needs_reset", &Environment::needs_reset)
      .def_property_readonly("terrain", &Environment::terrain,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("radio", &Environment::radio,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("config", &Environment::config, py::return_value_policy::copy)
      .def_property_readonly("scenario",
                             [](const Environment& e) { return ScenarioDict(e.scenario()); })
      .def_property_readonly("info", [](const Environment& e) { return InfoDict(e.info()); })
      .def_property_readonly("coverage_map",
                             [](const Environment& e) {
                               const int g = e.terrain().cells();
                               py::array_t<float> out({g, g});
                               std::copy(e.coverage_map().begin(), e.coverage_map().end(),
                                         out.mutable_data());
                               return out;
                             })
      .def(
          "evaluate_power",
          [](const Environment& e, py::handle uavs, py::object users) {
            const std::vector<Point3> at = ToPoints(uavs, "uav_xyz", /*allow_many=*/true);
            if (users.is_none()) return PowerDict(e.EvaluatePower(at));
            return PowerDict(e.EvaluatePower(at, ToPoints(users, "users", /*allow_many=*/true)));
          },
          py::arg("uav_xyz"), py::arg("users") = py::none(),
          "Power terms for UAVs at uav_xyz ((3,) or (n, 3)), no state change; users ((m, 3)) "
          "replaces the scenario's users.");
}

void RegisterEnv(py::module_& m) {
  RegisterEnvironment(m);
  RegisterVectorEnvironment(m);
  RegisterOracle(m);
  RegisterBaselines(m);
}

}  // namespace uavrelay::bindings
