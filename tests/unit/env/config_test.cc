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
  EXPECT_EQ(c.density, "custom") << "a preset whose spacing is overridden is that preset no longer";
  EXPECT_EQ(c.spacing_ds, 15.0) << "explicit keys win over the preset";
  EXPECT_EQ(c.spacing_zeta, 0.8) << "zeta from the high preset";
  EXPECT_EQ(c.lanes, 3);
  EXPECT_EQ(c.lane_width, 5.0) << "the rest comes from the scenario preset";
}

TEST(EnvConfigTest, ADensityLabelStaysOnlyWhileItsSpacingDoes) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "density=high");
  ApplyOverride(&c, "lanes=3");
  EXPECT_EQ(c.density, "high") << "keys other than the spacing keep the label";
  ApplyOverride(&c, "spacing_zeta=0.5");
  EXPECT_EQ(c.density, "custom");
  EXPECT_EQ(ParseEnvConfig("scenario = \"lanechange\"\ndensity = \"low\"\nspacing_ds = 40\n").density, "low")
      << "a key equal to the preset's value changes nothing";
  EXPECT_EQ(ParseEnvConfig(ToToml(c)).density, "custom");
}

TEST(EnvConfigTest, ADensityPresetOnTrafficWithoutDensityIsRefused) {
  EXPECT_NE(ErrorOf("scenario = \"highway-v0\"\ndensity = \"low\"").find("density 'low' does nothing here"),
            std::string::npos);
  EnvConfig c = ScenarioDefaults("highway-v0");
  EXPECT_NE(testing::InputErrorOf([&] {
              ApplyOverride(&c, "density=high");
              Validate(c);
            }).find("traffic is \"highway-env\""),
            std::string::npos);
}

// toml++ recursed once per dotted part (a 10^5-part key was a SIGSEGV); the text is bounded before parsing.
TEST(EnvConfigTest, KeysAndNestingBeyondTheBoundsAreRefusedBeforeParsing) {
  std::string key = "a";
  for (int k = 0; k < 100000; ++k) key += ".a";
  EXPECT_NE(ErrorOf(key + " = 1").find("test.toml:1: a key or table header of more than 16 dotted parts"),
            std::string::npos);
  EXPECT_NE(ErrorOf("lanes = 3\n[" + key + "]\n").find("test.toml:2: a key or table header"), std::string::npos);
  EXPECT_NE(ErrorOf("x = " + std::string(100000, '[')).find("nested more than 32 deep"), std::string::npos);
  EXPECT_NE(ErrorOf("x = {" + key + " = 1}").find("dotted parts"), std::string::npos) << "keys in inline tables";
  EXPECT_NE(ErrorOf(std::string(2 << 20, '#')).find("bytes is not a config file"), std::string::npos);
  // Within the bounds nothing changes: dots and brackets inside strings, comments and numbers do not count.
  const std::string dots(200, '.');
  EXPECT_EQ(ErrorOf("scenario = \"lanechange\" # " + dots + "[[[[\nduration = 12.5\n"), "");
  EXPECT_NE(ErrorOf("scenario = \"" + dots + "\"").find("unknown scenario"), std::string::npos);
  EXPECT_NE(ErrorOf("scenario = \"\"\"\n" + dots + "\n\"\"\"").find("unknown scenario"), std::string::npos);
  EXPECT_NE(ErrorOf("a.b.c = [[1, 2], [3]]").find("unknown key 'a'"), std::string::npos) << "parsed: within bounds";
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
