// The training loop of the paper's agents (Algorithm 1 for E-TD3; TD3 and
// TD3-PCA the same without its switches): environment, replay memory and
// Td3Agent updates, with evaluation, the run folder, checkpoints and resume.
// No LibTorch in this header.
//
// One run = (configuration, algorithm, seed). The trainer resolves the
// configuration first: `seed` := the run seed, env.observation.mode := the
// algorithm's observation (agent.<algorithm>.observation: td3 raw, td3_pca
// pca, etd3 pca_stack), train.episodes := RunOptions::episodes when given.
// Every random draw comes from streams DeriveSeed(seed, k): the
// environment's own (env.hpp), the network initialisation and target noise
// (k = 101, agent.seed added), exploration, warm-up actions and warm-up
// starts (102), replay sampling (103), evaluation episodes (104).
//
// Per training episode:
//   s = env.Reset(), or inside the warm-up with agent.warmup_start: random
//     (mixed: its even episodes) env.Reset(uniform positions in the area
//     and height band);
//   replay.AddFirst(s)
//   for each step: a = uniform random for the first agent.warmup_steps steps
//     of the run (a new draw every agent.warmup_hold_steps steps of the
//     episode, held in between), else pi(s) + N(0, sigma) clipped
//     (Td3Agent::Act);
//     s' = env.Step(a); replay.Add(a, r, terminated, s')  (a time-limit
//     truncation is not terminal; with agent.reward_shaping: potential the
//     stored r is r + gamma Phi(s') - Phi(s), Phi = c3 r3 / (1 - gamma));
//     once past the warm-up and replay.size() >= batch_size: the updates
//     agent.updates_per_step makes due (after the n-th such transition
//     floor(n r) - floor((n - 1) r) of them; r for an integer r; see
//     rl/update_ratio.hpp) { batch = replay.Sample(batch_size);
//     stats = agent.Update(batch); PER: replay.UpdatePriorities(|delta|) }
//   agent.EndEpisode()  (the E-TD3 noise decay)
// then every train.eval_every episodes, train.eval_episodes episodes
// without noise on a second environment that takes the training one's
// state (PCA basis) and evaluation seeds DeriveSeed(seed, 104) + i, so every
// evaluation sees the same scenarios and the training stream is untouched.
//
// Run folder (RunOptions::out_dir, created when missing; the file names and
// the writers of run.json and episodes.csv are io/run_folder.hpp's):
//   run.json        resolved configuration (as JSON and as exact YAML),
//                   algorithm, seed, agent and train options, library version
//   episodes.csv    one row per training episode (EpisodeCsvColumns)
//   checkpoint.bin  everything needed to continue (checkpoint.hpp), written
//                   atomically (temporary file, then rename) every
//                   train.checkpoint_every episodes and after the last one
// Many environments (train.num_envs = N > 1): each training "round" runs
// one episode on each of N environments in lockstep (environment i: seed
// run seed + i, the terrain and PCA warm-up of environment 0, as
// VectorEnvironment), with one batched actor pass per step; records,
// evaluations and checkpoints follow the rounds (trainer_round.cpp,
// docs/training.md).
//
// Resume (RunOptions::resume): loads out_dir/checkpoint.bin, checks that it
// was written by this library for the same resolved configuration,
// algorithm and seed (train.episodes may differ: a run can be extended),
// and continues; episodes.csv is rewritten from the checkpoint's history,
// dropping rows of episodes after it. Same configuration and seed give the
// same numbers on one machine, with or without an interruption.
//
// One writer per run folder: with out_dir, the trainer holds the folder's
// FolderLock (io/folder_lock.hpp, out_dir/.lock) from construction until
// Run completes the run, Close() or destruction; a second Trainer (another
// process, or another object in this one) on the same folder throws
// uavrelay::FolderBusyError naming the holder's host and pid. A lock left
// by a killed process is taken over, with a warning (on_warning).
//
// A full disk: a write of checkpoint.bin, episodes.csv or run.json that
// fails (ENOSPC, EIO, EFBIG; io/file.hpp) throws uavrelay::Error
// "training stopped after episode N: <path>: cannot write: No space left on
// device; ..."; the files keep their previous content (checkpoint first,
// then episodes.csv), and resuming once space is free continues exactly.
//
// Failures: a non-finite loss, reward or observation stops training with
// uavrelay::TrainingError naming the episode and step; the last good
// checkpoint is kept (nothing is written after the failure). should_stop
// (checked before every environment step) ends Run at a step boundary
// without writing: the last checkpoint stays intact.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/config/train_options.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/run_folder.hpp"

namespace uavrelay {
class Environment;
class ReplayMemory;
}  // namespace uavrelay

namespace uavrelay::rl {

class Td3Agent;

// Training stopped by a numerical fault (NaN or infinite loss).
class TrainingError : public Error {
 public:
  using Error::Error;
};

// One training episode (a row of episodes.csv). Reward terms are means over
// the episode's steps; power and coverage are those of its last step.
struct EpisodeRecord {
  std::int64_t episode = 0;  // 1-based
  int steps = 0;
  double episode_return = 0.0;  // sum of step rewards
  double mean_reward = 0.0;
  double r1 = 0.0, r2 = 0.0, r3 = 0.0, penalty = 0.0;
  double min_user_power_dbm = 0.0;
  double mean_user_power_dbm = 0.0;
  double coverage = 0.0;           // covered fraction, env.observation.coverage_threshold_dbm
  double critic_loss = 0.0;        // mean over the episode's updates; NaN without updates
  double actor_loss = 0.0;         // mean over its actor updates; NaN without
  std::int64_t updates = 0;        // critic updates so far in the run
  std::int64_t total_steps = 0;    // environment steps so far in the run
  double exploration_sigma = 0.0;  // the noise this episode used
  double wall_time_s = 0.0;        // training time so far (continues across resume)
  // The evaluation after this episode: mean return and mean last-step
  // minimum user power over train.eval_episodes episodes; NaN when none.
  double eval_return = 0.0;
  double eval_min_user_power_dbm = 0.0;
};

// The values of a record in EpisodeCsvColumns order (io/run_folder.hpp).
std::vector<double> EpisodeValues(const EpisodeRecord& record);
// The text of episodes.csv for these records (uavrelay::EpisodesCsv).
std::string EpisodesCsv(const std::vector<EpisodeRecord>& history);

enum class ProgressMode {
  kAuto,   // a bar when the writer is a terminal, else lines
  kBar,    // one line redrawn with '\r': episode, recent reward, ETA
  kLines,  // a plain line every max(1, episodes / 20) episodes and the last
  kNone,
};

struct RunOptions {
  std::string algorithm = "etd3";        // td3 | td3_pca | etd3
  std::optional<std::uint64_t> seed;     // replaces config.seed
  std::optional<std::int64_t> episodes;  // replaces train.episodes
  std::string out_dir;                   // "" writes nothing
  bool resume = false;                   // needs out_dir/checkpoint.bin
  // Fine-tuning: a run folder (or its checkpoint.bin) whose actor, critics
  // and their targets this new run starts from, after checking that the
  // observation and action shapes and the networks match (errors naming
  // both). Not taken: its replay memory, optimiser state (Adam moments and
  // steps), update and episode counts (so E-TD3's noise starts again at
  // agent.exploration_noise), random streams and environment state. "" =
  // PyTorch's initialisation. run.json records it ("init_from"). Ignored
  // on resume (the checkpoint holds the networks; run.json keeps the record).
  std::string init_from;
  ProgressMode progress = ProgressMode::kAuto;
  // Where progress text goes (without newlines added) and whether it is a
  // terminal; default: standard error, isatty(2).
  std::function<void(const std::string&)> progress_writer;
  std::optional<bool> progress_is_terminal;
  // Checked before every environment step; true ends Run there.
  std::function<bool()> should_stop;
  // After every training episode (the record just appended).
  std::function<void(const EpisodeRecord&)> on_episode;
  // Warnings (a stale lock of the run folder taken over); default: a line
  // "uavrelay: warning: ..." on standard error.
  std::function<void(const std::string&)> on_warning;
};

class Trainer {
 public:
  // Resolves and validates the configuration, agent and train options
  // (std::invalid_argument naming the key), builds the environment, replay
  // memory and agent; with resume, loads the checkpoint (uavrelay::Error for
  // a missing, corrupt, truncated or foreign file, or one of another run).
  // Writes run.json when out_dir is set.
  Trainer(const Config& config, RunOptions options);
  ~Trainer();
  Trainer(Trainer&&) noexcept;
  Trainer& operator=(Trainer&&) noexcept;

  // Trains up to train.episodes episodes in all (counting those before a
  // resume). Returns true when they are done, false when should_stop ended
  // it. Throws TrainingError on a numerical fault, uavrelay::Error when a
  // file of the run folder cannot be written (the previous ones intact).
  // Once the run is complete the run folder's lock is released.
  bool Run();
  // Releases the run folder's lock now (Python's train() does so when it
  // returns or raises); not while Run is in progress. Run on an unfinished
  // run then throws Error: a new Trainer with resume continues it.
  void Close();

  const std::vector<EpisodeRecord>& history() const;
  std::int64_t episodes_done() const;
  std::int64_t total_steps() const;
  const Config& config() const;  // resolved
  const AgentOptions& agent_options() const;
  const TrainOptions& train_options() const;
  std::uint64_t seed() const;
  const Td3Agent& agent() const;
  const Environment& environment() const;
  const ReplayMemory& replay() const;
  // Writes a checkpoint of the current state (between episodes) to `path`
  // atomically; Run does this itself in out_dir.
  void SaveCheckpoint(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavrelay::rl
