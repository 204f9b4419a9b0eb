// TrainOptions: defaults, validation and the YAML `train:` section.
#include "uavrelay/config/train_options.hpp"

#include <gtest/gtest.h>

#include <string>

#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay {
namespace {

using uavrelay::test::MessageOf;

TEST(TrainOptionsTest, DefaultsArePaperAndOurs) {
  const TrainOptions o = TrainOptionsFromYaml("");
  EXPECT_EQ(o.episodes, 500);  // Fig. 4
  EXPECT_EQ(o.eval_every, 10);
  EXPECT_EQ(o.eval_episodes, 1);
  EXPECT_EQ(o.checkpoint_every, 10);
  EXPECT_TRUE(o.tune_allocator);  // the trainer and the CLI tune by default
  EXPECT_TRUE(o == TrainOptions{});
}

TEST(TrainOptionsTest, ReadsKeysAndRoundTrips) {
  const TrainOptions o = TrainOptionsFromYaml("episodes: 20\neval_every: 0\ncheckpoint_every: 5\n");
  EXPECT_EQ(o.episodes, 20);
  EXPECT_EQ(o.eval_every, 0);
  EXPECT_EQ(o.checkpoint_every, 5);
  EXPECT_TRUE(TrainOptionsFromYaml(TrainOptionsToYaml(o)) == o);
  const TrainOptions untuned = TrainOptionsFromYaml("tune_allocator: false\n");
  EXPECT_FALSE(untuned.tune_allocator);
  EXPECT_FALSE(untuned == TrainOptions{});
  EXPECT_NE(TrainOptionsToYaml(untuned).find("tune_allocator: false\n"), std::string::npos);
  EXPECT_TRUE(TrainOptionsFromYaml(TrainOptionsToYaml(untuned)) == untuned);
  // Through the configuration's overrides (the CLI's --set).
  const Config c = DefaultConfig({"train.episodes=7", "train.eval_episodes=3"});
  const TrainOptions p = TrainOptionsFromYaml(c.extra_sections.at("train"));
  EXPECT_EQ(p.episodes, 7);
  EXPECT_EQ(p.eval_episodes, 3);
}

TEST(TrainOptionsTest, BadKeysAndValuesNameThePath) {
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("episodes: 0"); }),
            "train.episodes: must be >= 1, got 0");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("eval_episodes: 0"); }),
            "train.eval_episodes: must be >= 1, got 0");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("checkpoint_every: -2"); }),
            "train.checkpoint_every: must be >= 0, got -2");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("episodes: 1.5"); }),
            "train.episodes: expected an integer, got '1.5' (line 1, column 1)");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("eval_evry: 3"); }),
            "train.eval_evry: unknown key (did you mean train.eval_every?) (line 1, column 1)");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("tune_allocator: 2"); }),
            "train.tune_allocator: expected true or false, got '2' (line 1, column 1)");
  EXPECT_EQ(MessageOf([] { TrainOptionsFromYaml("[1, 2]"); }),
            "train: expected a mapping, got a sequence (line 1, column 1)");
}

}  // namespace
}  // namespace uavrelay
