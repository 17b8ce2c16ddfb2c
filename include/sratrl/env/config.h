// Environment configuration: one flat struct with in-class defaults, a field table that drives parsing,
// printing and validation, and text round-trip through TOML. Scenario presets live in registry.h.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sratrl::env {

/// The typed forms of EnvConfig's `reward` and `traffic` strings (the strings are what files and --set carry; the
/// simulator reads these, parsed once).
enum class RewardKind { kHighway, kLaneChange, kIntrinsic };
enum class TrafficKind { kHighwayEnv, kDensity };

struct EnvConfig {
  std::string scenario = "highway-v0";  // registered preset this config started from
  // Road.
  int lanes = 4;                 // number of lanes; the rightmost has index lanes-1
  double lane_width = 4.0;       // [m]
  double speed_limit = 30.0;     // [m/s]
  double road_length = 10000.0;  // [m]
  // Timing.
  double simulation_frequency = 15.0;  // [Hz]
  double policy_frequency = 1.0;       // [Hz]
  double duration = 40.0;              // [s] episode time limit (truncation)
  // Initial traffic: "highway-env" (spec §8) or "density" (paper, d = d_s + v / zeta).
  std::string traffic = "highway-env";
  int vehicles_count = 50;          // highway-env: IDM cars besides the ego
  double vehicles_density = 1.0;    // highway-env: spacing factor
  double ego_spacing = 2.0;         // highway-env
  int initial_lane = -1;            // ego's initial lane, -1 random (density: random non-goal lane)
  std::string density = "custom";   // density: low | medium | high presets of (spacing_ds, spacing_zeta)
  double spacing_ds = 25.0;         // density: d_s [m]
  double spacing_zeta = 0.7;        // density: zeta [1/s]
  double traffic_behind = 150.0;    // density: traffic window behind the ego [m]
  double traffic_ahead = 400.0;     // density: traffic window ahead of the ego [m]
  double traffic_speed_min = 21.0;  // density: initial / desired traffic speed range [m/s]
  double traffic_speed_max = 24.0;
  bool other_collisions = true;  // false: IDM cars collide only with the ego (highway-fast-v0)
  // Ego actions: DiscreteMetaAction.target_speeds (FASTER/SLOWER step through them).
  std::vector<double> target_speeds = {20.0, 25.0, 30.0};  // [m/s]
  // Observation (Kinematics: presence, x, y, vx, vy).
  int observation_vehicles = 5;  // rows M, the ego included
  // Reward: "highway" (highway-v0), "lanechange" (paper eq. 4-7) or "intrinsic" (paper eq. 3).
  std::string reward = "highway";
  double collision_reward = -1.0;  // highway
  double right_lane_reward = 0.1;  // highway
  double high_speed_reward = 0.4;  // highway
  double reward_speed_min = 20.0;  // highway: speed range of the speed term [m/s]
  double reward_speed_max = 30.0;
  bool normalize_reward = true;  // highway
  double w_s = 1.0;              // lanechange: collision weight
  double w_e = 0.4;              // lanechange: efficiency weight
  double w_g = 0.6;              // lanechange: goal-lane weight
  double v_min = 15.0;           // lanechange: r_e = min((v - v_min) / (v_max - v_min), 1) [m/s]
  double v_max = 25.0;
  int goal_lane = -1;                 // lanechange: -1 means the rightmost lane
  double intrinsic_ref_speed = 30.0;  // intrinsic: r = |p_t - p_t-1| / (ref_speed / policy_frequency); 0: metres
  bool offroad_terminal = false;      // leaving the road ends the episode
  // Cost (THW, paper eq. 8).
  double t_safe = 1.2;    // [s]
  double cost_eps = 0.1;  // [m/s] epsilon of max(v, eps)
  // Which cars the THW cost takes (the paper: "in front of or behind the ego vehicle in the current lane or the
  // target lane"), the gap it measures and how several neighbours combine; docs/scenarios.md.
  std::string cost_neighbours = "front-rear";  // front-rear | front (the leaders only)
  std::string cost_gap = "bumper";             // bumper (|dx| - length) | centre (|dx|)
  std::string cost_combine = "max";            // max | sum over the neighbours
  // Numerics: "simd" (SLEEF, ~1e-15 from glibc) or "exact" (glibc, bit-identical with highway-env).
  std::string math = "simd";

  bool operator==(const EnvConfig&) const = default;

  [[nodiscard]] int goal_lane_index() const { return goal_lane < 0 ? lanes - 1 : goal_lane; }
  /// InputError for a string outside the field's choices.
  [[nodiscard]] RewardKind reward_kind() const;
  [[nodiscard]] TrafficKind traffic_kind() const;
  /// The lane-change task has a goal lane (drawn, observed by the cost and the report's pictures).
  [[nodiscard]] bool has_goal_lane() const { return reward_kind() == RewardKind::kLaneChange; }
  [[nodiscard]] int frames_per_step() const;
};

/// One configurable field: name, documentation, and its allowed values.
struct FieldInfo {
  std::string name;
  std::string type;  // "int", "double", "bool", "string", "double list"
  std::string doc;
  double lo = 0, hi = 0;             // numeric range (inclusive)
  std::vector<std::string> choices;  // allowed strings (empty: any)
};

[[nodiscard]] const std::vector<FieldInfo>& EnvConfigFields();

/// Prints every field as TOML, in field-table order; ParseEnvConfig(ToToml(c)) == c. With `ranges`, each comment
/// ends with the values the key accepts (`scenario show`).
[[nodiscard]] std::string ToToml(const EnvConfig& c, bool ranges = false);

/// The fields in which A and B differ, in field-table order, each as `name (value in A -> value in B)`.
[[nodiscard]] std::vector<std::string> ConfigDifferences(const EnvConfig& a, const EnvConfig& b);

/// Parses TOML text: starts from the preset named by `scenario` (without one: `base_scenario`'s, or the base
/// config), then applies `density`, then every other key. Unknown keys, wrong types and out-of-range values throw
/// InputError naming the key.
[[nodiscard]] EnvConfig ParseEnvConfig(std::string_view toml_text, const std::string& source = "config",
                                       const std::string& base_scenario = "");

/// Applies one `key=value` override (value in TOML syntax; bare words are taken as strings).
void ApplyOverride(EnvConfig* c, std::string_view key_equals_value);

/// Cross-field checks (e.g. policy frequency not above simulation frequency); throws InputError.
void Validate(const EnvConfig& c);

/// (spacing_ds, spacing_zeta) of a density preset name; throws InputError for an unknown name.
void ApplyDensityPreset(EnvConfig* c, const std::string& name);

}  // namespace sratrl::env
