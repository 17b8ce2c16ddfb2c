// Parameters of the highway simulator, apart from its state. Defaults are highway-env 1.12.1's (spec §2–§6).
#pragma once

#include <numbers>
#include <vector>

namespace sratrl::sim {

/// Straight multi-lane road: lane k has its centre at y = k * lane_width; lane 0 is the leftmost.
struct RoadParams {
  int lanes = 4;              // number of lanes [-]
  double lane_width = 4.0;    // [m] (highway-env AbstractLane.DEFAULT_WIDTH)
  double length = 10000.0;    // [m] road length
  double speed_limit = 30.0;  // [m/s] clips the IDM desired speed
};

/// Vehicle body; highway-env's Vehicle.LENGTH/WIDTH and the speed guards of clip_actions.
struct BodyParams {
  double length = 5.0;       // [m]
  double width = 2.0;        // [m]
  double max_speed = 40.0;   // [m/s] acceleration is limited above this speed
  double min_speed = -40.0;  // [m/s]
};

/// Low-level controller of ControlledVehicle (ego and IDM cars share it).
struct ControllerParams {
  double tau_acc = 0.6;                        // [s] speed-tracking time constant; KP_A = 1 / tau_acc
  double tau_heading = 0.2;                    // [s] KP_HEADING = 1 / tau_heading
  double tau_lateral = 0.6;                    // [s] KP_LATERAL = 1 / tau_lateral
  double max_steering = std::numbers::pi / 3;  // [rad]
};

/// Intelligent Driver Model (longitudinal) with highway-env's centre-to-centre gap convention.
struct IdmParams {
  double acc_max = 6.0;           // [m/s^2] final clip of the command
  double comfort_acc_max = 3.0;   // a [m/s^2]
  double comfort_acc_min = -5.0;  // -b [m/s^2]
  double distance_wanted = 10.0;  // d0 [m], centre to centre (5 m + one car length)
  double time_wanted = 1.5;       // T [s]
  double delta = 4.0;             // exponent; highway-v0 draws it per vehicle from U(delta_min, delta_max)
  double delta_min = 3.5;
  double delta_max = 4.5;
};

/// MOBIL lane-change model.
struct MobilParams {
  double politeness = 0.0;           // p [-]
  double min_acc_gain = 0.2;         // [m/s^2]
  double max_braking_imposed = 2.0;  // [m/s^2]
  double lane_change_delay = 1.0;    // [s] decision period
};

/// Ego meta-action targets (DiscreteMetaAction.target_speeds; MDPVehicle.DEFAULT_TARGET_SPEEDS = linspace(20, 30, 3)).
/// highway-env's speed_to_index assumes them ascending and evenly spaced (it maps linearly onto the indices).
struct EgoParams {
  std::vector<double> target_speeds = {20.0, 25.0, 30.0};  // [m/s]
};

/// Everything the simulator needs that does not change during an episode.
struct SimParams {
  RoadParams road;
  BodyParams body;
  ControllerParams control;
  IdmParams idm;
  MobilParams mobil;
  EgoParams ego;
  double dt = 0.1;          // [s] simulation step
  bool exact_math = false;  // true: glibc scalar math (bit-exact with highway-env); false: SIMD
};

}  // namespace sratrl::sim
