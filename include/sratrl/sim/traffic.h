// Simulator state in structure-of-arrays form. Index 0 is the ego (an MDPVehicle); the others are IDM/MOBIL cars
// in creation order, which is also highway-env's road.vehicles order. Vehicles are never added or removed (a replayed car
// that is not on the road yet, or any more, is parked far behind it: see World::Frame's scripted poses).
#pragma once

#include <cstdint>
#include <vector>

namespace sratrl::sim {

/// One vehicle's initial state (as recorded by highway-env right after reset).
struct VehicleInit {
  double x = 0, y = 0, heading = 0, speed = 0;
  int lane = 0;  // closest lane
  int target_lane = 0;
  double target_speed = 0;  // IDM: its initial speed; ego: one of the three meta-action targets
  bool crashed = false;
  double timer = 0;    // IDM lane-change timer phase
  double delta = 4.0;  // IDM exponent (randomized per vehicle)
  bool check_collisions = true;
  double length = 0, width = 0;  // body [m]; 0: BodyParams' (every car of the synthetic scenarios)
};

/// Mutable state of all vehicles.
struct Traffic {
  std::vector<double> x, y, heading, speed;
  std::vector<double> cos_h, sin_h;  // of the current heading (direction vector)
  std::vector<int> lane, target_lane;
  std::vector<double> target_speed, timer, delta;
  std::vector<double> steering, acceleration;  // last applied low-level command (after clip_actions)
  std::vector<std::uint8_t> crashed, check_collisions, has_impact;
  std::vector<double> impact_x, impact_y;  // pending collision push, applied at the next step
  // Body size per car (recorded traffic; collisions use it). A parameter of the episode, not dynamic state: Resize
  // zeroes it and World::Refresh gives zero entries BodyParams' size.
  std::vector<double> length, width;
  int ego_speed_index = 1;

  [[nodiscard]] int size() const { return static_cast<int>(x.size()); }
  void Resize(int n);
};

}  // namespace sratrl::sim
