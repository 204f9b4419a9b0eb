// The environment's arrays and info dicts (env_info.hpp).
#include "env/env_info.hpp"

#include <pybind11/numpy.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

// The keys of the info dicts, interned once (convert.hpp's InternKey): a
// step's info has about 30 of them.
struct InfoKeys {
  py::handle step, reward, r1, r2, r3, penalty, total, user_power_dbm, user_server,
      backhaul_power_dbm, min_user_power_dbm, mean_user_power_dbm, coverage, out_of_bounds,
      scenario, bs, users, uavs, observed_users, separation_blocked, hint_seconds;
};

const InfoKeys& Keys() {
  static const InfoKeys keys{InternKey("step"),
                             InternKey("reward"),
                             InternKey("r1"),
                             InternKey("r2"),
                             InternKey("r3"),
                             InternKey("penalty"),
                             InternKey("total"),
                             InternKey("user_power_dbm"),
                             InternKey("user_server"),
                             InternKey("backhaul_power_dbm"),
                             InternKey("min_user_power_dbm"),
                             InternKey("mean_user_power_dbm"),
                             InternKey("coverage"),
                             InternKey("out_of_bounds"),
                             InternKey("scenario"),
                             InternKey("bs"),
                             InternKey("users"),
                             InternKey("uavs"),
                             InternKey("observed_users"),
                             InternKey("separation_blocked"),
                             InternKey("hint_seconds")};
  return keys;
}

}  // namespace

py::array PointsArray(const std::vector<Point3>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto r = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    r(i, 0) = points[i].x;
    r(i, 1) = points[i].y;
    r(i, 2) = points[i].z;
  }
  return std::move(out);
}

py::array PointArray(const Point3& p) {
  py::array_t<double> out(3);
  out.mutable_data()[0] = p.x;
  out.mutable_data()[1] = p.y;
  out.mutable_data()[2] = p.z;
  return std::move(out);
}

py::dict PowerDict(const PowerEvaluation& p, py::dict d) {
  const InfoKeys& k = Keys();
  SetKey(d, k.user_power_dbm, VecArray(p.user_power_dbm));
  SetKey(d, k.user_server, VecArray(p.user_server));
  SetKey(d, k.backhaul_power_dbm, VecArray(p.backhaul_power_dbm));
  SetKey(d, k.r3, py::float_(p.r3));
  SetKey(d, k.min_user_power_dbm, py::float_(p.min_user_power_dbm));
  SetKey(d, k.mean_user_power_dbm, py::float_(p.mean_user_power_dbm));
  return d;
}

py::dict ScenarioDict(const Scenario& s) {
  const InfoKeys& k = Keys();
  py::dict d;
  SetKey(d, k.bs, PointArray(s.bs));
  SetKey(d, k.users, PointsArray(s.users));
  SetKey(d, k.uavs, PointsArray(s.uavs));
  SetKey(d, k.observed_users, PointsArray(s.observed_users));
  return d;
}

py::dict InfoDict(const StepInfo& info) {
  const InfoKeys& k = Keys();
  py::dict d;
  SetKey(d, k.step, py::int_(info.step));
  py::dict reward;
  SetKey(reward, k.r1, py::float_(info.reward.r1));
  SetKey(reward, k.r2, py::float_(info.reward.r2));
  SetKey(reward, k.r3, py::float_(info.reward.r3));
  SetKey(reward, k.penalty, py::float_(info.reward.penalty));
  SetKey(reward, k.total, py::float_(info.reward.total));
  SetKey(d, k.reward, reward);
  PowerDict(info.power, d);
  SetKey(d, k.coverage, CoverageSummaryDict(info.coverage));
  SetKey(d, k.out_of_bounds, py::bool_(info.out_of_bounds));
  SetKey(d, k.separation_blocked, py::bool_(info.separation_blocked));
  SetKey(d, k.hint_seconds, py::float_(info.hint_seconds));
  SetKey(d, k.scenario, ScenarioDict(info.scenario));
  return d;
}

py::array MapArray(const Observation& obs) { return ToNumpy(obs.map); }
py::array VectorArray(const Observation& obs) { return VecArray(obs.vector); }

std::vector<float> ActionVector(py::handle obj, const char* name) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(name) + ": must be a numeric array");
  return std::vector<float>(a.data(), a.data() + a.size());
}

}  // namespace uavrelay::bindings
