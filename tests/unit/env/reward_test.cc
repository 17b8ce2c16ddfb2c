#include "sratrl/env/reward.h"

#include <gtest/gtest.h>

#include "../../support/test_data.h"

namespace sratrl::env {
namespace {

TEST(HighwayRewardTest, MatchesHighwayEnvUnitValues) {
  const HighwayRewardWeights w;
  for (const auto& c : testing::Units()["reward"]["cases"]) {
    const double v = c["speed"], h = c["heading"];
    const HighwayRewardTerms t = HighwayTerms(w, c["crashed"], c["lane_id"], 4, v * std::cos(h), true);
    EXPECT_EQ(t.collision, c["rewards"]["collision_reward"].get<double>());
    EXPECT_EQ(t.right_lane, c["rewards"]["right_lane_reward"].get<double>());
    EXPECT_EQ(t.high_speed, c["rewards"]["high_speed_reward"].get<double>());
    EXPECT_EQ(HighwayReward(w, t), c["reward"].get<double>()) << c.dump();
  }
}

TEST(LaneChangeRewardTest, HandComputedValues) {
  // 4 lanes, goal lane 3, v in [20, 30], weights (1, 0.4, 0.6).
  // Lane 1 at 25 m/s: r_e = 0.5, r_g = 1 - 2/4 = 0.5  ->  0.4*0.5 + 0.6*0.5 = 0.5.
  LaneChangeTerms t = LaneChangeRewardTerms(false, 25, 20, 30, 1, 3, 4);
  EXPECT_DOUBLE_EQ(t.efficiency, 0.5);
  EXPECT_DOUBLE_EQ(t.goal, 0.5);
  EXPECT_DOUBLE_EQ(LaneChangeReward(1, 0.4, 0.6, t), 0.5);
  // Goal lane at 35 m/s: r_e capped at 1, r_g = 1  ->  1.0 (the per-step maximum).
  t = LaneChangeRewardTerms(false, 35, 20, 30, 3, 3, 4);
  EXPECT_DOUBLE_EQ(LaneChangeReward(1, 0.4, 0.6, t), 1.0);
  // Crash on lane 0 at 20 m/s: -1 + 0 + 0.6 * (1 - 3/4) = -0.85.
  t = LaneChangeRewardTerms(true, 20, 20, 30, 0, 3, 4);
  EXPECT_DOUBLE_EQ(t.safety, -1.0);
  EXPECT_DOUBLE_EQ(LaneChangeReward(1, 0.4, 0.6, t), -0.85);
}

TEST(ThwCostTest, HandComputedValues) {
  // 25 m/s and T_safe 1.2 s: the safe gap is 30 m.
  EXPECT_DOUBLE_EQ(ThwCost(30.0, 25.0, 1.2, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(ThwCost(45.0, 25.0, 1.2, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(ThwCost(15.0, 25.0, 1.2, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(ThwCost(0.0, 25.0, 1.2, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(ThwCost(-3.0, 25.0, 1.2, 0.1), 1.0) << "overlap counts as zero gap";
  // Standing still: max(v, eps) keeps it finite; 0.06 m gap at eps = 0.1 m/s -> 1 - 0.06 / 0.12 = 0.5.
  EXPECT_DOUBLE_EQ(ThwCost(0.06, 0.0, 1.2, 0.1), 0.5);
}

TEST(ThwCostTest, StaysInUnitInterval) {
  for (double gap = -10; gap < 100; gap += 0.7) {
    for (double v = 0; v < 45; v += 1.3) {
      const double c = ThwCost(gap, v, 1.2, 0.1);
      EXPECT_GE(c, 0.0);
      EXPECT_LE(c, 1.0);
    }
  }
}

}  // namespace
}  // namespace sratrl::env
