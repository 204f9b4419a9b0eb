// uavrelay._core.baseline_returns and oracle_flight_action: the reference
// policies (baselines.hpp).
#include "uavrelay/env/baselines.hpp"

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
#include "uavrelay/env/oracle.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::dict EpisodeDict(const BaselineEpisode& e) {
  py::dict d;
  d["seed"] = e.seed;
  d["steps"] = e.steps;
  d["return"] = e.episode_return;
  d["mean_r1"] = e.mean_r1;
  d["min_power_dbm"] = e.min_user_power_dbm;
  d["final_uav_xyz"] = PointsArray(e.final_uavs);
  return d;
}

// {policy: {"return", "min_power_dbm", "episodes": [...]}, ..., "oracle": {...}}.
py::dict BaselinesDict(const std::vector<BaselineResult>& results, const OracleResult& best) {
  py::dict out;
  for (const BaselineResult& r : results) {
    py::list episodes;
    for (const BaselineEpisode& e : r.episodes) episodes.append(EpisodeDict(e));
    py::dict d;
    d["return"] = r.mean_return;
    d["min_power_dbm"] = r.mean_min_user_power_dbm;
    d["episodes"] = episodes;
    out[py::str(r.policy)] = d;
  }
  py::dict oracle;
  oracle["uav_xyz"] = PointsArray(best.uavs);
  oracle["min_power_dbm"] = best.power.min_user_power_dbm;
  oracle["hover_reward"] = best.hover_reward;
  out["oracle"] = oracle;
  return out;
}

}  // namespace

void RegisterBaselines(py::module_& m) {
  m.attr("baseline_policies") = py::cast(BaselinePolicies());
  m.def(
      "baseline_returns",
      [](Environment& env, const IntArg& episodes, const IntArg& seed_offset,
         const IntArg& random_seed, const std::vector<std::string>& policies, const IntArg& grid_xy,
         const IntArg& grid_z, const IntArg& refinements) {
        BaselineOptions o;
        o.episodes = episodes.As<int>("episodes");
        o.seed_offset = seed_offset.As<std::uint64_t>("seed_offset");
        o.random_seed = random_seed.As<std::uint64_t>("random_seed");
        o.oracle.grid_xy = grid_xy.As<int>("grid_xy");
        o.oracle.grid_z = grid_z.As<int>("grid_z");
        o.oracle.refinements = refinements.As<int>("refinements");
        std::vector<BaselineResult> results;
        OracleResult best;
        {
          py::gil_scoped_release release;
          for (const std::string& p : policies) results.push_back(RunBaseline(env, p, o));
          best = BestPosition(env, o.oracle);
        }
        return BaselinesDict(results, best);
      },
      py::arg("env"), py::arg("episodes") = 1, py::arg("seed_offset") = 0,
      py::arg("random_seed") = 0,
      py::arg("policies") = std::vector<std::string>{"random", "hover", "oracle_flight"},
      py::arg("grid_xy") = 9, py::arg("grid_z") = 5, py::arg("refinements") = 3,
      "Returns of the random, hover and oracle-flight policies (baselines.hpp) on env.");
  m.def(
      "oracle_flight_action",
      [](const Environment& env, py::handle targets) {
        const std::vector<float> a =
            OracleFlightAction(env, ToPoints(targets, "targets", /*allow_many=*/true));
        py::array_t<float> out(static_cast<py::ssize_t>(a.size()));
        std::copy(a.begin(), a.end(), out.mutable_data());
        return out;
      },
      py::arg("env"), py::arg("targets"),
      "The oracle flight's action towards targets ((3,) or (n, 3)) from env's UAV positions.");
}

}  // namespace uavrelay::bindings
