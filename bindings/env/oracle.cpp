// uavrelay._core.best_position: the scenario oracle (oracle.hpp).
#include "uavrelay/env/oracle.hpp"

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

void RegisterOracle(py::module_& m) {
  m.def(
      "best_position",
      [](const Environment& env, const IntArg& grid_xy, const IntArg& grid_z,
         const IntArg& refinements, const IntArg& sweeps, const std::string& objective,
         const IntArg& num_threads, const std::string& method, py::object users) {
        OracleOptions o;
        o.method = method;
        if (!users.is_none()) o.users = ToPoints(users, "users", /*allow_many=*/true);
        o.grid_xy = grid_xy.As<int>("grid_xy");
        o.grid_z = grid_z.As<int>("grid_z");
        o.refinements = refinements.As<int>("refinements");
        o.sweeps = sweeps.As<int>("sweeps");
        o.objective = objective;
        o.num_threads = num_threads.As<int>("num_threads");
        OracleResult r;
        {
          py::gil_scoped_release release;
          r = BestPosition(env, o);
        }
        py::dict d = PowerDict(r.power);
        d["uav_xyz"] = PointsArray(r.uavs);
        d["objective"] = r.objective;
        d["objective_name"] = objective;
        d["hover_reward"] = r.hover_reward;
        d["evaluations"] = r.evaluations;
        return d;
      },
      py::arg("env"), py::arg("grid_xy") = 9, py::arg("grid_z") = 5, py::arg("refinements") = 3,
      py::arg("sweeps") = 2, py::arg("objective") = "min_power", py::arg("num_threads") = 0,
      py::arg("method") = "sweep", py::arg("users") = py::none(),
      "Grid search (coarse then refined) for the best relay position(s) of env's scenario; "
      "method 'joint' searches pairs of positions for 2 UAVs exhaustively; users ((m, 3)) "
      "replaces the scenario's users.");
}

}  // namespace uavrelay::bindings
