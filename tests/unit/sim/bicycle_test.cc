#include "sratrl/sim/bicycle.h"

#include <gtest/gtest.h>

#include "../../support/test_data.h"
#include "sratrl/sim/controller.h"
#include "sratrl/sim/road.h"

namespace sratrl::sim {
namespace {

TEST(BicycleTest, MatchesHighwayEnvVehicleStep) {
  const BodyParams body;
  for (const auto& c : testing::Units()["vehicle_step"]["cases"]) {
    const auto& in = c["in"];
    const auto& out = c["out"];
    double steering = in["steering"], acc = in["acceleration"];
    const KinematicState s{in["x"], in["y"], in["heading"], in["speed"]};
    if (in["crashed"].get<bool>()) {
      steering = 0;
      acc = -1.0 * s.speed;
    }
    acc = LimitAcceleration(body, s.speed, acc);
    const KinematicState n = BicycleStep(body, s, steering, acc, in["dt"]);
    EXPECT_EQ(steering, out["applied_steering"].get<double>());
    EXPECT_EQ(acc, out["applied_acceleration"].get<double>());
    EXPECT_EQ(n.x, out["x"].get<double>()) << c.dump();
    EXPECT_EQ(n.y, out["y"].get<double>());
    EXPECT_EQ(n.heading, out["heading"].get<double>());
    EXPECT_EQ(n.speed, out["speed"].get<double>());
  }
}

TEST(BicycleTest, ZeroSteeringDrivesStraight) {
  const BodyParams body;
  for (const double heading : {0.0, 0.3, -1.2}) {
    KinematicState s{10, 4, heading, 20};
    for (int i = 0; i < 100; ++i) s = BicycleStep(body, s, 0.0, 0.0, 0.1);
    EXPECT_EQ(s.heading, heading);
    const double travelled = std::hypot(s.x - 10, s.y - 4);
    EXPECT_NEAR(travelled, 200.0, 1e-9);
    EXPECT_NEAR(std::atan2(s.y - 4, s.x - 10), heading, 1e-12);
  }
}

TEST(BicycleTest, SpeedAboveMaximumRelaxesBack) {
  const BodyParams body;
  KinematicState s{0, 0, 0, 39.95};
  for (int i = 0; i < 200; ++i) s = BicycleStep(body, s, 0.0, LimitAcceleration(body, s.speed, 5.0), 0.1);
  EXPECT_LE(s.speed, 40.5) << "overshoot is bounded";
  EXPECT_NEAR(s.speed, 40.0, 0.5);
}

TEST(SteeringControlTest, MatchesHighwayEnvUnitValues) {
  const ControllerParams c;
  const RoadParams road;
  for (const auto& k : testing::Units()["steering_control"]["cases"]) {
    const auto& in = k["in"];
    const double r = LaneLateral(road, in["target_lane_id"], in["y"]);
    EXPECT_EQ(SteeringControl(c, 2.5, r, in["heading"], in["speed"]), k["steering"].get<double>()) << k.dump();
    EXPECT_EQ(SpeedControl(c, 30, in["speed"]), k["speed_control_to_30"].get<double>());
  }
}

TEST(SteeringControlTest, OnLaneCentreStraightSteersZero) {
  EXPECT_EQ(SteeringControl(ControllerParams{}, 2.5, 0.0, 0.0, 25.0), 0.0);
}

TEST(SpeedToIndexTest, RoundsHalfToEven) {
  const EgoParams e;
  for (const auto& k : testing::Units()["speed_to_index"]["cases"]) {
    EXPECT_EQ(SpeedToIndex(e, k["speed"]), k["index"].get<int>()) << k["speed"];
  }
}

}  // namespace
}  // namespace sratrl::sim
