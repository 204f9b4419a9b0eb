// PrioritizedReplayMemory (replay/prioritized_replay.hpp): sampling frequencies
// follow the priorities (seeded chi-square test), importance weights equal
// the formula, beta annealing, duplicate and stale indices, new samples at
// the running max, overwritten slots, stacks still equal the naive ones,
// save/load round trips, bad input.
#include "uavrelay/replay/prioritized_replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "replay/replay_reference.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
namespace {

using testing_replay::EpisodeDriver;
using testing_replay::ExpectRowMatches;

const char kMagic[8] = {'T', 'E', 'S', 'T', 'P', 'E', 'R', '1'};

ReplayOptions Small(std::int64_t capacity, int depth) {
  return testing_replay::SmallOptions(capacity, depth, 2, 2, 3, 2);
}

using uavrelay::test::MessageOf;

std::string Saved(const ReplayMemory& m) { return testing_replay::SavedBytes(m, kMagic); }

// One episode of n steps (absolute transition indices 1..n).
void OneEpisode(PrioritizedReplayMemory& m, int n) {
  const ReplayOptions& o = m.options();
  std::vector<float> f(o.frame_size(), 0.0f), v(o.vector_size, 0.0f), a(o.action_size, 0.0f);
  m.AddFirst(f.data(), v.data());
  for (int i = 1; i <= n; ++i) {
    f[0] = static_cast<float>(i);
    m.Add(a.data(), static_cast<float>(i), false, f.data(), v.data());
  }
}

TEST(PrioritizedReplayTest, DefaultsAreThePapers) {
  PrioritizedReplayOptions o;
  EXPECT_EQ(o.alpha, 0.6);
  EXPECT_EQ(o.epsilon, 1e-6);
  EXPECT_EQ(o.beta.beta0, 0.4);
  EXPECT_EQ(o.beta.beta_final, 1.0);
  PrioritizedReplayMemory m(Small(10, 4));
  EXPECT_TRUE(m.prioritized());
  EXPECT_EQ(m.max_priority(), 1.0);
  EXPECT_DOUBLE_EQ(m.PriorityOf(-0.5), std::pow(0.5 + 1e-6, 0.6));
}

// 100k draws over 40 transitions with priorities spread ~1:80 (|delta| from
// 0.1 to 160); the chi-square statistic (39 degrees of freedom; 99.99%
// quantile about 78) stays inside a generous bound, and every frequency is
// near p_i / sum. Stratification only lowers the variance.
TEST(PrioritizedReplayTest, SamplingFrequenciesMatchPriorities) {
  PrioritizedReplayMemory m(Small(64, 4));
  const int n = 40;
  OneEpisode(m, n);
  std::vector<std::int64_t> idx;
  std::vector<float> td;
  for (int i = 1; i <= n; ++i) {
    idx.push_back(i);
    td.push_back(static_cast<float>(i * i) * (i % 2 ? 1.0f : -1.0f) * 0.1f);
  }
  m.UpdatePriorities(idx, td);
  double total = 0.0;
  for (int i = 1; i <= n; ++i) total += m.priority(i);
  EXPECT_NEAR(m.total_priority(), total, 1e-12 * total);
  std::map<std::int64_t, int> counts;
  std::mt19937_64 rng(2024);
  ReplayBatch batch;
  const int batches = 2500, b = 40;  // batch <= size()
  for (int k = 0; k < batches; ++k) {
    m.Sample(b, rng, batch);
    for (int i = 0; i < b; ++i) ++counts[batch.indices[i]];
  }
  double chi2 = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double expected = batches * b * m.priority(i) / total;
    chi2 += std::pow(counts[i] - expected, 2) / expected;
    EXPECT_NEAR(counts[i], expected, 5 * std::sqrt(expected) + 5) << i;
  }
  EXPECT_EQ(counts.count(0), 0u);  // the episode start
  EXPECT_LT(chi2, 90.0) << "chi-square";
  std::cout << "[ chi2     ] " << chi2 << " over " << n << " cells\n";
}

// The formula by hand: alpha 1 (p = |delta| + eps), N = 4, beta 0.4.
TEST(PrioritizedReplayTest, ImportanceWeightsEqualTheFormula) {
  PrioritizedReplayOptions po;
  po.alpha = 1.0;
  po.beta.steps = 0;
  po.beta.beta_final = 0.4;  // constant beta 0.4
  PrioritizedReplayMemory m(Small(16, 1), po);
  OneEpisode(m, 4);
  m.UpdatePriorities({1, 2, 3, 4}, {1.0f, -2.0f, 3.0f, -4.0f});
  const double eps = 1e-6;
  const double p[5] = {0, 1 + eps, 2 + eps, 3 + eps, 4 + eps};
  const double total = 10 + 4 * eps;
  EXPECT_DOUBLE_EQ(m.total_priority(), total);
  std::mt19937_64 rng(8);
  ReplayBatch batch;
  for (int k = 0; k < 50; ++k) {
    m.Sample(4, rng, batch);
    double w[4], max_w = 0;
    for (int i = 0; i < 4; ++i) {
      w[i] = std::pow(4 * p[batch.indices[i]] / total, -0.4);
      max_w = std::max(max_w, w[i]);
    }
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(batch.weights[i], w[i] / max_w, 1e-6);
    }
  }
  // Stratified over 4 segments of 2.5: segment 0 is always index 1 or 2, the
  // last always 4; with index 1 present its weight is the max, and index 4's
  // is (1/4)^0.4 = 0.574349...
  for (int k = 0; k < 20; ++k) {
    m.Sample(4, rng, batch);
    EXPECT_LE(batch.indices[0], 2);
    EXPECT_EQ(batch.indices[3], 4);
    if (batch.indices[0] == 1) {
      EXPECT_FLOAT_EQ(batch.weights[0], 1.0f);
      EXPECT_NEAR(batch.weights[3], 0.5743491774985175, 1e-6);
    }
  }
}

TEST(PrioritizedReplayTest, BetaAnnealsLinearlyPerSampleCall) {
  BetaSchedule s{0.4, 1.0, 100};
  EXPECT_DOUBLE_EQ(s.Value(0), 0.4);
  EXPECT_DOUBLE_EQ(s.Value(50), 0.7);
  EXPECT_DOUBLE_EQ(s.Value(100), 1.0);
  EXPECT_DOUBLE_EQ(s.Value(1000), 1.0);
  EXPECT_DOUBLE_EQ((BetaSchedule{0.4, 1.0, 0}).Value(0), 1.0);
  PrioritizedReplayOptions po;
  po.alpha = 1.0;
  po.beta = BetaSchedule{0.4, 1.0, 4};
  PrioritizedReplayMemory m(Small(16, 2), po);
  OneEpisode(m, 3);
  m.UpdatePriorities({1, 2, 3}, {1.0f, 5.0f, 9.0f});
  std::mt19937_64 rng(1);
  ReplayBatch batch;
  for (int call = 0; call < 7; ++call) {
    const double beta = m.beta();
    EXPECT_DOUBLE_EQ(beta, std::min(1.0, 0.4 + 0.6 * call / 4.0));
    m.Sample(3, rng, batch);
    EXPECT_EQ(m.sample_calls(), call + 1);
    double w[3], max_w = 0;
    for (int i = 0; i < 3; ++i) {
      w[i] = std::pow(3 * m.priority(batch.indices[i]) / m.total_priority(), -beta);
      max_w = std::max(max_w, w[i]);
    }
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(batch.weights[i], w[i] / max_w, 1e-6);
  }
}

TEST(PrioritizedReplayTest, DuplicateIndicesTakeTheLargestError) {
  PrioritizedReplayMemory m(Small(16, 1));
  OneEpisode(m, 3);
  m.UpdatePriorities({2, 1, 2, 2}, {0.5f, 0.1f, -3.0f, 1.0f});
  EXPECT_DOUBLE_EQ(m.priority(2), m.PriorityOf(3.0));
  EXPECT_DOUBLE_EQ(m.priority(1), m.PriorityOf(0.1f));
  m.UpdatePriorities({2, 2}, {-0.2f, 0.01f});  // order does not matter
  EXPECT_DOUBLE_EQ(m.priority(2), m.PriorityOf(0.2f));
  // A failed call changes nothing.
  EXPECT_THROW(m.UpdatePriorities({1, 3}, {4.0f, std::nanf("")}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(m.priority(1), m.PriorityOf(0.1f));
}

TEST(PrioritizedReplayTest, NewTransitionsGetTheRunningMax) {
  PrioritizedReplayMemory m(Small(32, 2));
  OneEpisode(m, 3);
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(m.priority(i), 1.0);
  EXPECT_EQ(m.priority(0), 0.0);  // the start
  m.UpdatePriorities({1, 2, 3}, {0.01f, 20.0f, 0.1f});
  const double big = m.PriorityOf(20.0);
  EXPECT_EQ(m.max_priority(), big);
  EXPECT_EQ(m.max_stored_priority(), big);
  m.UpdatePriorities({2}, {0.0f});  // the running max does not decrease
  EXPECT_EQ(m.max_priority(), big);
  EXPECT_LT(m.max_stored_priority(), big);
  std::vector<float> f(4, 0.0f), v(3, 0.0f), a(2, 0.0f);
  m.Add(a.data(), 0.0f, false, f.data(), v.data());
  EXPECT_EQ(m.priority(4), big);
  // Small errors alone never lower it below the initial 1.0.
  PrioritizedReplayMemory fresh(Small(8, 1));
  OneEpisode(fresh, 2);
  fresh.UpdatePriorities({1, 2}, {0.001f, 0.002f});
  EXPECT_EQ(fresh.max_priority(), 1.0);
}

// Wrap-around: overwritten slots get new priorities, starts and transitions
// that lost their history have 0, the total is the sum over sampleable
// ones, and sampled rows still equal the naive reference.
TEST(PrioritizedReplayTest, RingWrapKeepsPrioritiesConsistent) {
  for (int depth : {1, 4}) {
    PrioritizedReplayMemory m(Small(9, depth));
    EpisodeDriver driver(m, 31 + depth);
    std::mt19937_64 rng(6);
    ReplayBatch batch;
    for (std::int64_t slots = 3; slots < 300; slots += 5) {
      driver.Run(slots, 5);
      ASSERT_EQ(m.size(), static_cast<std::int64_t>(driver.SampleableIndices().size()));
      double total = 0.0;
      const std::int64_t lo = m.steps_written() - std::min<std::int64_t>(m.steps_written(), 9);
      for (std::int64_t a = lo; a < m.steps_written(); ++a) {
        EXPECT_EQ(m.priority(a) > 0.0, driver.Sampleable(a)) << a;
        total += m.priority(a);
      }
      EXPECT_NEAR(m.total_priority(), total, 1e-9 * (1 + total));
      if (m.size() == 0) continue;
      const int b = static_cast<int>(std::min<std::int64_t>(m.size(), 6));
      m.Sample(b, rng, batch);
      std::vector<float> td;
      for (int i = 0; i < b; ++i) {
        ExpectRowMatches(batch, i, driver, m.options());
        td.push_back(static_cast<float>(batch.indices[i] % 7) - 3.0f);
      }
      m.UpdatePriorities(batch.indices, td);
      // New transitions written now get max_priority().
      const double max_p = m.max_priority();
      driver.Run(m.steps_written() + 1, 5);
      const std::int64_t last = m.steps_written() - 1;
      if (driver.Sampleable(last)) {
        EXPECT_EQ(m.priority(last), max_p);
      }
    }
  }
}

TEST(PrioritizedReplayTest, StaleIndicesAreSkipped) {
  PrioritizedReplayMemory m(Small(6, 1));
  OneEpisode(m, 3);
  std::mt19937_64 rng(0);
  ReplayBatch batch;
  m.Sample(3, rng, batch);
  OneEpisode(m, 5);  // overwrites every slot
  const double before = m.total_priority();
  m.UpdatePriorities(batch.indices, std::vector<float>(3, 50.0f));
  EXPECT_EQ(m.total_priority(), before);
}

TEST(PrioritizedReplayTest, SaveLoadRoundTripsExactly) {
  PrioritizedReplayOptions po;
  po.alpha = 0.7;
  po.epsilon = 1e-4;
  po.beta = BetaSchedule{0.3, 0.9, 50};
  for (std::int64_t slots : {0, 4, 17, 60}) {
    PrioritizedReplayMemory m(Small(17, 4), po);
    EpisodeDriver driver(m, 12);
    driver.Run(slots, 6);
    std::mt19937_64 rng(2);
    ReplayBatch batch;
    if (m.size() > 2) {
      m.Sample(3, rng, batch);
      m.UpdatePriorities(batch.indices, {0.3f, -7.0f, 2.0f});
    }
    const std::string bytes = Saved(m);
    ByteReader in(bytes, kMagic, 1, "per.bin");
    PrioritizedReplayMemory loaded = PrioritizedReplayMemory::Load(in);
    in.ExpectEnd();
    EXPECT_EQ(Saved(loaded), bytes);
    EXPECT_EQ(loaded.total_priority(), m.total_priority());
    EXPECT_EQ(loaded.max_priority(), m.max_priority());
    EXPECT_EQ(loaded.beta(), m.beta());
    EXPECT_EQ(loaded.prioritized_options().epsilon, 1e-4);
    if (m.size() > 2) {
      std::mt19937_64 r1(9), r2(9);
      ReplayBatch b1, b2;
      m.Sample(3, r1, b1);
      loaded.Sample(3, r2, b2);
      EXPECT_EQ(b1.indices, b2.indices);
      EXPECT_EQ(b1.weights, b2.weights);
      EXPECT_EQ(b1.maps, b2.maps);
    }
    // Dispatch by kind, and kind mismatches are errors.
    ByteReader any(bytes, kMagic, 1, "per.bin");
    std::unique_ptr<ReplayMemory> p = LoadReplayMemory(any);
    EXPECT_TRUE(p->prioritized());
    EXPECT_TRUE(Saved(*p) == bytes);
    ByteReader wrong(bytes, kMagic, 1, "per.bin");
    EXPECT_NE(MessageOf<Error>([&] {
                ReplayMemory::Load(wrong);
              }).find("per.bin: the replay memory is prioritized"),
              std::string::npos);
  }
  ReplayMemory uniform(Small(5, 1));
  const std::string ub = Saved(uniform);
  ByteReader u1(ub, kMagic, 1, "u.bin");
  EXPECT_FALSE(LoadReplayMemory(u1)->prioritized());
  ByteReader u2(ub, kMagic, 1, "u.bin");
  EXPECT_THROW(PrioritizedReplayMemory::Load(u2), Error);
}

TEST(PrioritizedReplayTest, BadInputThrows) {
  auto options = [](auto edit) {
    PrioritizedReplayOptions o;
    edit(o);
    return o;
  };
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              PrioritizedReplayMemory(Small(8, 1),
                                      options([](PrioritizedReplayOptions& o) { o.alpha = -1; }));
            }).find("alpha: must be in [0, 10], got -1"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              PrioritizedReplayMemory(Small(8, 1),
                                      options([](PrioritizedReplayOptions& o) { o.epsilon = 0; }));
            }).find("epsilon"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              PrioritizedReplayMemory(
                  Small(8, 1), options([](PrioritizedReplayOptions& o) { o.beta.beta0 = 1.5; }));
            }).find("beta.beta0: must be in [0, 1], got 1.5"),
            std::string::npos);
  EXPECT_THROW(PrioritizedReplayMemory(
                   Small(8, 1), options([](PrioritizedReplayOptions& o) { o.beta.steps = -1; })),
               std::invalid_argument);
  EXPECT_THROW(PrioritizedReplayMemory(Small(1, 1)), std::invalid_argument);
  PrioritizedReplayMemory m(Small(8, 1));
  std::mt19937_64 rng(0);
  ReplayBatch batch;
  EXPECT_THROW(m.Sample(1, rng, batch), std::logic_error);
  OneEpisode(m, 2);
  EXPECT_THROW(m.Sample(3, rng, batch), std::invalid_argument);
  EXPECT_THROW(m.UpdatePriorities({0}, {1.0f}), std::invalid_argument);
  EXPECT_THROW(m.UpdatePriorities({9}, {1.0f}), std::out_of_range);
  EXPECT_THROW(m.UpdatePriorities({1}, {std::nanf("")}), std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay
