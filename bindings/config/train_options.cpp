// uavrelay.train_options: the training schedule of a configuration's
// `train:` section (train_options.hpp) as a dict.
#include "uavrelay/config/train_options.hpp"

#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "uavrelay/config/config.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

py::dict TrainOptionsDict(const rl::TrainOptions& o) {
  py::dict d;
  d["episodes"] = o.episodes;
  d["eval_every"] = o.eval_every;
  d["eval_episodes"] = o.eval_episodes;
  d["checkpoint_every"] = o.checkpoint_every;
  d["tune_allocator"] = o.tune_allocator;
  for (const std::string& key : rl::TrainOptionKeys()) {
    if (!d.contains(key)) {
      throw std::logic_error("TrainOptionsDict: field '" + key + "' is not converted");
    }
  }
  return d;
}

void RegisterTrainOptions(py::module_& m) {
  m.def(
      "train_options",
      [](const Config& config) {
        const auto it = config.extra_sections.find("train");
        const std::string text = it == config.extra_sections.end() ? "" : it->second;
        return TrainOptionsDict(rl::TrainOptionsFromYaml(text));
      },
      py::arg("config"),
      "The training schedule (train.episodes, eval_every, eval_episodes, checkpoint_every) and "
      "train.tune_allocator of "
      "config, validated; ValueError naming the key.");
}

}  // namespace uavrelay::bindings
