// The training loop, run folder, checkpoints and resume (trainer.hpp).
// No LibTorch: the agent is used through td3.hpp.
#include "uavrelay/rl/trainer.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "config/config_fields.hpp"
#include "random_bits.hpp"
#include "rl/trainer_impl.hpp"
#include "rl/trainer_progress.hpp"
#include "rl/update_ratio.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/file.hpp"
#include "uavrelay/io/folder_lock.hpp"
#include "uavrelay/io/run_folder.hpp"
#include "uavrelay/replay/memory_estimate.hpp"
#include "uavrelay/replay/prioritized_replay.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trained_agent.hpp"
#include "uavrelay/runtime.hpp"
#include "uavrelay/version.hpp"

namespace uavrelay::rl {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// DeriveSeed streams of the run seed (trainer.hpp).
constexpr std::uint64_t kAgentStream = 101;
constexpr std::uint64_t kActionStream = 102;
constexpr std::uint64_t kReplayStream = 103;

constexpr char kReplayMagic[8] = {'U', 'A', 'V', 'R', 'R', 'P', 'L', 'Y'};

std::string RngText(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

void RngFromText(const std::string& text, std::mt19937_64* rng, const std::string& source,
                 const char* field) {
  std::istringstream s(text);
  s >> *rng;
  if (s.fail()) throw Error(source + ": " + field + ": not a random-generator state");
}

// The first line where two YAML texts differ, for "another run" messages.
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(sa, la));
    const bool gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga) la = "(nothing)";
    if (!gb) lb = "(nothing)";
    if (la != lb) {
      auto trim = [](std::string s) {
        const auto p = s.find_first_not_of(' ');
        return p == std::string::npos ? s : s.substr(p);
      };
      return "checkpoint has '" + trim(la) + "', this run has '" + trim(lb) + "'";
    }
  }
}

bool IsTerminal(int fd) { return ::isatty(fd) == 1; }

}  // namespace

// ---- episode records ----------------------------------------------------------

std::vector<double> EpisodeValues(const EpisodeRecord& r) {
  return {static_cast<double>(r.episode),
          static_cast<double>(r.steps),
          r.episode_return,
          r.mean_reward,
          r.r1,
          r.r2,
          r.r3,
          r.penalty,
          r.min_user_power_dbm,
          r.mean_user_power_dbm,
          r.coverage,
          r.critic_loss,
          r.actor_loss,
          static_cast<double>(r.updates),
          static_cast<double>(r.total_steps),
          r.exploration_sigma,
          r.wall_time_s,
          r.eval_return,
          r.eval_min_user_power_dbm};
}

std::string EpisodesCsv(const std::vector<EpisodeRecord>& history) {
  std::vector<std::vector<double>> rows;
  rows.reserve(history.size());
  for (const EpisodeRecord& r : history) rows.push_back(EpisodeValues(r));
  return uavrelay::EpisodesCsv(rows);
}

// ---- the trainer ----------------------------------------------------------------

// Trainer::Impl is declared in rl/trainer_impl.hpp.

void Trainer::Impl::Resolve(const Config& requested) {
  if (run.algorithm != "td3" && run.algorithm != "td3_pca" && run.algorithm != "etd3") {
    throw std::invalid_argument("algo: must be one of td3, td3_pca, etd3, got '" +
                                config_internal::Printable(run.algorithm, 60) + "'");
  }
  seed = run.seed ? *run.seed : static_cast<std::uint64_t>(requested.seed);
  if (seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::invalid_argument("seed: must be <= 2^63 - 1, got " + std::to_string(seed));
  }
  const auto section = [&](const char* name) {
    const auto it = requested.extra_sections.find(name);
    return it == requested.extra_sections.end() ? std::string() : it->second;
  };
  agent_options = AgentOptionsFromYaml(section("agent"), run.algorithm);
  train_options = TrainOptionsFromYaml(section("train"));
  if (run.episodes) {
    if (*run.episodes < 1) {
      throw std::invalid_argument("episodes: must be >= 1, got " + std::to_string(*run.episodes));
    }
    train_options.episodes = *run.episodes;
  }
  // Rounds of num_envs episodes (checked here: --episodes may replace the
  // section's value).
  if (train_options.episodes % train_options.num_envs != 0) {
    throw std::invalid_argument("train.episodes: must be a multiple of train.num_envs (" +
                                std::to_string(train_options.num_envs) + "), got " +
                                std::to_string(train_options.episodes));
  }
  config = WithOverrides(requested, {"seed=" + std::to_string(seed),
                                     "env.observation.mode=" + agent_options.observation,
                                     "train.episodes=" + std::to_string(train_options.episodes)});
  AgentOptions seeded = agent_options;
  seeded.seed = DeriveSeed(seed, kAgentStream) + agent_options.seed;
  agent_options = seeded;
}

void Trainer::Impl::Build() {
  env = std::make_unique<Environment>(config);
  const auto [rows, cols] = env->map_shape();
  shape = ObservationShape{rows, cols, env->vector_size(), env->action_size(), env->map_channels()};
  // Environments 1 .. N - 1: seed run seed + i, the terrain and PCA warm-up
  // of environment 0 (as VectorEnvironment builds them).
  for (int i = 1; i < train_options.num_envs; ++i) {
    Config c = config;
    c.seed = config.seed + i;
    // A synthetic split fixes its own seeds; otherwise the shared terrain is
    // environment 0's.
    if (!SplitFixesTerrainSeeds(config.env.terrain)) {
      c.env.terrain.seed = config.env.terrain.seed.value_or(config.seed);
    }
    extra_envs.push_back(std::make_unique<Environment>(c, static_cast<std::uint64_t>(config.seed)));
  }
  ReplayOptions ro;
  ro.capacity = agent_options.replay_capacity;
  ro.map_rows = rows;
  ro.stack_depth = agent_options.observation == "pca_stack" ? config.env.pca.stack_depth : 1;
  ro.frame_cols = cols / ro.stack_depth;
  ro.vector_size = shape.vector_size;
  ro.action_size = shape.action_size;
  // The networks first (small), then refuse a replay the machine cannot hold
  // before allocating it.
  agent = std::make_unique<Td3Agent>(agent_options, shape);
  RequireMemoryFits(EstimateTrainingMemory(ro, agent_options.per, agent->parameter_count()),
                    agent_options.replay_capacity, AvailableMemoryBytes());
  if (agent_options.per) {
    PrioritizedReplayOptions po;
    po.alpha = agent_options.per_alpha;
    po.epsilon = agent_options.per_eps;
    po.beta.beta0 = agent_options.per_beta0;
    po.beta.beta_final = 1.0;
    po.beta.steps = agent_options.per_beta_steps;
    replay = std::make_unique<PrioritizedReplayMemory>(ro, po);
  } else {
    replay = std::make_unique<ReplayMemory>(ro);
  }
  action_rng.seed(DeriveSeed(seed, kActionStream));
  replay_rng.seed(DeriveSeed(seed, kReplayStream));
  action.assign(static_cast<std::size_t>(shape.action_size), 0.0f);
}

Checkpoint Trainer::Impl::MakeCheckpoint() const {
  Checkpoint c;
  c.library_version = kVersion;
  c.algorithm = run.algorithm;
  c.seed = seed;
  c.config_yaml = ConfigToYaml(config);
  c.shape = shape;
  c.episodes_done = episodes_done;
  c.total_steps = total_steps;
  c.wall_time_s = history.empty() ? 0.0 : history.back().wall_time_s;
  agent->Save(&c.agent_state);
  ByteWriter w(kReplayMagic, 1);
  replay->Save(w);
  c.replay_state = w.Finish();
  c.env_state = env->SaveState();
  for (const auto& e : extra_envs) c.extra_env_states.push_back(e->SaveState());
  c.update_transitions = update_transitions;
  c.init_from = run.init_from;
  c.action_rng = RngText(action_rng);
  c.replay_rng = RngText(replay_rng);
  c.history = history;
  return c;
}

void Trainer::Impl::Restore(const std::string& path) {
  Checkpoint c = LoadCheckpointFile(path);
  if (c.algorithm != run.algorithm) {
    throw Error(path + ": written by a " + c.algorithm + " run, this run is " + run.algorithm +
                " (choose another --out, or the same --algo)");
  }
  if (c.seed != seed) {
    throw Error(path + ": written by a run with seed " + std::to_string(c.seed) +
                ", this run has seed " + std::to_string(seed));
  }
  // train.episodes may differ (extending a run); everything else must not.
  const Config saved = WithOverrides(ConfigFromYaml(c.config_yaml, path),
                                     {"train.episodes=" + std::to_string(train_options.episodes)});
  const std::string a = ConfigToYaml(saved), b = ConfigToYaml(config);
  if (a != b) {
    throw Error(path + ": written for another configuration: " + FirstDifference(a, b));
  }
  if (!(c.shape == shape)) throw Error(path + ": observation shape differs from this run's");
  agent->Load(c.agent_state);
  ByteReader r(c.replay_state, kReplayMagic, 1, path + " (replay)");
  replay = LoadReplayMemory(r);
  r.ExpectEnd();
  if (replay->options().capacity != agent_options.replay_capacity) {
    throw Error(path + ": replay capacity " + std::to_string(replay->options().capacity) +
                " differs from agent.replay_capacity " +
                std::to_string(agent_options.replay_capacity));
  }
  env->LoadState(c.env_state, path);
  if (c.extra_env_states.size() != extra_envs.size()) {
    throw Error(path + ": holds " + std::to_string(c.extra_env_states.size() + 1) +
                " environment states, this run has train.num_envs " +
                std::to_string(train_options.num_envs));
  }
  for (std::size_t i = 0; i < extra_envs.size(); ++i) {
    extra_envs[i]->LoadState(c.extra_env_states[i], path);
  }
  update_transitions = c.update_transitions;
  run.init_from = c.init_from;
  RngFromText(c.action_rng, &action_rng, path, "action_rng");
  RngFromText(c.replay_rng, &replay_rng, path, "replay_rng");
  episodes_done = c.episodes_done;
  total_steps = c.total_steps;
  wall_before = c.wall_time_s;
  history = std::move(c.history);
}

void Trainer::Impl::WriteRunJson() const {
  RunDescription d;
  d.library_version = kVersion;
  d.blas_core = BlasCore();
  d.algorithm = run.algorithm;
  d.seed = seed;
  d.episodes = train_options.episodes;
  d.observation = agent_options.observation;
  d.agent_yaml = AgentOptionsToYaml(agent_options);
  d.train_yaml = TrainOptionsToYaml(train_options);
  d.config_yaml = ConfigToYaml(config);
  d.init_from = run.init_from;
  WriteFileAtomically(Path(kRunFile).string(), RunJson(d));
}

void Trainer::Impl::WriteOutputs(bool checkpoint) const {
  if (run.out_dir.empty()) return;
  try {
    if (checkpoint) SaveCheckpointFile(MakeCheckpoint(), Path(kCheckpointFile).string());
    WriteFileAtomically(Path(kEpisodesFile).string(), EpisodesCsv(history));
  } catch (const Error& e) {
    std::string kept = "no checkpoint was written yet";
    std::error_code ec;
    if (fs::exists(Path(kCheckpointFile), ec)) {
      kept = "the previous files are intact; resume from " + Path(kCheckpointFile).string() +
             " once the cause is fixed";
    }
    throw Error("training stopped after episode " + std::to_string(episodes_done) + ": " +
                e.what() + "; " + kept);
  }
}

void Trainer::Impl::Fault(std::int64_t episode, int step, const std::string& what) const {
  std::string kept = "no checkpoint was written yet";
  if (!run.out_dir.empty()) {
    std::error_code ec;
    if (fs::exists(Path(kCheckpointFile), ec)) {
      kept = "the last good checkpoint is kept in " + Path(kCheckpointFile).string();
    }
  }
  throw TrainingError("training stopped at episode " + std::to_string(episode) + ", step " +
                      std::to_string(step) + ": " + what + "; " + kept);
}

std::pair<double, double> Trainer::Impl::EvaluateNow() {
  if (!eval_env) eval_env = std::make_unique<Environment>(config);
  eval_env->LoadState(env->SaveState(), "training environment");
  double ret = 0.0, power = 0.0;
  std::mt19937_64 unused(0);
  for (int i = 0; i < train_options.eval_episodes; ++i) {
    const Observation* obs = &eval_env->Reset(EvaluationSeed(seed, i));
    double episode_return = 0.0;
    while (true) {
      agent->Act(obs->map.data(), obs->vector.data(), false, unused, action.data());
      const auto step = eval_env->Step(action.data(), shape.action_size);
      episode_return += step.reward;
      obs = &step.observation;
      if (step.terminated || step.truncated) {
        power += step.info.power.min_user_power_dbm;
        break;
      }
    }
    ret += episode_return;
  }
  return {ret / train_options.eval_episodes, power / train_options.eval_episodes};
}

std::vector<Point3> Trainer::Impl::RandomStart() {
  const UavsConfig& uavs = config.env.uavs;
  const double area = env->terrain().size_m();
  std::vector<Point3> start(env->num_uavs());
  for (Point3& p : start) {
    p.x = area * uavrelay::internal::Uniform01(action_rng);
    p.y = area * uavrelay::internal::Uniform01(action_rng);
    p.z = uavs.min_height_m +
          (uavs.max_height_m - uavs.min_height_m) * uavrelay::internal::Uniform01(action_rng);
  }
  return start;
}

void Trainer::Impl::Updates(std::int64_t episode, int step, LossSums* sums) {
  if (total_steps <= agent_options.warmup_steps || replay->size() < agent_options.batch_size) {
    return;
  }
  const std::int64_t due = UpdatesDue();
  for (std::int64_t u = 0; u < due; ++u) {
    replay->Sample(agent_options.batch_size, replay_rng, batch);
    BatchView view;
    view.size = batch.size;
    view.maps = batch.maps.data();
    view.vectors = batch.vectors.data();
    view.actions = batch.actions.data();
    view.rewards = batch.rewards.data();
    view.dones = batch.dones.data();
    view.next_maps = batch.next_maps.data();
    view.next_vectors = batch.next_vectors.data();
    view.weights = replay->prioritized() ? batch.weights.data() : nullptr;
    UpdateStats stats;
    try {
      stats = agent->Update(view);
    } catch (const Error& e) {
      Fault(episode, step, e.what());
    }
    sums->critic += stats.critic_loss;
    ++sums->critic_n;
    if (stats.actor_updated) {
      sums->actor += stats.actor_loss;
      ++sums->actor_n;
    }
    if (replay->prioritized()) replay->UpdatePriorities(batch.indices, stats.td_errors);
  }
}

std::int64_t Trainer::Impl::UpdatesDue() {
  const double ratio = agent_options.updates_per_step;
  if (internal::WholeRatio(ratio)) return static_cast<std::int64_t>(ratio);
  ++update_transitions;
  return internal::UpdatesAfter(update_transitions, ratio) -
         internal::UpdatesAfter(update_transitions - 1, ratio);
}

void Trainer::Impl::ChooseAction(const Observation& obs, int step) {
  if (total_steps < agent_options.warmup_steps) {
    if ((step - 1) % agent_options.warmup_hold_steps == 0) {
      const std::vector<float> a = agent->RandomAction(action_rng);
      std::copy(a.begin(), a.end(), action.begin());
    }
  } else {
    agent->Act(obs.map.data(), obs.vector.data(), true, action_rng, action.data());
  }
}

void Trainer::Impl::FinishRecord(int steps, const LossSums& sums, EpisodeRecord* rec) {
  rec->steps = steps;
  rec->mean_reward = rec->episode_return / steps;
  rec->r1 /= steps;
  rec->r2 /= steps;
  rec->r3 /= steps;
  rec->penalty /= steps;
  rec->critic_loss = sums.critic_n ? sums.critic / sums.critic_n : kNaN;
  rec->actor_loss = sums.actor_n ? sums.actor / sums.actor_n : kNaN;
  rec->updates = agent->updates();
  rec->total_steps = total_steps;
  rec->eval_return = kNaN;
  rec->eval_min_user_power_dbm = kNaN;
  if (train_options.eval_every > 0 && rec->episode % train_options.eval_every == 0) {
    std::tie(rec->eval_return, rec->eval_min_user_power_dbm) = EvaluateNow();
  }
}

bool Trainer::Impl::Episode(const std::chrono::steady_clock::time_point& session_start) {
  const std::int64_t episode = episodes_done + 1;
  EpisodeRecord rec;
  rec.episode = episode;
  rec.exploration_sigma = agent->exploration_sigma();
  const std::string& start = agent_options.warmup_start;
  const bool random_start = total_steps < agent_options.warmup_steps &&
                            (start == "random" || (start == "mixed" && episode % 2 == 0));
  const Observation* obs = random_start ? &env->Reset(std::nullopt, RandomStart()) : &env->Reset();
  replay->AddFirst(*obs);
  const bool shaped = agent_options.reward_shaping == "potential";
  double potential = shaped ? Potential(env->info().power.r3) : 0.0;
  LossSums sums;
  int step = 0;
  while (true) {
    if (run.should_stop && run.should_stop()) return false;
    ++step;
    ChooseAction(*obs, step);
    bool ended = false;
    try {
      const auto result = env->Step(action.data(), shape.action_size);
      if (!std::isfinite(result.reward)) {
        Fault(episode, step, "the reward is " + FormatValue(result.reward));
      }
      double learned = result.reward;
      if (shaped) {
        const double next = result.terminated ? 0.0 : Potential(result.info.power.r3);
        learned += agent_options.gamma * next - potential;
        potential = next;
      }
      replay->Add(action.data(), static_cast<float>(learned), result.terminated,
                  result.observation);
      obs = &result.observation;
      ended = result.terminated || result.truncated;
      rec.episode_return += result.reward;
      rec.r1 += result.info.reward.r1;
      rec.r2 += result.info.reward.r2;
      rec.r3 += result.info.reward.r3;
      rec.penalty += result.info.reward.penalty;
      rec.min_user_power_dbm = result.info.power.min_user_power_dbm;
      rec.mean_user_power_dbm = result.info.power.mean_user_power_dbm;
      rec.coverage = result.info.coverage.covered_fraction;
    } catch (const std::invalid_argument& e) {
      Fault(episode, step, e.what());  // a non-finite observation
    }
    ++total_steps;
    Updates(episode, step, &sums);
    if (ended) break;
  }
  agent->EndEpisode();
  FinishRecord(step, sums, &rec);
  rec.wall_time_s =
      wall_before +
      std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
  history.push_back(rec);
  episodes_done = episode;
  return true;
}

Trainer::Trainer(const Config& config, RunOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.run = std::move(options);
  m.Resolve(config);
  // On the resolved configuration, before anything is built or written:
  // no run trains on a held-out split.
  RequireTrainable(m.config);
  // Before the agent's first tensors (rl/runtime.hpp; train.tune_allocator).
  if (m.train_options.tune_allocator) TuneAllocator();
  if (!m.run.out_dir.empty()) {
    std::error_code ec;
    const fs::path ckpt = m.Path(kCheckpointFile);
    if (m.run.resume && !fs::exists(ckpt, ec)) {
      throw Error(m.run.out_dir + ": nothing to resume: no " + kCheckpointFile);
    }
    fs::create_directories(m.run.out_dir, ec);
    if (ec) throw Error(m.run.out_dir + ": cannot create the run folder: " + ec.message());
    // One writer per run folder (FolderBusyError naming the holder), taken
    // before the folder's content is judged.
    m.lock.emplace(m.run.out_dir);
    if (m.lock->taken_over()) {
      const std::string note = m.lock->TakenOverMessage();
      if (m.run.on_warning) {
        m.run.on_warning(note);
      } else {
        std::cerr << "uavrelay: warning: " << note << "\n";
      }
    }
    if (!m.run.resume && fs::exists(ckpt, ec)) {
      throw Error(m.run.out_dir + ": already holds a training run (" + kCheckpointFile +
                  "); resume it (--resume, resume=True) or choose another output folder");
    }
  } else if (m.run.resume) {
    throw std::invalid_argument("resume: needs an output folder (out_dir) holding a checkpoint");
  }
  m.Build();
  if (m.run.resume) {
    m.Restore(m.Path(kCheckpointFile).string());
  } else if (!m.run.init_from.empty()) {
    m.InitFrom(m.run.init_from);
  }
  if (!m.run.out_dir.empty()) {
    m.WriteRunJson();
    m.WriteOutputs(/*checkpoint=*/false);  // episodes.csv as of the checkpoint
  }
}

Trainer::~Trainer() = default;
Trainer::Trainer(Trainer&&) noexcept = default;
Trainer& Trainer::operator=(Trainer&&) noexcept = default;

bool Trainer::Run() {
  Impl& m = *impl_;
  if (m.closed) {
    throw Error(m.run.out_dir +
                ": this Trainer was closed (its hold on the run folder is "
                "released); build a new one with resume to continue");
  }
  const auto start = std::chrono::steady_clock::now();
  m.wall_before = m.history.empty() ? m.wall_before : m.history.back().wall_time_s;
  std::function<void(const std::string&)> writer = m.run.progress_writer;
  bool terminal = m.run.progress_is_terminal.value_or(false);
  if (!writer) {
    writer = [](const std::string& s) {
      std::cerr << s;
      std::cerr.flush();
    };
    if (!m.run.progress_is_terminal) terminal = IsTerminal(2);
  }
  internal::ProgressReporter progress(m.run.progress, terminal, writer,
                                      m.run.algorithm + " seed " + std::to_string(m.seed),
                                      m.episodes_done, m.train_options.episodes);
  const int every = m.train_options.checkpoint_every;
  const int n = m.train_options.num_envs;
  while (m.episodes_done < m.train_options.episodes) {
    const std::int64_t before = m.episodes_done;
    if (!(n == 1 ? m.Episode(start) : m.Round(start))) {
      progress.Finish();
      return false;
    }
    // A checkpoint after the episode (the round) that reached a multiple of
    // checkpoint_every, and after the last.
    const bool last = m.episodes_done == m.train_options.episodes;
    m.WriteOutputs(last || (every > 0 && m.episodes_done / every != before / every));
    for (std::size_t i = static_cast<std::size_t>(before); i < m.history.size(); ++i) {
      progress.Episode(m.history[i]);
      if (m.run.on_episode) m.run.on_episode(m.history[i]);
    }
  }
  progress.Finish();
  m.lock.reset();  // complete: Run writes nothing more to the folder
  return true;
}

void Trainer::Close() {
  Impl& m = *impl_;
  m.lock.reset();
  if (!m.run.out_dir.empty() && m.episodes_done < m.train_options.episodes) m.closed = true;
}

const std::vector<EpisodeRecord>& Trainer::history() const { return impl_->history; }
std::int64_t Trainer::episodes_done() const { return impl_->episodes_done; }
std::int64_t Trainer::total_steps() const { return impl_->total_steps; }
const Config& Trainer::config() const { return impl_->config; }
const AgentOptions& Trainer::agent_options() const { return impl_->agent_options; }
const TrainOptions& Trainer::train_options() const { return impl_->train_options; }
std::uint64_t Trainer::seed() const { return impl_->seed; }
const Td3Agent& Trainer::agent() const { return *impl_->agent; }
const Environment& Trainer::environment() const { return *impl_->env; }
const ReplayMemory& Trainer::replay() const { return *impl_->replay; }

void Trainer::SaveCheckpoint(const std::string& path) const {
  SaveCheckpointFile(impl_->MakeCheckpoint(), path);
}

}  // namespace uavrelay::rl
