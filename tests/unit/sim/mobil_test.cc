#include "sratrl/sim/mobil.h"

#include <gtest/gtest.h>

#include "../../support/test_data.h"
#include "sratrl/sim/road.h"
#include "sratrl/sim/world.h"

namespace sratrl::sim {
namespace {

World MakeWorld(const nlohmann::json& vehicles, bool exact = true) {
  SimParams p;
  p.exact_math = exact;
  std::vector<VehicleInit> v;
  for (const auto& j : vehicles) {
    VehicleInit init;
    init.x = j["x"];
    init.y = j["y"];
    init.speed = j["speed"];
    init.target_speed = j.value("target_speed", init.speed);
    init.lane = init.target_lane = ClosestLane(p.road, init.x, init.y, 0);
    v.push_back(init);
  }
  World w(p);
  w.Reset(v, 1);
  return w;
}

int OrNone(const nlohmann::json& j) { return j.is_null() ? -1 : j.get<int>(); }

TEST(MobilTest, MatchesHighwayEnvUnitValues) {
  for (const auto& c : testing::Units()["mobil"]["cases"]) {
    const World w = MakeWorld(c["vehicles"]);
    const int cand = c["candidate_lane_id"];
    const Neighbours nb_new = w.FindNeighbours(0, cand), nb_old = w.FindNeighbours(0, w.traffic().lane[0]);
    EXPECT_EQ(nb_new.front, OrNone(c["new_preceding"])) << c["name"];
    EXPECT_EQ(nb_new.rear, OrNone(c["new_following"])) << c["name"];
    EXPECT_EQ(nb_old.front, OrNone(c["old_preceding"])) << c["name"];
    EXPECT_EQ(nb_old.rear, OrNone(c["old_following"])) << c["name"];
    EXPECT_EQ(w.IdmAccelerationOf(0, nb_new.rear, nb_new.front), c["new_following_a"].get<double>()) << c["name"];
    EXPECT_EQ(w.IdmAccelerationOf(0, nb_new.rear, 0), c["new_following_pred_a"].get<double>()) << c["name"];
    EXPECT_EQ(w.IdmAccelerationOf(0, 0, nb_old.front), c["self_a"].get<double>()) << c["name"];
    EXPECT_EQ(w.IdmAccelerationOf(0, 0, nb_new.front), c["self_pred_a"].get<double>()) << c["name"];
    EXPECT_EQ(w.Mobil(0, cand), c["mobil"].get<bool>()) << c["name"];
  }
}

TEST(MobilTest, RejectsWhenNewFollowerBrakesHarderThanLimit) {
  const MobilParams p;
  MobilInputs in;
  in.self_now = -5;
  in.self_pred = 3;  // a large own gain
  in.new_follower_pred = -p.max_braking_imposed - 0.01;
  EXPECT_FALSE(MobilAccepts(p, in));
  in.new_follower_pred = -p.max_braking_imposed;
  EXPECT_TRUE(MobilAccepts(p, in)) << "braking exactly at the limit is still acceptable";
}

TEST(MobilTest, RequiresMinimumOwnGain) {
  const MobilParams p;
  MobilInputs in;
  in.self_now = 0;
  in.self_pred = p.min_acc_gain * 0.99;
  EXPECT_FALSE(MobilAccepts(p, in));
  in.self_pred = p.min_acc_gain;
  EXPECT_TRUE(MobilAccepts(p, in));
}

TEST(MobilTest, PolitenessWeighsOtherDrivers) {
  MobilParams p;
  p.politeness = 1.0;
  MobilInputs in;
  in.self_now = 0;
  in.self_pred = 1.0;  // own gain 1
  in.new_follower = 0;
  in.new_follower_pred = -1.5;  // new follower loses 1.5, within the braking limit
  EXPECT_FALSE(MobilAccepts(p, in));
  p.politeness = 0.0;
  EXPECT_TRUE(MobilAccepts(p, in));
}

TEST(NeighboursTest, MatchesHighwayEnvUnitValues) {
  const auto& u = testing::Units()["neighbour_vehicles"];
  const World w = MakeWorld(u["vehicles"]);
  for (const auto& c : u["cases"]) {
    const Neighbours nb = w.FindNeighbours(0, c["lane_id"]);
    EXPECT_EQ(nb.front, OrNone(c["front_idx"])) << "lane " << c["lane_id"];
    EXPECT_EQ(nb.rear, OrNone(c["rear_idx"])) << "lane " << c["lane_id"];
  }
}

TEST(NeighboursTest, EqualPositionCountsAsFrontAndTiesGoToTheLastCar) {
  nlohmann::json v = nlohmann::json::array();
  v.push_back({{"x", 100.0}, {"y", 4.0}, {"speed", 20.0}});
  v.push_back({{"x", 100.0}, {"y", 4.0}, {"speed", 20.0}});
  v.push_back({{"x", 100.0}, {"y", 4.0}, {"speed", 20.0}});
  v.push_back({{"x", 90.0}, {"y", 4.0}, {"speed", 20.0}});
  v.push_back({{"x", 90.0}, {"y", 4.0}, {"speed", 20.0}});
  const World w = MakeWorld(v);
  EXPECT_EQ(w.FindNeighbours(1, 1).front, 2) << "x equal: front, last in list order";
  EXPECT_EQ(w.FindNeighbours(1, 1).rear, 3) << "rear ties: first in list order";
  EXPECT_EQ(w.FindNeighbours(2, 1).front, 1);
}

}  // namespace
}  // namespace sratrl::sim
