// uavrelay._core.TrainedAgent: a trained agent loaded from a run folder or
// checkpoint (trained_agent.hpp), its actions on numpy observations, an
// environment in the checkpoint's state, and Evaluate. uavrelay.Agent wraps
// it.
//
// Observations are float32 arrays at the boundary (others are converted):
// a map (rows, cols) and a vector (vector_size,), or a batch (n, rows, cols)
// and (n, vector_size); actions come back as float32 (action_size,) or
// (n, action_size). The exploration noise of act(explore=True) comes from
// the object's own generator (noise_seed; reseed_noise).
#include "uavrelay/rl/trained_agent.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "config/python_value.hpp"
#include "int_arg.hpp"
#include "pca/map_arrays.hpp"
#include "uavrelay/error.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

// The agent, its noise generator, and a mutex: act and evaluate run without
// the GIL, and Td3Agent is not thread-safe.
struct PyTrainedAgent {
  PyTrainedAgent(rl::TrainedAgent a, std::uint64_t noise_seed)
      : agent(std::move(a)), rng(noise_seed) {}
  rl::TrainedAgent agent;
  std::mt19937_64 rng;
  std::mutex mutex;
};

std::string Fspath(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

// Throws std::invalid_argument naming the first non-finite entry.
void RequireFiniteArray(const FloatArray& a, const std::string& name) {
  const float* p = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(p[i])) {
      std::string index;
      py::ssize_t rest = i;
      std::vector<py::ssize_t> idx(a.ndim());
      for (py::ssize_t d = a.ndim() - 1; d >= 0; --d) {
        idx[d] = rest % a.shape(d);
        rest /= a.shape(d);
      }
      for (py::ssize_t d = 0; d < a.ndim(); ++d) index += (d ? ", " : "") + std::to_string(idx[d]);
      throw std::invalid_argument(name + "[" + index + "]: must be finite, got " +
                                  FormatValue(p[i]));
    }
  }
}

py::array Act(PyTrainedAgent& self, py::handle map_in, py::handle vector_in, bool explore) {
  const py::array raw = py::array::ensure(map_in);
  if (!raw) {
    throw std::invalid_argument("obs['map']: must be a numeric array, got " +
                                std::string(py::str(py::type::of(map_in).attr("__name__"))));
  }
  const bool batch = raw.ndim() == 3;
  if (raw.ndim() != 2 && !batch) {
    throw std::invalid_argument(
        "obs['map']: must have shape (rows, cols) or (n, rows, cols), got " + ShapeOf(raw));
  }
  const FloatArray map = ToFloatArray(map_in, "obs['map']", batch ? 3 : 2);
  const FloatArray vector = ToFloatArray(vector_in, "obs['vector']", batch ? 2 : 1);
  RequireFiniteArray(map, "obs['map']");
  RequireFiniteArray(vector, "obs['vector']");
  const int n = batch ? static_cast<int>(map.shape(0)) : 1;
  if (batch && vector.shape(0) != n) {
    throw std::invalid_argument("obs['vector']: a batch of " + std::to_string(n) + " maps needs " +
                                std::to_string(n) + " vectors, got shape " + ShapeOf(vector));
  }
  const int rows = static_cast<int>(map.shape(batch ? 1 : 0));
  const int cols = static_cast<int>(map.shape(batch ? 2 : 1));
  const int vsize = static_cast<int>(vector.shape(batch ? 1 : 0));
  const int a_size = self.agent.shape().action_size;
  std::vector<float> actions(static_cast<std::size_t>(n) * a_size);
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(self.mutex);
    for (int i = 0; i < n; ++i) {
      const std::vector<float> a = self.agent.Act(
          map.data() + static_cast<std::size_t>(i) * rows * cols, rows, cols,
          vector.data() + static_cast<std::size_t>(i) * vsize, vsize, explore, self.rng);
      std::copy(a.begin(), a.end(), actions.begin() + static_cast<std::size_t>(i) * a_size);
    }
  }
  if (!batch) return py::array_t<float>(a_size, actions.data());
  return py::array_t<float>({n, a_size}, actions.data());
}

py::array PointsArray(const std::vector<std::vector<Point3>>& per_episode) {
  const py::ssize_t n = static_cast<py::ssize_t>(per_episode.size());
  const py::ssize_t u = n ? static_cast<py::ssize_t>(per_episode[0].size()) : 0;
  py::array_t<double> out({n, u, py::ssize_t{3}});
  auto r = out.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (py::ssize_t j = 0; j < u && j < static_cast<py::ssize_t>(per_episode[i].size()); ++j) {
      r(i, j, 0) = per_episode[i][j].x;
      r(i, j, 1) = per_episode[i][j].y;
      r(i, j, 2) = per_episode[i][j].z;
    }
  }
  return std::move(out);
}

// {"episodes": {column: array}, "final_uavs": (n, U, 3), "oracle_uavs":
// (n, U, 3), "mean_return", "mean_oracle_fraction", "mean_min_power_gap_db",
// "oracle_flight_fraction", "baselines": {policy: {"return", "min_power_dbm"}}}.
py::dict EvaluationDict(const rl::EvaluationResult& r) {
  const py::ssize_t n = static_cast<py::ssize_t>(r.episodes.size());
  py::array_t<std::uint64_t> seed(n);
  py::array_t<std::int64_t> steps(n);
  std::vector<std::pair<const char*, double rl::EvaluationEpisode::*>> fields = {
      {"return", &rl::EvaluationEpisode::episode_return},
      {"mean_reward", &rl::EvaluationEpisode::mean_reward},
      {"min_user_power_dbm", &rl::EvaluationEpisode::min_user_power_dbm},
      {"mean_user_power_dbm", &rl::EvaluationEpisode::mean_user_power_dbm},
      {"coverage", &rl::EvaluationEpisode::coverage},
      {"final_hover_reward", &rl::EvaluationEpisode::final_hover_reward},
      {"oracle_hover_reward", &rl::EvaluationEpisode::oracle_hover_reward},
      {"oracle_fraction", &rl::EvaluationEpisode::oracle_fraction},
      {"oracle_min_user_power_dbm", &rl::EvaluationEpisode::oracle_min_user_power_dbm},
      {"min_power_gap_db", &rl::EvaluationEpisode::min_power_gap_db},
  };
  py::dict columns;
  std::vector<std::vector<Point3>> final_uavs, oracle_uavs;
  for (py::ssize_t i = 0; i < n; ++i) {
    seed.mutable_data()[i] = r.episodes[i].seed;
    steps.mutable_data()[i] = r.episodes[i].steps;
    final_uavs.push_back(r.episodes[i].final_uavs);
    oracle_uavs.push_back(r.episodes[i].oracle_uavs);
  }
  columns["seed"] = seed;
  columns["steps"] = steps;
  for (const auto& [name, member] : fields) {
    py::array_t<double> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = r.episodes[i].*member;
    columns[name] = a;
  }
  py::dict d;
  d["episodes"] = columns;
  d["final_uavs"] = PointsArray(final_uavs);
  d["oracle_uavs"] = PointsArray(oracle_uavs);
  d["mean_return"] = r.mean_return;
  d["mean_oracle_fraction"] = r.mean_oracle_fraction;
  d["mean_min_power_gap_db"] = r.mean_min_power_gap_db;
  d["oracle_flight_fraction"] = r.oracle_flight_fraction;
  py::dict baselines;
  for (const BaselineResult* b :
       {&r.baselines.random, &r.baselines.hover, &r.baselines.oracle_flight}) {
    if (b->policy.empty()) continue;
    py::dict e;
    e["return"] = b->mean_return;
    e["min_power_dbm"] = b->mean_min_user_power_dbm;
    baselines[py::str(b->policy)] = e;
  }
  d["baselines"] = baselines;
  return d;
}

}  // namespace

void RegisterTrainedAgent(py::module_& m) {
  py::class_<PyTrainedAgent>(m, "TrainedAgent", R"doc(
A trained agent from a run folder or checkpoint file (trained_agent.hpp); see
uavrelay.Agent. TrainedAgent.load(path, noise_seed=0) raises uavrelay.Error
naming the file for a missing, corrupt, truncated or foreign checkpoint.)doc")
      .def_static(
          "load",
          [](py::handle path, const IntArg& noise_seed_arg) {
            const std::uint64_t noise_seed = noise_seed_arg.As<std::uint64_t>("noise_seed");
            const std::string p = Fspath(path);
            py::gil_scoped_release release;
            return std::make_unique<PyTrainedAgent>(rl::TrainedAgent::Load(p), noise_seed);
          },
          py::arg("run_folder_or_checkpoint"), py::arg("noise_seed") = 0)
      .def("act", &Act, py::arg("map"), py::arg("vector"), py::arg("explore") = false,
           "pi(obs) as float32 (action_size,), or (n, action_size) for a batch; explore adds "
           "the checkpoint's exploration noise. ValueError for shapes other than the "
           "agent's (naming both) or non-finite values.")
      .def(
          "reseed_noise",
          [](PyTrainedAgent& self, const IntArg& seed_arg) {
            const std::uint64_t seed = seed_arg.As<std::uint64_t>("seed");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(self.mutex);
            self.rng.seed(seed);
          },
          py::arg("seed"), "Restart the exploration-noise generator of act(explore=True).")
      .def(
          "make_environment",
          [](const PyTrainedAgent& self) {
            py::gil_scoped_release release;
            return self.agent.MakeEnvironment();
          },
          "A uavrelay._core.Environment of the run's configuration in the checkpoint's "
          "state (its PCA basis).")
      .def(
          "evaluate",
          [](PyTrainedAgent& self, const IntArg& episodes, bool oracle, bool explore,
             const IntArg& seed_offset, bool baselines) {
            rl::EvaluationOptions o;
            o.baselines = baselines;
            o.episodes = episodes.As<int>("episodes");
            o.oracle = oracle;
            o.explore = explore;
            o.seed_offset = seed_offset.As<std::uint64_t>("seed_offset");
            rl::EvaluationResult r;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(self.mutex);
              r = rl::Evaluate(self.agent, o);
            }
            return EvaluationDict(r);
          },
          py::arg("episodes") = 10, py::arg("oracle") = true, py::arg("explore") = false,
          py::arg("seed_offset") = 0, py::arg("baselines") = true,
          "Episodes of the policy (evaluation seeds of the run); a dict of per-episode columns, "
          "final and oracle UAV positions and the means.")
      .def_property_readonly(
          "config", [](const PyTrainedAgent& self) { return self.agent.config(); },
          "The run's resolved configuration (a copy).")
      .def_property_readonly(
          "agent_options",
          [](const PyTrainedAgent& self) {
            return py::dict(ToPython(AgentOptionsToValue(self.agent.agent_options())));
          })
      .def_property_readonly("algorithm",
                             [](const PyTrainedAgent& self) { return self.agent.algorithm(); })
      .def_property_readonly("seed", [](const PyTrainedAgent& self) { return self.agent.seed(); })
      .def_property_readonly(
          "episodes_trained",
          [](const PyTrainedAgent& self) { return self.agent.episodes_trained(); })
      .def_property_readonly("source",
                             [](const PyTrainedAgent& self) { return self.agent.source(); })
      .def_property_readonly("map_shape",
                             [](const PyTrainedAgent& self) {
                               return py::make_tuple(self.agent.shape().map_rows,
                                                     self.agent.shape().map_cols);
                             })
      .def_property_readonly(
          "map_channels",
          [](const PyTrainedAgent& self) { return self.agent.shape().map_channels; })
      .def_property_readonly(
          "vector_size", [](const PyTrainedAgent& self) { return self.agent.shape().vector_size; })
      .def_property_readonly(
          "action_size", [](const PyTrainedAgent& self) { return self.agent.shape().action_size; });

  m.def(
      "evaluation_seed",
      [](const IntArg& run_seed, const IntArg& episode_index) {
        return rl::EvaluationSeed(run_seed.As<std::uint64_t>("run_seed"),
                                  episode_index.As<std::int64_t>("episode_index"));
      },
      py::arg("run_seed"), py::arg("episode_index"),
      "The Reset seed of evaluation episode episode_index of a run seed (stream 104).");
}

}  // namespace uavrelay::bindings
