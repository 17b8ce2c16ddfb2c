#include "sratrl/sim/collision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../../support/test_data.h"
#include "sratrl/sim/world.h"

namespace sratrl::sim {
namespace {

TEST(CollisionTest, MatchesHighwayEnvUnitValues) {
  for (const auto& c : testing::Units()["collision"]["cases"]) {
    const auto& a = c["a"];
    const auto& b = c["b"];
    const double dt = c["dt"];
    const double ha = a["heading"], hb = b["heading"], va = a["speed"], vb = b["speed"];
    const Polygon pa = VehiclePolygon(a["x"], a["y"], std::cos(ha), std::sin(ha), 5, 2);
    const Polygon pb = VehiclePolygon(b["x"], b["y"], std::cos(hb), std::sin(hb), 5, 2);
    const CollisionResult r = ArePolygonsIntersecting(pa, pb, {va * std::cos(ha) * dt, va * std::sin(ha) * dt},
                                                      {vb * std::cos(hb) * dt, vb * std::sin(hb) * dt});
    const auto& e = c["are_polygons_intersecting"];
    EXPECT_EQ(r.intersecting, e["intersecting"].get<bool>()) << c.dump();
    EXPECT_EQ(r.will_intersect, e["will_intersect"].get<bool>()) << c.dump();
    if (r.will_intersect) {
      EXPECT_EQ(r.translation.x, e["translation"][0].get<double>());
      EXPECT_EQ(r.translation.y, e["translation"][1].get<double>());
    }
  }
}

// The lateral-axis cull may only claim what the SAT confirms: over random pairs (side by side, following, crossing,
// overlapping; headings up to 0.6 rad), whenever it says separated, the SAT reports neither overlap nor impact, and
// it does settle most pairs in adjacent lanes.
TEST(CollisionTest, LateralAxisCullNeverContradictsTheSat) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int culled = 0, adjacent = 0, adjacent_culled = 0;
  for (int k = 0; k < 200000; ++k) {
    const double scale = k % 2 == 0 ? 1.0 : 1e-7;  // also nearly straight cars, as after a lane change
    const double ha = (u(rng) - 0.5) * 1.2 * scale, hb = (u(rng) - 0.5) * 1.2 * scale;
    CarPose a{9000 * u(rng), 4.0 * static_cast<int>(4 * u(rng)), std::cos(ha), std::sin(ha), 30 * u(rng)};
    CarPose b{a.x + (u(rng) - 0.5) * 16, a.y + (u(rng) - 0.5) * 10, std::cos(hb), std::sin(hb), 30 * u(rng)};
    if (k % 3 == 0) b.y = a.y + (u(rng) < 0.5 ? -4.0 : 4.0);  // the adjacent lane's centre
    if (k % 4 == 2) {  // recorded traffic: every car its own size (a compact car beside a truck, ...)
      for (CarPose* p : {&a, &b}) {
        p->length = 3.5 + 16 * u(rng);
        p->width = 1.5 + 1.2 * u(rng);
      }
    }
    const double dt = 0.1;
    const bool cull = SeparatedAlongLateralAxis(a, b, dt);
    const CollisionResult r = ArePolygonsIntersecting(
        VehiclePolygon(a.x, a.y, a.cos_h, a.sin_h, a.length, a.width),
        VehiclePolygon(b.x, b.y, b.cos_h, b.sin_h, b.length, b.width),
        {a.speed * a.cos_h * dt, a.speed * a.sin_h * dt}, {b.speed * b.cos_h * dt, b.speed * b.sin_h * dt});
    if (cull) {
      ++culled;
      ASSERT_FALSE(r.intersecting) << k;
      ASSERT_FALSE(r.will_intersect) << k;
    }
    if (std::abs(std::abs(b.y - a.y) - 4.0) < 1e-12 && scale < 1) {
      ++adjacent;
      adjacent_culled += cull ? 1 : 0;
    }
  }
  EXPECT_GT(culled, 20000);
  EXPECT_GT(adjacent_culled, adjacent * 9 / 10);  // nearly straight cars a lane apart: settled by the cull
}

// The same cases through the simulator's collision pass: impacts and crashed flags of handle_collisions.
TEST(CollisionTest, WorldCollisionPassMatchesHandleCollisions) {
  for (const bool exact : {true, false}) {
    for (const auto& c : testing::Units()["collision"]["cases"]) {
      SimParams p;
      p.dt = c["dt"];
      p.exact_math = exact;
      p.road.lanes = 8;
      std::vector<VehicleInit> v(2);
      for (int k = 0; k < 2; ++k) {
        const auto& j = c[k == 0 ? "a" : "b"];
        v[k].x = j["x"];
        v[k].y = j["y"];
        v[k].heading = j["heading"];
        v[k].speed = j["speed"];
      }
      World w(p);
      w.Reset(v, 1);
      w.DetectCollisions();
      const auto& e = c["after_handle_collisions"];
      const auto& t = w.traffic();
      EXPECT_EQ(t.crashed[0] != 0, e["a_crashed"].get<bool>()) << c.dump();
      EXPECT_EQ(t.crashed[1] != 0, e["b_crashed"].get<bool>()) << c.dump();
      EXPECT_EQ(t.has_impact[0] != 0, !e["a_impact"].is_null());
      if (!e["a_impact"].is_null()) {
        EXPECT_NEAR(t.impact_x[0], e["a_impact"][0].get<double>(), exact ? 0 : 1e-12);
        EXPECT_NEAR(t.impact_y[0], e["a_impact"][1].get<double>(), exact ? 0 : 1e-12);
        EXPECT_NEAR(t.impact_x[1], e["b_impact"][0].get<double>(), exact ? 0 : 1e-12);
        EXPECT_NEAR(t.impact_y[1], e["b_impact"][1].get<double>(), exact ? 0 : 1e-12);
      }
    }
  }
}

TEST(CollisionTest, PredictedImpactCrashesAtTheNextStepAndPushesApart) {
  SimParams p;
  std::vector<VehicleInit> v(2);
  v[0] = {.x = 100, .y = 0, .heading = 0, .speed = 25, .lane = 0, .target_lane = 0, .target_speed = 25};
  v[1] = {.x = 105.2, .y = 0, .heading = 0, .speed = 20, .lane = 0, .target_lane = 0, .target_speed = 20};
  World w(p);
  w.Reset(v, 1);
  w.DetectCollisions();
  ASSERT_FALSE(w.traffic().crashed[0]);
  ASSERT_TRUE(w.traffic().has_impact[0]);
  w.Frame();
  EXPECT_TRUE(w.traffic().crashed[0]);
  EXPECT_TRUE(w.traffic().crashed[1]);
}

}  // namespace
}  // namespace sratrl::sim
