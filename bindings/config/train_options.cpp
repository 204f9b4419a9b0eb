// uavrelay.train_options: the training schedule of a configuration's
// `train:` section (train_options.hpp) as a dict, from the visitor over its
// field list (TrainOptionsToValue).
#include "uavrelay/config/train_options.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "python_value.hpp"
#include "uavrelay/config/config.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::dict TrainOptionsDict(const TrainOptions& o) {
  return py::dict(ToPython(TrainOptionsToValue(o)));
}

}  // namespace

void RegisterTrainOptions(py::module_& m) {
  m.def(
      "train_options",
      [](const Config& config) {
        const auto it = config.extra_sections.find("train");
        const std::string text = it == config.extra_sections.end() ? "" : it->second;
        return TrainOptionsDict(TrainOptionsFromYaml(text));
      },
      py::arg("config"),
      "The training schedule (train.episodes, eval_every, eval_episodes, checkpoint_every) and "
      "train.tune_allocator of "
      "config, validated; ValueError naming the key.");
}

}  // namespace uavrelay::bindings
