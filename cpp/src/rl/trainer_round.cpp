// The lockstep round of a train.num_envs = N > 1 run (trainer.hpp,
// docs/training.md, "Many environments"): one episode on each of the N
// environments, stepped together.
//
// Per step of the round: the observations of the environments still in
// their episode go through one batched actor pass (Td3Agent::ActBatch, its
// exploration noise drawn row by row from the action stream), or get
// warm-up draws while the run is inside agent.warmup_steps (one draw per
// environment, in environment order, held as in the one-environment loop);
// the environments step, on train.env_threads OpenMP threads; then, in
// environment order, each transition is checked, counted and followed by
// the updates agent.updates_per_step makes due. The replay memory stores one
// episode at a time, so a round's transitions are kept aside and enter it at
// the end of the round, environment 0's episode first: the updates of a
// round sample the memory as the round found it. Every environment's
// episode becomes one record (episode numbers in environment order); the
// round's updates are shared, so its records carry the same losses,
// update and step counts and wall time. The E-TD3 noise decays once per
// episode, N times at the end of the round.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/trainer_impl.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/runtime.hpp"

namespace uavrelay::rl {

namespace {

// One environment's episode of the round, until it enters the replay.
struct EpisodeBuffer {
  Observation first;
  std::vector<Observation> next;
  std::vector<float> actions;  // steps x action_size
  std::vector<float> rewards;  // as stored (shaped when agent.reward_shaping says so)
  std::vector<std::uint8_t> terminals;
  double potential = 0.0;
  bool active = true;
  int steps = 0;
};

// An environment step's outcome, copied out of the environment.
struct Outcome {
  double reward = 0.0;
  bool terminated = false, truncated = false;
  StepInfo info;
};

struct ActScratch {
  std::vector<float> maps, vectors, actions;
};

// pi(s) + noise for the environments `active`, in one actor pass, into
// their rows of *actions.
void ActBatched(const std::vector<int>& active, const std::vector<Environment*>& envs,
                Td3Agent* agent, std::mt19937_64& rng, ActScratch* s, std::vector<float>* actions) {
  const ObservationShape& shape = agent->shape();
  const std::int64_t map_size = std::int64_t{shape.map_rows} * shape.map_cols;
  const int m = static_cast<int>(active.size()), na = shape.action_size;
  s->maps.resize(static_cast<std::size_t>(m * map_size));
  s->vectors.resize(static_cast<std::size_t>(m) * shape.vector_size);
  s->actions.resize(static_cast<std::size_t>(m) * na);
  for (int k = 0; k < m; ++k) {
    const Observation& o = envs[active[k]]->observation();
    std::copy(o.map.data(), o.map.data() + map_size, s->maps.begin() + k * map_size);
    std::copy(o.vector.begin(), o.vector.end(), s->vectors.begin() + k * shape.vector_size);
  }
  agent->ActBatch(s->maps.data(), s->vectors.data(), m, true, rng, s->actions.data());
  for (int k = 0; k < m; ++k) {
    std::copy_n(s->actions.begin() + k * na, na, actions->begin() + active[k] * na);
  }
}

// Steps the environments `active` (on `threads` OpenMP threads, OpenBLAS
// on one thread meanwhile, as VectorEnvironment); an exception of one is
// kept in its slot of *errors.
void StepEnvironments(const std::vector<int>& active, const std::vector<Environment*>& envs,
                      const std::vector<float>& actions, int na, int threads,
                      std::vector<Outcome>* outcomes, std::vector<std::exception_ptr>* errors) {
  const int m = static_cast<int>(active.size());
  const SingleThreadedBlas blas(threads > 1 && m > 1);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1 && m > 1)
  for (int k = 0; k < m; ++k) {
    const int i = active[k];
    try {
      const auto r = envs[i]->Step(actions.data() + std::int64_t{i} * na, na);
      (*outcomes)[i] = Outcome{r.reward, r.terminated, r.truncated, r.info};
    } catch (...) {
      (*errors)[i] = std::current_exception();
    }
  }
}

// One step of an environment into its episode's buffer and record.
void Append(const Outcome& r, const Observation& next, const float* action, int na, double learned,
            int step, EpisodeBuffer* b, EpisodeRecord* rec) {
  b->next.push_back(next);
  b->actions.insert(b->actions.end(), action, action + na);
  b->rewards.push_back(static_cast<float>(learned));
  b->terminals.push_back(r.terminated ? 1 : 0);
  b->steps = step;
  b->active = !(r.terminated || r.truncated);
  rec->episode_return += r.reward;
  rec->r1 += r.info.reward.r1;
  rec->r2 += r.info.reward.r2;
  rec->r3 += r.info.reward.r3;
  rec->penalty += r.info.reward.penalty;
  rec->min_user_power_dbm = r.info.power.min_user_power_dbm;
  rec->mean_user_power_dbm = r.info.power.mean_user_power_dbm;
  rec->coverage = r.info.coverage.covered_fraction;
}

// One environment's episode into the replay memory.
void Store(const EpisodeBuffer& b, int na, ReplayMemory* replay) {
  replay->AddFirst(b.first);
  for (int t = 0; t < b.steps; ++t) {
    replay->Add(b.actions.data() + std::int64_t{t} * na, b.rewards[t], b.terminals[t] != 0,
                b.next[t]);
  }
}

}  // namespace

bool Trainer::Impl::Round(const std::chrono::steady_clock::time_point& session_start) {
  const int n = train_options.num_envs, na = shape.action_size, threads = train_options.env_threads;
  const bool shaped = agent_options.reward_shaping == "potential";
  const std::string& start = agent_options.warmup_start;
  std::vector<EpisodeRecord> recs(n);
  std::vector<EpisodeBuffer> buffers(n);
  for (int i = 0; i < n; ++i) {
    recs[i].episode = episodes_done + 1 + i;
    recs[i].exploration_sigma = agent->exploration_sigma();
    const bool random_start = total_steps < agent_options.warmup_steps &&
                              (start == "random" || (start == "mixed" && recs[i].episode % 2 == 0));
    buffers[i].first = random_start ? Env(i).Reset(std::nullopt, RandomStart()) : Env(i).Reset();
    if (shaped) buffers[i].potential = Potential(Env(i).info().power.r3);
  }
  std::vector<Environment*> envs(n);
  for (int i = 0; i < n; ++i) envs[i] = &Env(i);
  ActScratch scratch;
  std::vector<float> actions(static_cast<std::size_t>(n) * na, 0.0f);
  std::vector<Outcome> outcomes(n);
  std::vector<std::exception_ptr> errors(n);
  std::vector<int> active(n);
  for (int i = 0; i < n; ++i) active[i] = i;
  LossSums sums;
  int step = 0;
  while (!active.empty()) {
    if (run.should_stop && run.should_stop()) return false;
    ++step;
    if (total_steps < agent_options.warmup_steps) {
      if ((step - 1) % agent_options.warmup_hold_steps == 0) {
        for (int i : active) {
          const std::vector<float> a = agent->RandomAction(action_rng);
          std::copy(a.begin(), a.end(), actions.begin() + std::int64_t{i} * na);
        }
      }
    } else {
      ActBatched(active, envs, agent.get(), action_rng, &scratch, &actions);
    }
    StepEnvironments(active, envs, actions, na, threads, &outcomes, &errors);
    for (int i : active) {
      EpisodeBuffer& b = buffers[i];
      EpisodeRecord& rec = recs[i];
      if (errors[i]) {
        try {
          std::rethrow_exception(errors[i]);
        } catch (const std::invalid_argument& e) {
          Fault(rec.episode, step, e.what());  // a non-finite observation
        }
      }
      const Outcome& r = outcomes[i];
      if (!std::isfinite(r.reward))
        Fault(rec.episode, step, "the reward is " + FormatValue(r.reward));
      double learned = r.reward;
      if (shaped) {
        const double next = r.terminated ? 0.0 : Potential(r.info.power.r3);
        learned += agent_options.gamma * next - b.potential;
        b.potential = next;
      }
      Append(r, Env(i).observation(), actions.data() + std::int64_t{i} * na, na, learned, step, &b,
             &rec);
      ++total_steps;
      Updates(rec.episode, step, &sums);
    }
    active.erase(
        std::remove_if(active.begin(), active.end(), [&](int i) { return !buffers[i].active; }),
        active.end());
  }
  for (const EpisodeBuffer& b : buffers) Store(b, na, replay.get());
  for (int i = 0; i < n; ++i) agent->EndEpisode();
  for (int i = 0; i < n; ++i) {
    FinishRecord(buffers[i].steps, sums, &recs[i]);
    recs[i].wall_time_s =
        wall_before +
        std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
    history.push_back(recs[i]);
  }
  episodes_done += n;
  return true;
}

}  // namespace uavrelay::rl
