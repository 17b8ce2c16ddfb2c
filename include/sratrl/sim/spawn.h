// Initial traffic generators. Both draw only from the env's NumPy-compatible generator, so a seed fixes the traffic.
#pragma once

#include <vector>

#include "sratrl/core/rng.h"
#include "sratrl/sim/params.h"
#include "sratrl/sim/traffic.h"

namespace sratrl::sim {

/// highway-env's HighwayEnv._create_vehicles (spec §8): the ego is the rearmost car, each next car goes
/// offset * U(0.9, 1.1) ahead of the current maximum x in a random lane.
struct HighwayEnvSpawn {
  int vehicles_count = 50;        // IDM cars besides the ego
  double vehicles_density = 1.0;  // spacing factor 1 / density
  double ego_spacing = 2.0;
  int initial_lane = -1;         // -1: random
  bool other_collisions = true;  // false: IDM cars only collide with the ego (highway-fast-v0)
};

/// The paper's density model (section VII.A): in every lane, consecutive cars are d = d_s + v_rear / zeta apart
/// (centre to centre), over a window around the ego.
struct DensitySpawn {
  double spacing_ds = 25.0;   // d_s [m]
  double spacing_zeta = 0.7;  // zeta [1/s]
  double behind = 150.0;      // [m] traffic window behind the ego
  double ahead = 400.0;       // [m] traffic window ahead of the ego
  double speed_min = 21.0;    // [m/s] initial (= desired) speed of traffic, uniform
  double speed_max = 24.0;
  double ego_x = 200.0;     // [m]
  double ego_speed = 25.0;  // [m/s]
  int ego_lane = -1;        // -1: uniform over the lanes other than `avoid_lane`
  int avoid_lane = -1;      // the goal lane the ego must not start in (-1: none)
};

[[nodiscard]] std::vector<VehicleInit> SpawnHighwayEnv(const SimParams& p, const HighwayEnvSpawn& s, Pcg64& rng);
[[nodiscard]] std::vector<VehicleInit> SpawnDensity(const SimParams& p, const DensitySpawn& s, Pcg64& rng);

/// The IDM lane-change timer phase highway-env derives from the initial position: ((x + y) pi) % delay.
[[nodiscard]] double InitialTimer(double x, double y, double delay);

}  // namespace sratrl::sim
