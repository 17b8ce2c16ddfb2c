#include "sratrl/sim/idm.h"

#include <gtest/gtest.h>

#include "../../support/test_data.h"
#include "sratrl/sim/world.h"

namespace sratrl::sim {
namespace {

TEST(IdmTest, MatchesHighwayEnvUnitValues) {
  const IdmParams p;  // class defaults, DELTA = 4
  for (const auto& c : testing::Units()["idm_acceleration"]["cases"]) {
    const double v = c["ego_speed"], v0 = IdmClippedTargetSpeed(c["ego_target_speed"], 30.0);
    const bool has_front = !c["front_speed"].is_null();
    double gap = 0, dstar = 0;
    if (has_front) {
      gap = c["gap_center_to_center"];
      dstar = IdmDesiredGap(p, v, v - c["front_speed"].get<double>());
      EXPECT_EQ(dstar, c["desired_gap"].get<double>());
    }
    const double acc = IdmAcceleration(p, p.delta, v, v0, has_front, gap, dstar);
    EXPECT_EQ(acc, c["acceleration"].get<double>()) << c.dump();
    EXPECT_EQ(Clip(acc, -p.acc_max, p.acc_max), c["acceleration_clipped_to_ACC_MAX"].get<double>());
  }
}

TEST(IdmTest, NegativeDesiredGapStillBrakes) {
  const IdmParams p;
  const double dstar = IdmDesiredGap(p, 20, 20 - 40);  // leader much faster
  ASSERT_LT(dstar, 0);
  EXPECT_LT(IdmAcceleration(p, p.delta, 20, 25, true, 15, dstar), IdmFreeRoad(p, p.delta, 20, 25));
}

// One IDM car alone on a lane (index 1; the ego is parked far behind on another lane).
// With a leader the road has a single lane, so MOBIL cannot steer around it; the leader is a crashed car at rest.
World SingleCarWorld(double speed, double target, double leader_x = -1, double leader_speed = 0) {
  SimParams p;
  p.dt = 0.1;
  const int lane = leader_x >= 0 ? 0 : 1;
  if (leader_x >= 0) p.road.lanes = 1;
  std::vector<VehicleInit> v(2);
  v[0].x = 0;
  v[0].y = 4.0 * lane;
  v[0].lane = v[0].target_lane = lane;
  v[0].target_speed = 0;  // the ego stands still at x = 0, far behind
  v[1].x = 100;
  v[1].y = 4.0 * lane;
  v[1].lane = v[1].target_lane = lane;
  v[1].speed = speed;
  v[1].target_speed = target;
  if (leader_x >= 0) {
    VehicleInit l = v[1];
    l.x = leader_x;
    l.speed = leader_speed;
    l.target_speed = leader_speed;
    l.crashed = true;
    v.push_back(l);
  }
  World w(p);
  w.Reset(v, 0);
  return w;
}

TEST(IdmTest, FreeRoadConvergesToDesiredSpeed) {
  for (const double start : {0.0, 10.0, 29.0}) {
    World w = SingleCarWorld(start, 25);
    for (int f = 0; f < 600; ++f) w.Frame();  // 60 s
    EXPECT_NEAR(w.traffic().speed[1], 25.0, 0.05) << "from " << start;
    EXPECT_EQ(w.traffic().target_lane[1], 1) << "a lone car has no reason to change lanes";
  }
}

TEST(IdmTest, NeverCollidesWithStoppedLeaderFromSafeGap) {
  // Leader at rest 150 m ahead of a follower at up to 25 m/s (braking distance at b = 5 m/s^2: 62.5 m).
  for (const double speed : {15.0, 20.0, 25.0}) {
    World w = SingleCarWorld(speed, speed, 250.0, 0.0);
    double min_gap = 1e9;
    for (int f = 0; f < 600; ++f) {
      w.Frame();
      min_gap = std::min(min_gap, w.traffic().x[2] - w.traffic().x[1]);
      ASSERT_FALSE(w.traffic().crashed[1]) << "frame " << f;
    }
    EXPECT_GT(min_gap, 5.0) << "bumpers never touch";
    EXPECT_EQ(w.traffic().x[2], 250.0) << "the crashed leader stays put";
    EXPECT_NEAR(w.traffic().speed[1], 0.0, 0.5) << "the follower comes to rest behind";
  }
}

}  // namespace
}  // namespace sratrl::sim
