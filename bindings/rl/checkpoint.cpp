// uavrelay.checkpoint_info: what a run's checkpoint.bin holds
// (checkpoint.hpp), without building the agent.
#include "uavrelay/rl/checkpoint.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterCheckpoint(py::module_& m) {
  m.def(
      "checkpoint_info",
      [](py::handle run_folder_or_checkpoint) {
        const std::string where =
            py::str(py::module_::import("os").attr("fspath")(run_folder_or_checkpoint));
        std::string path;
        rl::Checkpoint c;
        {
          py::gil_scoped_release release;
          path = rl::ResolveCheckpointPath(where);
          c = rl::LoadCheckpointFile(path);
        }
        py::dict d;
        d["path"] = path;
        d["library_version"] = c.library_version;
        d["algorithm"] = c.algorithm;
        d["seed"] = c.seed;
        d["config_yaml"] = c.config_yaml;
        d["map_shape"] = py::make_tuple(c.shape.map_rows, c.shape.map_cols);
        d["map_channels"] = c.shape.map_channels;
        d["vector_size"] = c.shape.vector_size;
        d["action_size"] = c.shape.action_size;
        d["episodes_done"] = c.episodes_done;
        d["total_steps"] = c.total_steps;
        d["wall_time_s"] = c.wall_time_s;
        return d;
      },
      py::arg("run_folder_or_checkpoint"),
      "The header of a checkpoint (a run folder or a checkpoint file): library_version, "
      "algorithm, seed, config_yaml, shapes, episodes_done, total_steps, wall_time_s, path. "
      "The whole file is read and checked: uavrelay.Error naming the path for a missing, "
      "corrupt, truncated or foreign file.");
}

}  // namespace uavrelay::bindings
