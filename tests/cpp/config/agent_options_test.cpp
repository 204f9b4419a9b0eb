// AgentOptions: the default learning setting, validation messages, the YAML `agent:`
// section with per-algorithm keys, and configs/paper.yaml.
#include "uavrelay/config/agent_options.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "uavrelay/config/config.hpp"

namespace uavrelay {
namespace {

std::string ErrorOf(const std::string& yaml, const std::string& algorithm = "etd3") {
  try {
    AgentOptionsFromYaml(yaml, algorithm);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// One learning setting for the three algorithms (docs/learning.md); Table
// 3's rates are in configs/paper.yaml (ShippedConfigsLoad checks them).
TEST(AgentOptionsTest, DefaultsAreTheLearnableSetting) {
  const AgentOptions td3 = DefaultsFor("td3");
  const AgentOptions pca = DefaultsFor("td3_pca");
  const AgentOptions etd3 = DefaultsFor("etd3");
  for (const AgentOptions* o : {&td3, &pca, &etd3}) {
    EXPECT_EQ(o->actor_lr, 3e-4);
    EXPECT_EQ(o->critic_lr, 3e-4);
    EXPECT_EQ(o->gamma, 0.99);
    EXPECT_EQ(o->preactivation_penalty, 0.1);
    EXPECT_EQ(o->batch_size, 256);
    EXPECT_EQ(o->tau, 0.005);
    EXPECT_EQ(o->policy_noise, 0.2);
    EXPECT_EQ(o->noise_clip, 0.5);
    EXPECT_EQ(o->policy_delay, 2);
    EXPECT_EQ(o->exploration_noise, 0.1);
    EXPECT_EQ(o->warmup_hold_steps, 10);
    EXPECT_EQ(o->warmup_start, "random");
    EXPECT_EQ(o->reward_shaping, "none");
    EXPECT_EQ(o->conv_channels, (std::vector<int>{32, 64, 64}));
    EXPECT_EQ(o->conv_kernels, (std::vector<int>{4, 2, 1}));
    EXPECT_EQ(o->conv_strides, (std::vector<int>{2, 1, 1}));
    EXPECT_EQ(o->dense, (std::vector<int>{512, 256, 256}));
    EXPECT_EQ(o->leaky_slope, 0.01);
    EXPECT_NO_THROW(o->Validate());
  }
  // The E-TD3 switches.
  EXPECT_FALSE(td3.per || td3.huber || pca.per || pca.huber);
  EXPECT_EQ(td3.noise_decay, 1.0);
  EXPECT_TRUE(etd3.per && etd3.huber);
  EXPECT_EQ(etd3.noise_decay, 0.99);
  EXPECT_EQ(etd3.per_alpha, 0.6);
  EXPECT_EQ(etd3.per_beta0, 0.4);
  EXPECT_EQ(etd3.huber_delta, 1.0);
  EXPECT_EQ(td3.observation, "raw");
  EXPECT_EQ(pca.observation, "pca");
  EXPECT_EQ(etd3.observation, "pca_stack");
  EXPECT_EQ(AgentOptions(), td3);
  EXPECT_THROW(DefaultsFor("ddpg"), std::invalid_argument);
}

TEST(AgentOptionsTest, ValidateNamesTheField) {
  AgentOptions o = DefaultsFor("td3");
  o.actor_lr = -1;
  try {
    o.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "agent.actor_lr: must be > 0, got -1");
  }
  o = DefaultsFor("td3");
  o.gamma = 1.5;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = DefaultsFor("td3");
  o.conv_kernels = {4, 2};
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = DefaultsFor("td3");
  o.dense = {512, 0};
  try {
    o.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "agent.dense[1]: must be >= 1, got 0");
  }
}

TEST(AgentOptionsTest, GeneralThenPerAlgorithmKeys) {
  const std::string yaml =
      "etd3:\n"
      "  actor_lr: 2.0e-5\n"
      "  per: false\n"
      "td3:\n"
      "  actor_lr: 0.5\n"
      "batch_size: 64\n"
      "actor_lr: 0.25\n"
      "td3_pca.gamma: 0.9\n"
      "dense: [64, 32]\n";
  const AgentOptions etd3 = AgentOptionsFromYaml(yaml, "etd3");
  EXPECT_EQ(etd3.actor_lr, 2e-5);  // the algorithm's key wins, whatever the order
  EXPECT_FALSE(etd3.per);          // a one-line ablation
  EXPECT_TRUE(etd3.huber);
  EXPECT_EQ(etd3.batch_size, 64);
  EXPECT_EQ(etd3.dense, (std::vector<int>{64, 32}));
  EXPECT_EQ(etd3.gamma, 0.99);  // the default: not named in the text
  const AgentOptions td3 = AgentOptionsFromYaml(yaml, "td3");
  EXPECT_EQ(td3.actor_lr, 0.5);
  EXPECT_EQ(td3.batch_size, 64);
  const AgentOptions pca = AgentOptionsFromYaml(yaml, "td3_pca");
  EXPECT_EQ(pca.actor_lr, 0.25);
  EXPECT_EQ(pca.gamma, 0.9);
  EXPECT_EQ(AgentOptionsFromYaml("", "td3_pca"), DefaultsFor("td3_pca"));
  EXPECT_EQ(AgentOptionsFromYaml("etd3:\n", "etd3"), DefaultsFor("etd3"));
}

// Messages as the configuration's reader words them (yaml_field_test.cpp
// has the table across sections); here the section text's own lines.
TEST(AgentOptionsTest, UnknownKeysAndBadValuesNameThePath) {
  EXPECT_EQ(ErrorOf("etd3:\n  actr_lr: 1.0\n"),
            "agent.etd3.actr_lr: unknown key (did you mean agent.etd3.actor_lr?) "
            "(line 2, column 3)");
  EXPECT_EQ(ErrorOf("bogus: 1\n"), "agent.bogus: unknown key (line 1, column 1)");
  EXPECT_EQ(ErrorOf("ddpg:\n  actor_lr: 1.0\n"), "agent.ddpg: unknown key (line 1, column 1)");
  EXPECT_EQ(ErrorOf("batch_size: 1.5\n"),
            "agent.batch_size: expected an integer, got '1.5' (line 1, column 1)");
  EXPECT_EQ(ErrorOf("dense: [64, x]\n"),
            "agent.dense[1]: expected an integer, got 'x' (line 1, column 13)");
  EXPECT_EQ(ErrorOf("etd3: 3\n"), "agent.etd3: expected a mapping, got '3' (line 1, column 1)");
  EXPECT_EQ(ErrorOf("actor_lr: -1\n"), "agent.actor_lr: must be > 0, got -1");
  EXPECT_EQ(ErrorOf("[1, 2]\n"), "agent: expected a mapping, got a sequence (line 1, column 1)");
  // Keys of other algorithms are type-checked too.
  EXPECT_EQ(ErrorOf("td3: {gamma: high}\n", "etd3"),
            "agent.td3.gamma: expected a number, got 'high' (line 1, column 7)");
  EXPECT_NE(ErrorOf("a: [\n"), "");
  EXPECT_THROW(AgentOptionsFromYaml("", "sac"), std::invalid_argument);
}

TEST(AgentOptionsTest, YamlRoundTrip) {
  AgentOptions o = DefaultsFor("etd3");
  o.dense = {64, 32};
  o.per_eps = 1e-5;
  o.seed = 12345678901234ull;
  o.observation = "pca";
  const std::string yaml = AgentOptionsToYaml(o);
  EXPECT_EQ(AgentOptionsFromYaml(yaml, "etd3"), o) << yaml;
  EXPECT_EQ(AgentOptionKeys().front(), "observation");
}

TEST(AgentOptionsTest, PaperYamlAgentSectionParses) {
  const Config config = LoadConfig(std::string(UAVRELAY_SOURCE_DIR) + "/configs/paper.yaml");
  const auto it = config.extra_sections.find("agent");
  ASSERT_NE(it, config.extra_sections.end());
  for (const std::string& algorithm : AgentAlgorithms()) {
    const AgentOptions o = AgentOptionsFromYaml(it->second, algorithm);
    // Table 3 as printed.
    const double actor = algorithm == "etd3" ? 1e-5 : 1e-3;
    const double critic = algorithm == "td3" ? 4e-4 : algorithm == "td3_pca" ? 5e-4 : 6.4e-4;
    EXPECT_EQ(o.actor_lr, actor) << algorithm;
    EXPECT_EQ(o.critic_lr, critic) << algorithm;
    EXPECT_EQ(o.gamma, algorithm == "td3" ? 0.99 : 0.95) << algorithm;
    EXPECT_EQ(o.batch_size, 100);
    EXPECT_EQ(o.tau, 0.005);
    EXPECT_EQ(o.preactivation_penalty, 0.0);
  }
  // An override reaching into the section, as the CLI's --set does.
  const Config c2 = WithOverrides(config, {"agent.etd3.actor_lr=3e-5"});
  EXPECT_EQ(AgentOptionsFromYaml(c2.extra_sections.at("agent"), "etd3").actor_lr, 3e-5);
}

}  // namespace
}  // namespace uavrelay
