// VectorEnvironment (vector_env.hpp): N environments on OpenMP threads.
//
// Every environment owns its state and random streams, so the results do
// not depend on the thread count or the schedule: they equal N environments
// (seeds config.seed + i) stepped one after another. Exceptions thrown on a
// worker thread are caught there and the first one (lowest index) is
// rethrown on the calling thread after the loop.
//
// OpenBLAS (the pthreads build) runs the PCA's larger products on its own
// thread pool, whose workers then spin for a while: inside our parallel loop
// they took the cores from the other environments (2 environments on 2
// threads ran at 0.3x the speed of one at 16 x 16 cells, 1.85x with OpenBLAS
// on one thread). The loops therefore run with OpenBLAS limited to one
// thread (SingleThreadedBlas, runtime.hpp), restored afterwards; this setting is process-wide, so
// avoid stepping a VectorEnvironment while another thread relies on multi-threaded OpenBLAS.
#include "uavrelay/env/vector_env.hpp"

#include <omp.h>

#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/runtime.hpp"
#include "uavrelay/thread_limits.hpp"

namespace uavrelay {

namespace {

void RethrowFirst(const std::vector<std::exception_ptr>& errors) {
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace

VectorEnvironment::VectorEnvironment(const Config& config, int num_envs, int num_threads)
    : num_threads_(num_threads) {
  if (num_envs < 1) {
    throw std::invalid_argument("num_envs: must be >= 1, got " + std::to_string(num_envs));
  }
  RequireThreadCount("num_threads", num_threads);
  if (num_threads_ == 0) num_threads_ = omp_get_max_threads();
  config.Validate();  // once, with the caller's message, before any thread
  // Construction (terrain, PCA warm-up) is the slow part: build in parallel.
  std::vector<std::optional<Environment>> built(num_envs);
  std::vector<std::exception_ptr> errors(num_envs);
  const SingleThreadedBlas blas(num_threads_ > 1 && num_envs > 1);
#pragma omp parallel for num_threads(num_threads_) schedule(dynamic, 1)
  for (int i = 0; i < num_envs; ++i) {
    try {
      // Scenarios differ (seed + i); terrain and PCA basis are shared, so
      // observations have one shape and one encoding across environments.
      Config c = config;
      c.seed = config.seed + i;
      // A synthetic split fixes its own seeds; otherwise the shared terrain is
      // environment 0's.
      if (!SplitFixesTerrainSeeds(config.env.terrain)) {
        c.env.terrain.seed = config.env.terrain.seed.value_or(config.seed);
      }
      built[i].emplace(c, static_cast<std::uint64_t>(config.seed));
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  RethrowFirst(errors);
  envs_.reserve(num_envs);
  for (std::optional<Environment>& e : built) envs_.push_back(std::move(*e));
  rewards_.assign(num_envs, 0.0);
  terminated_.assign(num_envs, 0);
  truncated_.assign(num_envs, 0);
  infos_.resize(num_envs);
  finals_.resize(num_envs);
}

void VectorEnvironment::Reset(std::optional<std::uint64_t> seed) {
  const int n = num_envs();
  std::vector<std::exception_ptr> errors(n);
  const SingleThreadedBlas blas(num_threads_ > 1 && n > 1);
#pragma omp parallel for num_threads(num_threads_) schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    try {
      envs_[i].Reset(seed ? std::optional<std::uint64_t>(*seed + i) : std::nullopt);
      infos_[i] = envs_[i].info();
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  RethrowFirst(errors);
  rewards_.assign(n, 0.0);
  terminated_.assign(n, 0);
  truncated_.assign(n, 0);
}

void VectorEnvironment::Step(const float* actions, std::size_t size) {
  const int n = num_envs();
  const int as = envs_.front().action_size();
  const std::size_t expected = static_cast<std::size_t>(n) * as;
  // Validate everything first, so that a bad action steps no environment.
  for (int i = 0; i < n; ++i) {
    if (envs_[i].needs_reset()) {
      throw std::logic_error("VectorEnvironment.step: call reset() first");
    }
  }
  if (size != expected) {
    throw std::invalid_argument("actions: must have " + std::to_string(expected) + " values (" +
                                std::to_string(n) + " environments x " + std::to_string(as) +
                                "), got " + std::to_string(size));
  }
  if (actions == nullptr) {
    throw std::invalid_argument("actions: null pointer");
  }
  for (std::size_t k = 0; k < size; ++k) {
    if (!std::isfinite(actions[k])) {
      throw std::invalid_argument("actions[" + std::to_string(k / as) + "][" +
                                  std::to_string(k % as) + "]: must be finite, got " +
                                  FormatValue(actions[k]));
    }
  }
  std::vector<std::exception_ptr> errors(n);
  const SingleThreadedBlas blas(num_threads_ > 1 && n > 1);
#pragma omp parallel for num_threads(num_threads_) schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    try {
      Environment& env = envs_[i];
      const Environment::StepResult r = env.Step(actions + static_cast<std::size_t>(i) * as, as);
      rewards_[i] = r.reward;
      terminated_[i] = r.terminated;
      truncated_[i] = r.truncated;
      infos_[i] = r.info;  // the step's info, before an autoreset
      if (r.terminated || r.truncated) {
        finals_[i] = env.observation();
        env.Reset();
      }
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  RethrowFirst(errors);
}

}  // namespace uavrelay
