#include "sratrl/sim/spawn.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sratrl/sim/controller.h"
#include "sratrl/sim/numeric.h"
#include "sratrl/sim/road.h"

namespace sratrl::sim {

double InitialTimer(double x, double y, double delay) { return FloorMod((x + y) * std::numbers::pi, delay); }

namespace {

VehicleInit MakeIdm(const SimParams& p, double x, int lane, double speed, double delta) {
  VehicleInit v;
  v.x = x;
  v.y = LaneCenterY(p.road, lane);
  v.speed = speed;
  v.lane = v.target_lane = lane;
  v.target_speed = speed;
  v.timer = InitialTimer(v.x, v.y, p.mobil.lane_change_delay);
  v.delta = delta;
  return v;
}

VehicleInit MakeEgo(const SimParams& p, double x, int lane, double speed) {
  VehicleInit v;
  v.x = x;
  v.y = LaneCenterY(p.road, lane);
  v.speed = speed;
  v.lane = v.target_lane = lane;
  v.target_speed = p.ego.target_speeds[SpeedToIndex(p.ego, speed)];
  v.delta = p.idm.delta;
  return v;
}

}  // namespace

std::vector<VehicleInit> SpawnHighwayEnv(const SimParams& p, const HighwayEnvSpawn& s, Pcg64& rng) {
  const int lanes = p.road.lanes;
  const double exp_factor = std::exp(-5.0 / 40 * lanes);
  std::vector<VehicleInit> out;
  out.reserve(static_cast<std::size_t>(s.vehicles_count) + 1);
  double max_x = 0;
  // Vehicle.create_random: lane, (speed), then x0 ahead of the current maximum x.
  auto place = [&](double spacing, double speed) {
    const double offset = spacing * (12 + 1.0 * speed) * exp_factor;
    double x0 = out.empty() ? 3 * offset : max_x;
    x0 += offset * rng.Uniform(0.9, 1.1);
    max_x = out.empty() ? x0 : std::max(max_x, x0);
    return x0;
  };
  {
    const int lane = s.initial_lane >= 0 ? s.initial_lane : static_cast<int>(rng.Integers(lanes));
    const double x = place(s.ego_spacing, 25.0);
    out.push_back(MakeEgo(p, x, lane, 25.0));
  }
  for (int k = 0; k < s.vehicles_count; ++k) {
    const int lane = static_cast<int>(rng.Integers(lanes));
    const double speed = rng.Uniform(0.7 * p.road.speed_limit, 0.8 * p.road.speed_limit);
    const double x = place(1 / s.vehicles_density, speed);
    const double delta = rng.Uniform(p.idm.delta_min, p.idm.delta_max);
    VehicleInit v = MakeIdm(p, x, lane, speed, delta);
    v.check_collisions = s.other_collisions;
    out.push_back(v);
  }
  return out;
}

std::vector<VehicleInit> SpawnDensity(const SimParams& p, const DensitySpawn& s, Pcg64& rng) {
  const int lanes = p.road.lanes;
  int ego_lane = s.ego_lane;
  if (ego_lane < 0) {
    const bool avoid = s.avoid_lane >= 0 && s.avoid_lane < lanes && lanes > 1;
    ego_lane = static_cast<int>(rng.Integers(avoid ? lanes - 1 : lanes));
    if (avoid && ego_lane >= s.avoid_lane) ++ego_lane;
  }
  std::vector<VehicleInit> out;
  out.push_back(MakeEgo(p, s.ego_x, ego_lane, s.ego_speed));
  const double min_clear = p.body.length + 1.0;  // no car overlaps or touches the ego at t = 0
  std::vector<VehicleInit> others;
  for (int lane = 0; lane < lanes; ++lane) {
    double speed = rng.Uniform(s.speed_min, s.speed_max);
    double x = s.ego_x - s.behind + rng.Uniform(0.0, 1.0) * (s.spacing_ds + speed / s.spacing_zeta);
    while (x < s.ego_x + s.ahead) {
      const double delta = rng.Uniform(p.idm.delta_min, p.idm.delta_max);
      // In the ego's lane keep one full spacing clear on both sides, elsewhere only a car length.
      const double gap = s.spacing_ds + speed / s.spacing_zeta;
      const double clear = lane == ego_lane ? gap : min_clear;
      if (std::abs(x - s.ego_x) >= clear) others.push_back(MakeIdm(p, x, lane, speed, delta));
      // d_{k,k+1} = d_s + v_{k+1} / zeta, with v_{k+1} the rear car's speed; place the next (front) car.
      speed = rng.Uniform(s.speed_min, s.speed_max);
      x += gap;
    }
  }
  // Road order = x order (ties by lane), like highway-env's single train.
  std::stable_sort(others.begin(), others.end(), [](const VehicleInit& a, const VehicleInit& b) { return a.x < b.x; });
  out.insert(out.end(), others.begin(), others.end());
  return out;
}

}  // namespace sratrl::sim
