// Options of the training loop (the `train:` section of a configuration;
// no LibTorch). The paper trains each algorithm for 500 episodes (Fig. 4);
// the evaluation and checkpoint schedule is ours.
//
// YAML: the mapping under `train:` (Config::extra_sections["train"]), keys
// as below, nested or dotted; read by the configuration's rules
// (docs/config.md); unknown keys and bad values are std::invalid_argument
// naming the full path ("train.eval_every: must be >= 0, got -1").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uavrelay/config/config_value.hpp"

namespace uavrelay {

struct TrainOptions {
  std::int64_t episodes = 500;  // training episodes (Fig. 4), >= 1
  // Evaluation: every eval_every training episodes (0 = never),
  // eval_episodes episodes without exploration noise on a copy of the
  // environment (the training episode stream is untouched).
  int eval_every = 10;
  int eval_episodes = 1;  // >= 1
  // A checkpoint after every checkpoint_every episodes (0 = only at the end
  // of the run) and always after the last one.
  int checkpoint_every = 10;
  // Whether the Trainer tunes the process's allocators when it is built
  // (TuneAllocator, uavrelay/rl/runtime.hpp: updates about 10% faster at
  // 16 x 16 maps and 3x at 64 x 64, for up to 1 GiB of freed heap kept). A
  // process-wide setting, once per process: false leaves the heap as it is,
  // unless something else tuned it. Speed only: a run's numbers are the same.
  bool tune_allocator = true;
  // Environments stepped in lockstep (>= 1; docs/training.md): with N > 1
  // a round runs one episode on each of N environments (environment i:
  // seed run seed + i, as VectorEnvironment), with one batched actor pass
  // per step and every transition in the one replay memory; episodes must
  // then be a multiple of N (the Trainer checks it, once --episodes has
  // replaced train.episodes). 1 is the one-environment loop.
  int num_envs = 1;
  // OpenMP threads stepping the environments of a round (>= 1; 1 steps them
  // one after another on the calling thread). The numbers do not depend on it.
  int env_threads = 1;

  void Validate() const;
};

bool operator==(const TrainOptions& a, const TrainOptions& b);

// Defaults, then the keys of the YAML text of a `train:` section (empty
// text keeps the defaults), then Validate.
TrainOptions TrainOptionsFromYaml(const std::string& yaml_text_of_train_section);
// One train.<field> per line; TrainOptionsFromYaml of it gives equal options.
std::string TrainOptionsToYaml(const TrainOptions& options);
// One entry per TrainOptionKeys() field, in that order.
ConfigValue TrainOptionsToValue(const TrainOptions& options);
const std::vector<std::string>& TrainOptionKeys();

}  // namespace uavrelay
