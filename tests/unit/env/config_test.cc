#include "sratrl/env/config.h"

#include <gtest/gtest.h>

#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "../../support/input_error.h"

namespace sratrl::env {
namespace {

std::string ErrorOf(const std::string& toml) {
  const std::string e = testing::InputErrorOf([&] { (void)ParseEnvConfig(toml, "test.toml"); });
  return e == "(no error)" ? "" : e;
}

TEST(EnvConfigTest, EveryScenarioRoundTripsThroughText) {
  for (const std::string& name : ScenarioNames()) {
    const EnvConfig c = ScenarioDefaults(name);
    EXPECT_EQ(c.scenario, name);
    const EnvConfig back = ParseEnvConfig(ToToml(c));
    EXPECT_EQ(back, c) << name << "\n" << ToToml(c);
    EXPECT_EQ(ToToml(back), ToToml(c));
  }
}

TEST(EnvConfigTest, FileStartsFromItsScenarioAndAppliesDensityThenKeys) {
  const EnvConfig c = ParseEnvConfig("scenario = \"lanechange\"\ndensity = \"high\"\nspacing_ds = 15\nlanes = 3\n");
  EXPECT_EQ(c.scenario, "lanechange");
  EXPECT_EQ(c.density, "high");
  EXPECT_EQ(c.spacing_ds, 15.0) << "explicit keys win over the preset";
  EXPECT_EQ(c.spacing_zeta, 0.8) << "zeta from the high preset";
  EXPECT_EQ(c.lanes, 3);
  EXPECT_EQ(c.lane_width, 5.0) << "the rest comes from the scenario preset";
}

TEST(EnvConfigTest, BadInputIsRejectedWithTheKeyNamed) {
  EXPECT_NE(ErrorOf("lanez = 3").find("unknown key 'lanez'"), std::string::npos);
  EXPECT_NE(ErrorOf("lanes = \"four\"").find("'lanes' must be an integer"), std::string::npos);
  EXPECT_NE(ErrorOf("lanes = 0").find("'lanes' = 0 is out of range [1, 16]"), std::string::npos);
  EXPECT_NE(ErrorOf("duration = -1").find("'duration'"), std::string::npos);
  EXPECT_NE(ErrorOf("reward = \"fast\"").find("'reward' = \"fast\" is not one of"), std::string::npos);
  EXPECT_NE(ErrorOf("scenario = \"nope\"").find("unknown scenario 'nope'"), std::string::npos);
  EXPECT_NE(ErrorOf("lanes = [").find("malformed TOML"), std::string::npos);
  EXPECT_NE(ErrorOf("policy_frequency = 20\nsimulation_frequency = 10").find("policy_frequency"), std::string::npos);
  EXPECT_NE(ErrorOf("offroad_terminal = 1").find("'offroad_terminal' must be true or false"), std::string::npos);
}

TEST(EnvConfigTest, OverridesParseTomlValuesAndBareWords) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "lanes=3");
  ApplyOverride(&c, "density=low");
  ApplyOverride(&c, "math=exact");
  ApplyOverride(&c, "duration=12.5");
  EXPECT_EQ(c.lanes, 3);
  EXPECT_EQ(c.density, "low");
  EXPECT_EQ(c.spacing_ds, 40.0);
  EXPECT_EQ(c.math, "exact");
  EXPECT_EQ(c.duration, 12.5);
  EXPECT_THROW(ApplyOverride(&c, "nokey=1"), InputError);
  EXPECT_THROW(ApplyOverride(&c, "lanes"), InputError);
}

TEST(EnvConfigTest, TimeLimitAccumulatesLikeHighwayEnv) {
  EnvConfig c = ScenarioDefaults("highway-v0");
  EXPECT_EQ(HighwayEnv(c).max_episode_steps(), 40);
  c.simulation_frequency = 10;
  c.policy_frequency = 5;
  c.duration = 30;
  EXPECT_EQ(HighwayEnv(c).max_episode_steps(), 151) << "150 additions of 0.2 fall short of 30";
}

}  // namespace
}  // namespace sratrl::env
