// The paper's scenarios: densities, initial placement, termination, reward and cost in the step info.
#include <gtest/gtest.h>

#include <set>

#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"

namespace sratrl::env {
namespace {

double VehiclesPerKmPerLane(const std::string& density) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "density=" + density);
  HighwayEnv e(c);
  double total = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    e.Reset(seed);
    total += e.world().traffic().size() - 1;
  }
  return total / 20 / ((c.traffic_behind + c.traffic_ahead) / 1000.0) / c.lanes;
}

TEST(LaneChangeScenarioTest, DensitiesDifferClearly) {
  const double low = VehiclesPerKmPerLane("low"), medium = VehiclesPerKmPerLane("medium"),
               high = VehiclesPerKmPerLane("high");
  EXPECT_GT(medium, 1.3 * low) << low << " " << medium;
  EXPECT_GT(high, 1.3 * medium) << medium << " " << high;
}

TEST(LaneChangeScenarioTest, EgoNeverStartsOnTheGoalLaneAndAllOtherLanesOccur) {
  const EnvConfig c = ScenarioDefaults("lanechange");
  HighwayEnv e(c);
  std::set<int> lanes;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    e.Reset(seed);
    const int lane = e.world().traffic().lane[0];
    EXPECT_NE(lane, c.goal_lane_index());
    lanes.insert(lane);
  }
  EXPECT_EQ(lanes.size(), static_cast<std::size_t>(c.lanes - 1));
}

TEST(LaneChangeScenarioTest, InitialTrafficDoesNotOverlapTheEgo) {
  HighwayEnv e(ScenarioDefaults("lanechange"));
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    e.Reset(seed);
    const auto& t = e.world().traffic();
    for (int i = 1; i < t.size(); ++i) {
      if (t.lane[i] == t.lane[0]) {
        EXPECT_GT(std::abs(t.x[i] - t.x[0]), 5.0);
      }
    }
    EXPECT_FALSE(t.crashed[0]);
  }
}

TEST(LaneChangeScenarioTest, KeepRightReachesTheGoalLaneAndIsRewardedForIt) {
  const EnvConfig c = ScenarioDefaults("lanechange");
  HighwayEnv e(c);
  int reached = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    e.Reset(seed);
    StepResult r;
    do {
      e.Step(e.world().traffic().target_lane[0] < c.goal_lane_index() ? 2 : 4, &r);
      EXPECT_GE(r.cost, 0.0);
      EXPECT_LE(r.cost, 1.0);
      EXPECT_EQ(r.info.on_goal_lane, r.info.lane == c.goal_lane_index());
    } while (!r.terminated && !r.truncated);
    if (!r.info.crashed) {
      EXPECT_TRUE(r.info.on_goal_lane);
      EXPECT_NEAR(r.info.term[2], 1.0, 1e-12) << "r_g = 1 on the goal lane";
      ++reached;
    }
  }
  EXPECT_GT(reached, 0);
}

TEST(LaneChangeScenarioTest, CrashTerminatesWithCostOne) {
  // Driving fast and never changing lane ends in a rear-end crash at high density for some seed.
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "density=high");
  HighwayEnv e(c);
  bool crashed = false;
  for (std::uint64_t seed = 0; seed < 20 && !crashed; ++seed) {
    e.Reset(seed);
    StepResult r;
    do {
      e.Step(3, &r);  // FASTER
    } while (!r.terminated && !r.truncated);
    if (r.terminated) {
      crashed = true;
      EXPECT_TRUE(r.info.crashed || r.info.offroad);
      EXPECT_EQ(r.cost, 1.0);
      EXPECT_LT(r.reward, 0.0) << "the collision penalty outweighs speed and goal terms";
    }
  }
  EXPECT_TRUE(crashed);
}

TEST(SourceScenarioTest, RewardIsNormalisedDisplacement) {
  const EnvConfig c = ScenarioDefaults("source");
  HighwayEnv e(c);
  e.Reset(3);
  const double x0 = e.world().traffic().x[0], y0 = e.world().traffic().y[0];
  StepResult r;
  e.Step(1, &r);
  const double dx = e.world().traffic().x[0] - x0, dy = e.world().traffic().y[0] - y0;
  EXPECT_DOUBLE_EQ(r.reward, std::sqrt(dx * dx + dy * dy) / (c.intrinsic_ref_speed / c.policy_frequency));
  EXPECT_NEAR(r.reward, 25.0 / 30.0, 0.05) << "one second at about 25 m/s";
  EXPECT_GT(ScenarioDefaults("source").spacing_ds, ScenarioDefaults("lanechange").spacing_ds) << "sparser";
}

}  // namespace
}  // namespace sratrl::env
