// uavrelay._rl.Trainer: the training loop of trainer.hpp from Python
// (uavrelay.train wraps it), and the allocator tuning it applies
// (tune_allocator, allocator_tuned: rl/runtime.hpp).
//
// Trainer(...) and run() release the GIL while C++ works. Callbacks from the
// training thread re-acquire it:
//   should_stop  before every environment step: PyErr_CheckSignals(), so
//                Ctrl-C (a KeyboardInterrupt raised by Python's handler)
//                ends Run at that step boundary without writing; the last
//                checkpoint stays intact, and run() re-raises the
//                exception once Run has returned;
//   progress     the trainer's progress text, written to Python's current
//                sys.stderr and flushed; progress_is_terminal is
//                sys.stderr.isatty();
//   on_episode   an optional Python callable given each record as a dict.
// A Python exception raised in a callback (a failed write, the on_episode
// callable) stops Run the same way and is re-raised by run(). One
// Trainer is not to be used from two Python threads at once.
#include "uavrelay/rl/trainer.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "config/python_value.hpp"
#include "int_arg.hpp"
#include "uavrelay/io/run_folder.hpp"
#include "uavrelay/rl/runtime.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

// What the callbacks share with the binding; lives as long as the Trainer.
struct CallbackState {
  py::object on_episode;  // None or a callable
  // The first Python exception raised in a callback; Run stops after it.
  std::optional<py::error_already_set> error;
  // Environment steps of the episode in progress (should_stop calls that
  // let a step run since the last record), for "stopped at step k".
  std::int64_t steps_in_episode = 0;
  std::int64_t signal_checks = 0;
  // The trainer's warnings (a stale run-folder lock taken over), given to
  // Python's warnings by uavrelay.train.
  std::vector<std::string> warnings;
};

struct PyTrainer {
  std::shared_ptr<CallbackState> state;
  std::unique_ptr<rl::Trainer> trainer;
  std::string algorithm;
  std::string out_dir;
  bool completed = false;
  bool interrupted = false;
  // run() is in progress (in this or another Python thread): the history
  // is being appended to, and a second run() would race with the first.
  std::atomic<bool> running{false};
};

void RequireIdle(const PyTrainer& t, const char* what) {
  if (t.running) {
    throw std::runtime_error(std::string("Trainer.") + what +
                             ": run() is in progress in another thread; follow it with "
                             "on_episode, or read it when run() has returned");
  }
}

rl::ProgressMode ParseProgress(const std::string& mode) {
  if (mode == "auto") return rl::ProgressMode::kAuto;
  if (mode == "bar") return rl::ProgressMode::kBar;
  if (mode == "lines") return rl::ProgressMode::kLines;
  if (mode == "none") return rl::ProgressMode::kNone;
  throw std::invalid_argument("progress: must be one of auto, bar, lines, none, got '" + mode +
                              "'");
}

bool StderrIsTerminal() {
  try {
    py::object err = py::module_::import("sys").attr("stderr");
    if (err.is_none() || !py::hasattr(err, "isatty")) return false;
    return err.attr("isatty")().cast<bool>();
  } catch (const py::error_already_set&) {
    return false;  // a closed or replaced stream is not a terminal
  }
}

// A record as {column: value}; the counts (episode, steps, updates,
// total_steps) as ints, the rest as floats.
py::dict RecordDict(const rl::EpisodeRecord& record) {
  const std::vector<std::string>& columns = EpisodeCsvColumns();
  const std::vector<double> values = rl::EpisodeValues(record);
  py::dict d;
  for (std::size_t i = 0; i < columns.size() && i < values.size(); ++i) {
    const std::string& c = columns[i];
    if (IsEpisodeCountColumn(c)) {
      d[py::str(c)] = static_cast<std::int64_t>(values[i]);
    } else {
      d[py::str(c)] = values[i];
    }
  }
  return d;
}

// {column: float64 array} of the history, in EpisodeCsvColumns order.
py::dict HistoryColumns(const std::vector<rl::EpisodeRecord>& history) {
  const std::vector<std::string>& columns = EpisodeCsvColumns();
  const py::ssize_t n = static_cast<py::ssize_t>(history.size());
  std::vector<py::array_t<double>> arrays;
  arrays.reserve(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) arrays.emplace_back(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const std::vector<double> values = rl::EpisodeValues(history[i]);
    for (std::size_t c = 0; c < columns.size() && c < values.size(); ++c) {
      arrays[c].mutable_data()[i] = values[c];
    }
  }
  py::dict d;
  for (std::size_t c = 0; c < columns.size(); ++c) d[py::str(columns[c])] = arrays[c];
  return d;
}

// Calls f with the GIL held; the first Python exception is kept in
// state->error (Run then stops at the next step boundary).
template <typename F>
void Guarded(CallbackState* state, F&& f) {
  py::gil_scoped_acquire gil;
  try {
    f();
  } catch (py::error_already_set& e) {
    if (!state->error) state->error = std::move(e);
  }
}

std::unique_ptr<PyTrainer> MakeTrainer(const Config& config_in, const std::string& algorithm,
                                       const std::optional<IntArg>& seed,
                                       const std::optional<IntArg>& episodes,
                                       const std::string& out, bool resume,
                                       const std::string& progress, py::object on_episode,
                                       bool check_signals, const std::string& init) {
  if (!on_episode.is_none() && !PyCallable_Check(on_episode.ptr())) {
    throw py::type_error("on_episode: must be a callable or None, got " +
                         std::string(py::str(py::type::of(on_episode).attr("__name__"))));
  }
  auto state = std::make_shared<CallbackState>();
  state->on_episode = std::move(on_episode);

  rl::RunOptions options;
  options.algorithm = algorithm;
  options.seed = OptionalAs<std::uint64_t>(seed, "seed");
  options.episodes = OptionalAs<std::int64_t>(episodes, "episodes");
  options.out_dir = out;
  options.resume = resume;
  options.init_from = init;
  options.progress = ParseProgress(progress);
  options.progress_is_terminal = StderrIsTerminal();
  std::shared_ptr<CallbackState> s = state;
  options.progress_writer = [s](const std::string& text) {
    Guarded(s.get(), [&] {
      py::object err = py::module_::import("sys").attr("stderr");
      if (err.is_none()) return;  // pythonw, or closed by the application
      err.attr("write")(py::str(text));
      err.attr("flush")();
    });
  };
  // Without check_signals there is no per-step callback at all (Ctrl-C is
  // then seen only after Run returns); the cost of the check is measured
  // against this (docs/training.md).
  if (check_signals) {
    options.should_stop = [s]() {
      py::gil_scoped_acquire gil;
      if (s->error) return true;
      ++s->signal_checks;
      if (PyErr_CheckSignals() != 0) {
        s->error = py::error_already_set();  // fetches and clears the exception
        return true;
      }
      ++s->steps_in_episode;
      return false;
    };
  }
  // Called in the constructor, GIL released: only C++ data.
  options.on_warning = [s](const std::string& text) { s->warnings.push_back(text); };
  options.on_episode = [s](const rl::EpisodeRecord& record) {
    Guarded(s.get(), [&] {
      s->steps_in_episode = 0;
      if (!s->on_episode.is_none() && !s->error) s->on_episode(RecordDict(record));
    });
  };

  const Config config = config_in;  // a copy: the Python object may change meanwhile
  auto result = std::make_unique<PyTrainer>();
  result->state = state;
  result->algorithm = algorithm;
  result->out_dir = out;
  {
    py::gil_scoped_release release;
    result->trainer = std::make_unique<rl::Trainer>(config, std::move(options));
  }
  return result;
}

bool Run(PyTrainer& self) {
  if (self.running.exchange(true)) {
    throw std::runtime_error("Trainer.run: already running in another thread");
  }
  CallbackState& s = *self.state;
  s.error.reset();
  s.steps_in_episode = 0;
  bool done = false;
  try {
    py::gil_scoped_release release;
    done = self.trainer->Run();
  } catch (...) {
    self.running = false;
    throw;
  }
  self.running = false;
  self.completed = done;
  if (s.error) {
    self.interrupted = true;
    py::error_already_set e = std::move(*s.error);
    s.error.reset();
    throw e;  // pybind11 restores the original Python exception
  }
  return done;
}

}  // namespace

void RegisterTrainer(py::module_& m) {
  // rl::TrainingError is translated by uavrelay._core (bindings/error.cpp).
  m.def("tune_allocator", &rl::TuneAllocator,
        "Tune the process's allocators for the agents' updates, once (glibc malloc's\n"
        "thresholds and a caching CPU allocator for LibTorch: updates about 10% faster at\n"
        "16 x 16 maps and 3x at 64 x 64, for up to 1 GiB of freed heap kept); returns\n"
        "whether they are tuned. Does nothing with UAVRELAY_MALLOC=default. A Trainer does\n"
        "it unless train.tune_allocator is false.");
  m.def("allocator_tuned", &rl::AllocatorTuned,
        "Whether tune_allocator (or a Trainer) has tuned this process's allocators.");

  py::class_<PyTrainer>(m, "Trainer", R"doc(
The C++ training loop (trainer.hpp): environment, replay memory, TD3 /
TD3-PCA / E-TD3 updates, evaluation, run folder, checkpoints and resume.
Trainer(config, algorithm="etd3", seed=None, episodes=None, out="",
resume=False, progress="auto", on_episode=None, check_signals=True, init="")
resolves the configuration (ValueError naming the key) and, with resume,
loads out/checkpoint.bin (uavrelay.Error naming the file); init (a run
folder or checkpoint) starts a new run from that run's networks
(RunOptions::init_from). run() trains with
the GIL released; Ctrl-C stops it at a step boundary and raises
KeyboardInterrupt, the last checkpoint intact. See uavrelay.train.)doc")
      .def(py::init(&MakeTrainer), py::arg("config"), py::arg("algorithm") = "etd3",
           py::arg("seed") = py::none(), py::arg("episodes") = py::none(), py::arg("out") = "",
           py::arg("resume") = false, py::arg("progress") = "auto",
           py::arg("on_episode") = py::none(), py::arg("check_signals") = true,
           py::arg("init") = "")
      .def("run", &Run,
           "Train up to train.episodes episodes in all; True when done. Raises "
           "uavrelay.TrainingError on a numerical fault, or the exception of a signal "
           "handler (KeyboardInterrupt) after stopping at a step boundary.")
      .def(
          "close",
          [](PyTrainer& t) {
            RequireIdle(t, "close");
            t.trainer->Close();
          },
          "Release the run folder's lock (out/.lock); run() on an unfinished run then "
          "raises uavrelay.Error.")
      .def_property_readonly(
          "warnings", [](const PyTrainer& t) { return t.state->warnings; },
          "The trainer's warnings so far (a stale run-folder lock taken over).")
      .def_property_readonly(
          "history",
          [](const PyTrainer& t) {
            RequireIdle(t, "history");
            return HistoryColumns(t.trainer->history());
          },
          "{column: float64 array} per training episode (uavrelay.EPISODE_COLUMNS order).")
      .def_property_readonly("episodes_done",
                             [](const PyTrainer& t) { return t.trainer->episodes_done(); })
      .def_property_readonly("total_steps",
                             [](const PyTrainer& t) { return t.trainer->total_steps(); })
      .def_property_readonly(
          "steps_in_episode", [](const PyTrainer& t) { return t.state->steps_in_episode; },
          "Environment steps of the unfinished episode (after an interruption).")
      .def_property_readonly(
          "signal_checks", [](const PyTrainer& t) { return t.state->signal_checks; },
          "How many times run() checked for signals (once per environment step).")
      .def_property_readonly("completed", [](const PyTrainer& t) { return t.completed; })
      .def_property_readonly("interrupted", [](const PyTrainer& t) { return t.interrupted; })
      .def_property_readonly(
          "config", [](const PyTrainer& t) { return t.trainer->config(); },
          "The resolved configuration (a copy).")
      .def_property_readonly("seed", [](const PyTrainer& t) { return t.trainer->seed(); })
      .def_property_readonly("algorithm", [](const PyTrainer& t) { return t.algorithm; })
      .def_property_readonly("out", [](const PyTrainer& t) { return t.out_dir; })
      .def_property_readonly(
          "agent_options",
          [](const PyTrainer& t) {
            return py::dict(ToPython(AgentOptionsToValue(t.trainer->agent_options())));
          })
      .def_property_readonly(
          "train_options",
          [](const PyTrainer& t) {
            return py::dict(ToPython(TrainOptionsToValue(t.trainer->train_options())));
          })
      .def(
          "save_checkpoint",
          [](const PyTrainer& t, py::handle path) {
            RequireIdle(t, "save_checkpoint");
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            py::gil_scoped_release release;
            t.trainer->SaveCheckpoint(p);
          },
          py::arg("path"), "Write a checkpoint of the current state (between episodes).");
}

}  // namespace uavrelay::bindings
