// Same seed and actions give bit-identical episodes; different seeds give different traffic; the batched env
// does not depend on the number of threads.
#include <gtest/gtest.h>

#include <cstring>

#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/batched_env.h"
#include "sratrl/env/registry.h"

namespace sratrl::env {
namespace {

struct Trace {
  std::vector<float> obs;
  std::vector<double> rewards, costs, state;
};

Trace RunTrace(const EnvConfig& c, std::uint64_t seed, int steps) {
  HighwayEnv e(c);
  Pcg64 actions(99);
  Trace t;
  t.obs = e.Reset(seed);
  for (int k = 0; k < steps; ++k) {
    StepResult r;
    const auto obs = e.Step(static_cast<int>(actions.Integers(kNumActions)), &r);
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    t.rewards.push_back(r.reward);
    t.costs.push_back(r.cost);
    if (r.terminated || r.truncated) t.obs.push_back(-7.0f), e.Reset();
  }
  const auto& tr = e.world().traffic();
  for (int i = 0; i < tr.size(); ++i) t.state.insert(t.state.end(), {tr.x[i], tr.y[i], tr.heading[i], tr.speed[i]});
  return t;
}

bool BitEqual(const Trace& a, const Trace& b) {
  auto eq = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  return eq(a.obs, b.obs) && eq(a.rewards, b.rewards) && eq(a.costs, b.costs) && eq(a.state, b.state);
}

class Determinism : public ::testing::TestWithParam<std::string> {};

TEST_P(Determinism, SameSeedIsBitIdentical) {
  const EnvConfig c = ScenarioDefaults(GetParam());
  EXPECT_TRUE(BitEqual(RunTrace(c, 5, 90), RunTrace(c, 5, 90)));
}

TEST_P(Determinism, DifferentSeedsGiveDifferentTraffic) {
  const EnvConfig c = ScenarioDefaults(GetParam());
  HighwayEnv a(c), b(c);
  a.Reset(1);
  b.Reset(2);
  EXPECT_NE(a.world().traffic().x, b.world().traffic().x);
  EXPECT_FALSE(BitEqual(RunTrace(c, 1, 30), RunTrace(c, 2, 30)));
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, Determinism, ::testing::ValuesIn(ScenarioNames()), [](const auto& param_info) {
  std::string n = param_info.param;
  for (char& ch : n) {
    if (ch == '-') ch = '_';
  }
  return n;
});

TEST(BatchedEnvTest, ResultsDoNotDependOnThreadCount) {
  const EnvConfig c = ScenarioDefaults("lanechange");
  std::vector<std::vector<float>> runs;
  for (const int threads : {1, 2}) {
    BatchedEnv b(c, 6, 40, threads);
    std::vector<float> all = b.Reset();
    Pcg64 rng(1);
    std::vector<int> actions(6);
    for (int k = 0; k < 70; ++k) {
      for (int& a : actions) a = static_cast<int>(rng.Integers(kNumActions));
      const BatchStep& s = b.Step(actions);
      all.insert(all.end(), s.obs.begin(), s.obs.end());
      all.insert(all.end(), s.final_obs.begin(), s.final_obs.end());
    }
    runs.push_back(all);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST(BatchedEnvTest, EnvIMatchesASingleEnvSeededWithBasePlusI) {
  const EnvConfig c = ScenarioDefaults("lanechange");
  BatchedEnv b(c, 3, 100, 2);
  const std::vector<float> obs = b.Reset();
  HighwayEnv single(c);
  const std::vector<float> o2 = single.Reset(102);
  EXPECT_TRUE(std::equal(o2.begin(), o2.end(), obs.begin() + 2 * b.obs_size()));
}

TEST(BatchedEnvTest, AutoResetReturnsFinalObservationAndStartsANewEpisode) {
  EnvConfig c = ScenarioDefaults("lanechange");
  c.duration = 3;  // 3 steps per episode
  BatchedEnv b(c, 2, 0, 1);
  b.Reset();
  std::vector<int> actions = {1, 1};
  for (int k = 0; k < 2; ++k) b.Step(actions);
  const BatchStep& s = b.Step(actions);
  for (int i = 0; i < 2; ++i) {
    if (s.terminated[i]) continue;
    EXPECT_TRUE(s.truncated[i]);
    EXPECT_EQ(b.env(i).policy_steps(), 0) << "already reset";
    EXPECT_NE(std::vector<float>(s.obs.begin() + i * b.obs_size(), s.obs.begin() + (i + 1) * b.obs_size()),
              std::vector<float>(s.final_obs.begin() + i * b.obs_size(), s.final_obs.begin() + (i + 1) * b.obs_size()));
  }
}

}  // namespace
}  // namespace sratrl::env

namespace sratrl::env {
namespace {

TEST(EnvStateTest, RestoredStateContinuesBitIdentically) {
  for (const std::string name : {"highway-v0", "lanechange"}) {
    const EnvConfig c = ScenarioDefaults(name);
    HighwayEnv a(c), b(c);
    a.Reset(3);
    StepResult r;
    Pcg64 actions(4);
    for (int k = 0; k < 7; ++k) a.Step(static_cast<int>(actions.Integers(kNumActions)), &r);
    b.SetState(a.GetState());
    for (int k = 0; k < 60; ++k) {
      const int action = static_cast<int>(actions.Integers(kNumActions));
      StepResult ra, rb;
      const auto oa = a.Step(action, &ra);
      const auto ob = b.Step(action, &rb);
      ASSERT_EQ(oa, ob) << name << " step " << k;
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_EQ(ra.cost, rb.cost);
      if (ra.terminated || ra.truncated) {
        EXPECT_EQ(a.Reset(), b.Reset()) << "the generator was restored too";
      }
    }
  }
}

TEST(EnvStateTest, CorruptStateIsRejected) {
  HighwayEnv e(ScenarioDefaults("lanechange"));
  EXPECT_THROW(e.SetState({1.0, 2.0}), InputError);
}

}  // namespace
}  // namespace sratrl::env
