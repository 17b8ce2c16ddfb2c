// Every registered scenario (each density, both math modes) passes the same random-action checks.
#include <gtest/gtest.h>

#include <cmath>

#include "sratrl/core/rng.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"

namespace sratrl::env {
namespace {

struct Variant {
  std::string scenario, density, math;
};

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  for (const std::string& name : ScenarioNames()) {
    for (const std::string math : {"simd", "exact"}) {
      if (ScenarioDefaults(name).traffic == "density") {
        for (const std::string d : {"low", "medium", "high"}) v.push_back({name, d, math});
      } else {
        v.push_back({name, "", math});
      }
    }
  }
  return v;
}

class ScenarioConformance : public ::testing::TestWithParam<Variant> {};

TEST_P(ScenarioConformance, RandomEpisodesRespectTheDeclaredSpaces) {
  EnvConfig c = ScenarioDefaults(GetParam().scenario);
  if (!GetParam().density.empty()) ApplyOverride(&c, "density=" + GetParam().density);
  ApplyOverride(&c, "math=" + GetParam().math);
  HighwayEnv e(c);
  const auto [r_lo, r_hi] = e.reward_range();
  Pcg64 rng(11);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  ASSERT_EQ(e.obs_size(), c.observation_vehicles * kObsFeatures);
  int episodes = 0, steps_total = 0;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    e.Reset(seed, obs.data());
    int steps = 0;
    StepResult r;
    do {
      r = e.Step(static_cast<int>(rng.Integers(kNumActions)), obs.data());
      ++steps;
      for (float o : obs) {
        ASSERT_TRUE(std::isfinite(o));
        ASSERT_GE(o, -1.0f);
        ASSERT_LE(o, 1.0f);
      }
      EXPECT_EQ(obs[0], 1.0f) << "the ego row is always present";
      ASSERT_TRUE(e.StateFinite()) << "NaN or Inf in a vehicle state at step " << steps;
      EXPECT_GE(r.cost, 0.0);
      EXPECT_LE(r.cost, 1.0);
      EXPECT_GE(r.reward, r_lo - 1e-12);
      EXPECT_LE(r.reward, r_hi + 1e-12);
      ASSERT_LE(steps, e.max_episode_steps());
    } while (!r.terminated && !r.truncated);
    if (r.truncated && !r.terminated) {
      EXPECT_EQ(steps, e.max_episode_steps());
    }
    ++episodes;
    steps_total += steps;
  }
  EXPECT_EQ(episodes, 6);
  EXPECT_GT(steps_total, 6);
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, ScenarioConformance, ::testing::ValuesIn(Variants()),
                         [](const ::testing::TestParamInfo<Variant>& param_info) {
                           std::string n =
                               param_info.param.scenario + "_" + param_info.param.density + "_" + param_info.param.math;
                           for (char& ch : n) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace sratrl::env
