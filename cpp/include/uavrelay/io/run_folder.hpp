// The files of a training run folder and the writers of its two text files
// (the trainer, rl/trainer.hpp, decides when they are written; the Python
// package and the experiment runner read them):
//   run.json        what the run is: library version, the OpenBLAS kernels
//                   (blas_core), algorithm, seed, episodes, observation, the
//                   resolved agent and train options and configuration as JSON
//                   objects, and the configuration as exact YAML (config_yaml)
//   episodes.csv    one row per training episode (EpisodeCsvColumns)
//   checkpoint.bin  everything needed to continue (rl/checkpoint.hpp)
//
// JSON numbers: the YAML scalars of the options and the configuration become
// JSON numbers when they are JSON numbers as written ("500", "28000.0",
// "1.0e-05"; the double read from the text, in the shortest form that reads
// back to it), true / false and null as such, and strings otherwise
// (".nan", ".inf", "0x1f"). CSV numbers: counts as integers, every other value
// with 17 significant digits (reads back to the same double), NaN as an empty
// field.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uavrelay {

inline constexpr const char* kCheckpointFile = "checkpoint.bin";
inline constexpr const char* kEpisodesFile = "episodes.csv";
inline constexpr const char* kRunFile = "run.json";

// "episode", "steps", "return", "mean_reward", "r1", "r2", "r3", "penalty",
// "min_user_power_dbm", "mean_user_power_dbm", "coverage", "critic_loss",
// "actor_loss", "updates", "total_steps", "sigma", "wall_time_s",
// "eval_return", "eval_min_user_power_dbm".
const std::vector<std::string>& EpisodeCsvColumns();
// Whether a column holds a count ("episode", "steps", "updates",
// "total_steps"), written as an integer.
bool IsEpisodeCountColumn(const std::string& column);

// The text of episodes.csv: the header line, then one line per row of values
// in EpisodeCsvColumns order. std::invalid_argument naming the row when a row
// has another number of values.
std::string EpisodesCsv(const std::vector<std::vector<double>>& rows);

// What run.json says about a run.
struct RunDescription {
  std::string library_version;
  std::string blas_core;
  std::string algorithm;
  std::uint64_t seed = 0;
  std::int64_t episodes = 0;
  std::string observation;
  std::string agent_yaml;   // a YAML mapping (AgentOptionsToYaml)
  std::string train_yaml;   // a YAML mapping (TrainOptionsToYaml)
  std::string config_yaml;  // ConfigToYaml: as JSON under "config", as text under "config_yaml"
  // The checkpoint a fine-tuned run started from, as "init_from"; no key when "".
  std::string init_from;
};

// The text of run.json (2-space indented, a newline at the end); Error when
// one of the YAML texts does not parse.
std::string RunJson(const RunDescription& run);

}  // namespace uavrelay
