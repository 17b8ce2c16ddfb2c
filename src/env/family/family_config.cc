// The family envs' configuration as highway-env's config dict: the default dicts (each env's default_config, as
// highway-env 1.12.1 prints it), highway-env's shallow configure(), and the typed FamilyConfig read from a dict with
// every key checked by name.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "sratrl/core/check.h"
#include "sratrl/env/family/family_env.h"

namespace sratrl::env::family {
namespace {

using json = nlohmann::json;

// AbstractEnv.default_config() (rendering keys included) with each env's own keys (its default_config).
const char* kMergeDefaults = R"({"observation": {"type": "Kinematics"}, "action": {"type": "DiscreteMetaAction"},
  "simulation_frequency": 15, "policy_frequency": 1, "other_vehicles_type": "highway_env.vehicle.behavior.IDMVehicle",
  "screen_width": 600, "screen_height": 150, "centering_position": [0.3, 0.5], "scaling": 5.5,
  "show_trajectories": false, "render_agent": true, "offscreen_rendering": true, "manual_control": false,
  "real_time_rendering": false, "neighbour_vehicles_connected_lanes": false, "collision_reward": -1,
  "right_lane_reward": 0.1, "high_speed_reward": 0.2, "reward_speed_range": [20, 30], "merging_speed_reward": -0.5,
  "lane_change_reward": -0.05})";
const char* kRoundaboutDefaults = R"({"observation": {"type": "Kinematics", "absolute": true, "features_range":
  {"x": [-100, 100], "y": [-100, 100], "vx": [-15, 15], "vy": [-15, 15]}}, "action": {"type": "DiscreteMetaAction",
  "target_speeds": [0, 8, 16]}, "simulation_frequency": 15, "policy_frequency": 1,
  "other_vehicles_type": "highway_env.vehicle.behavior.IDMVehicle", "screen_width": 600, "screen_height": 600,
  "centering_position": [0.5, 0.6], "scaling": 5.5, "show_trajectories": false, "render_agent": true,
  "offscreen_rendering": true, "manual_control": false, "real_time_rendering": false,
  "neighbour_vehicles_connected_lanes": false, "incoming_vehicle_destination": null, "collision_reward": -1,
  "high_speed_reward": 0.2, "right_lane_reward": 0, "lane_change_reward": -0.05, "duration": 11,
  "normalize_reward": true})";
const char* kIntersectionDefaults = R"({"observation": {"type": "Kinematics", "vehicles_count": 15, "features":
  ["presence", "x", "y", "vx", "vy", "cos_h", "sin_h"], "features_range": {"x": [-100, 100], "y": [-100, 100],
  "vx": [-20, 20], "vy": [-20, 20]}, "absolute": true, "flatten": false, "observe_intentions": false},
  "action": {"type": "DiscreteMetaAction", "longitudinal": true, "lateral": false, "target_speeds": [0, 4.5, 9]},
  "simulation_frequency": 15, "policy_frequency": 1, "other_vehicles_type": "highway_env.vehicle.behavior.IDMVehicle",
  "screen_width": 600, "screen_height": 600, "centering_position": [0.5, 0.6], "scaling": 7.15,
  "show_trajectories": false, "render_agent": true, "offscreen_rendering": true, "manual_control": false,
  "real_time_rendering": false, "neighbour_vehicles_connected_lanes": false, "duration": 13, "destination": "o1",
  "controlled_vehicles": 1, "initial_vehicle_count": 10, "spawn_probability": 0.6, "collision_reward": -5,
  "high_speed_reward": 1, "arrived_reward": 1, "reward_speed_range": [7.0, 9.0], "normalize_reward": false,
  "offroad_terminal": false})";

// Keys that only steer highway-env's pygame viewer: accepted and kept, not used by the simulation.
bool RenderingKey(const std::string& k) {
  return k == "screen_width" || k == "screen_height" || k == "centering_position" || k == "scaling" ||
         k == "show_trajectories" || k == "render_agent" || k == "offscreen_rendering" || k == "real_time_rendering";
}

class Reader {
 public:
  Reader(const json& dict, std::string env) : dict_(dict), env_(std::move(env)) {}

  const json& Value(const std::string& key) const { return dict_.at(key); }
  double Number(const std::string& key, double lo, double hi) const {
    const json& v = Value(key);
    if (!v.is_number() || v.is_boolean()) throw Bad(key, v, "a number");
    const double x = v.get<double>();
    if (!(x >= lo && x <= hi)) throw InputError(fmt::format("{} config '{}': {} is not in [{}, {}]", env_, key, v.dump(), lo, hi));
    return x;
  }
  int Int(const std::string& key, int lo, int hi) const {
    const json& v = Value(key);
    if (!v.is_number_integer()) throw Bad(key, v, "an integer");
    const auto x = v.get<std::int64_t>();
    if (x < lo || x > hi) throw InputError(fmt::format("{} config '{}': {} is not in [{}, {}]", env_, key, x, lo, hi));
    return static_cast<int>(x);
  }
  bool Bool(const std::string& key) const {
    const json& v = Value(key);
    if (!v.is_boolean()) throw Bad(key, v, "true or false");
    return v.get<bool>();
  }
  std::pair<double, double> Range(const std::string& key, const json& v) const {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() || v[0].is_boolean() ||
        v[1].is_boolean()) {
      throw Bad(key, v, "[low, high]");
    }
    const double lo = v[0].get<double>(), hi = v[1].get<double>();
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) throw Bad(key, v, "[low, high] with low < high");
    return {lo, hi};
  }
  InputError Bad(const std::string& key, const json& v, const char* want) const {
    return InputError(fmt::format("{} config '{}': {} is not {}", env_, key, v.dump(), want));
  }
  const std::string& env() const { return env_; }

 private:
  const json& dict_;
  std::string env_;
};

void ReadObservation(const Reader& r, const json& o, KinematicsConfig& c) {
  if (!o.is_object()) throw r.Bad("observation", o, "a dict");
  if (o.value("type", json()) != "Kinematics") {
    throw InputError(fmt::format("{} config 'observation': type {} is not \"Kinematics\" (the only observation "
                                 "modelled; highway-env's configure() replaces the whole dict, so give its type)",
                                 r.env(), o.value("type", json()).dump()));
  }
  c = KinematicsConfig{};
  for (const auto& [key, v] : o.items()) {
    const std::string name = "observation." + key;
    if (key == "type") continue;
    if (key == "vehicles_count") {
      if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 1000) throw r.Bad(name, v, "an integer in [1, 1000]");
      c.vehicles_count = v.get<int>();
    } else if (key == "features") {
      if (!v.is_array() || v.empty()) throw r.Bad(name, v, "a non-empty list");
      c.features.clear();
      static const char* kNames[] = {"presence", "x", "y", "vx", "vy", "cos_h", "sin_h"};
      for (const json& f : v) {
        int k = -1;
        for (int i = 0; i < 7; ++i) {
          if (f == kNames[i]) k = i;
        }
        if (k < 0) throw r.Bad(name, f, "one of presence, x, y, vx, vy, cos_h, sin_h");
        c.features.push_back(static_cast<Feature>(k));
      }
    } else if (key == "features_range") {
      if (v.is_null()) continue;
      if (!v.is_object()) throw r.Bad(name, v, "a dict of x, y, vx, vy ranges");
      std::array<std::pair<double, double>, 4> ranges{};
      static const char* kAxes[] = {"x", "y", "vx", "vy"};
      for (const auto& [axis, range] : v.items()) {
        bool known = false;
        for (int i = 0; i < 4; ++i) known = known || axis == kAxes[i];
        if (!known) throw r.Bad(name + "." + axis, range, "a range of x, y, vx or vy");
      }
      for (int i = 0; i < 4; ++i) {
        // highway-env normalises only the features the dict names; one left out keeps its raw value.
        if (!v.contains(kAxes[i])) throw InputError(fmt::format("{} config '{}': give all of x, y, vx, vy", r.env(), name));
        ranges[static_cast<std::size_t>(i)] = r.Range(name + "." + kAxes[i], v.at(kAxes[i]));
      }
      c.features_range = ranges;
    } else if (key == "absolute" || key == "normalize" || key == "clip" || key == "see_behind" ||
               key == "include_obstacles") {
      if (!v.is_boolean()) throw r.Bad(name, v, "true or false");
      bool& field = key == "absolute" ? c.absolute : key == "normalize" ? c.normalize : key == "clip" ? c.clip
                    : key == "see_behind" ? c.see_behind : c.include_obstacles;
      field = v.get<bool>();
    } else if (key == "flatten" || key == "observe_intentions") {
      if (v != false) throw r.Bad(name, v, "false (the only value modelled)");
    } else if (key == "order") {
      if (v != "sorted") throw r.Bad(name, v, "\"sorted\" (the only order modelled)");
    } else {
      throw InputError(fmt::format("{} config: unknown key '{}' (Kinematics takes vehicles_count, features, "
                                   "features_range, absolute, normalize, clip, see_behind, include_obstacles, order)",
                                   r.env(), name));
    }
  }
}

void ReadAction(const Reader& r, const json& a, FamilyConfig& c) {
  if (!a.is_object()) throw r.Bad("action", a, "a dict");
  if (a.value("type", json()) != "DiscreteMetaAction") {
    throw InputError(fmt::format("{} config 'action': type {} is not \"DiscreteMetaAction\" (the only action type "
                                 "modelled; configure() replaces the whole dict, so give its type)",
                                 r.env(), a.value("type", json()).dump()));
  }
  c.longitudinal = c.lateral = true;
  c.target_speeds = {20, 25, 30};  // MDPVehicle.DEFAULT_TARGET_SPEEDS
  for (const auto& [key, v] : a.items()) {
    const std::string name = "action." + key;
    if (key == "type") continue;
    if (key == "longitudinal" || key == "lateral") {
      if (!v.is_boolean()) throw r.Bad(name, v, "true or false");
      (key == "longitudinal" ? c.longitudinal : c.lateral) = v.get<bool>();
    } else if (key == "target_speeds") {
      if (!v.is_array() || v.empty()) throw r.Bad(name, v, "a non-empty list of speeds");
      c.target_speeds.clear();
      for (const json& s : v) {
        if (!s.is_number() || s.is_boolean() || !std::isfinite(s.get<double>())) throw r.Bad(name, s, "a speed");
        if (!c.target_speeds.empty() && !(s.get<double>() > c.target_speeds.back())) {
          throw r.Bad(name, v, "ascending speeds (speed_to_index maps them linearly)");
        }
        c.target_speeds.push_back(s.get<double>());
      }
    } else {
      throw InputError(fmt::format("{} config: unknown key '{}' (DiscreteMetaAction takes longitudinal, lateral, "
                                   "target_speeds)", r.env(), name));
    }
  }
  if (!c.longitudinal && !c.lateral) throw InputError(r.env() + " config 'action': at least longitudinal or lateral");
}

}  // namespace

nlohmann::json DefaultFamilyDict(FamilyId id) {
  switch (id) {
    case FamilyId::kMerge: return json::parse(kMergeDefaults);
    case FamilyId::kRoundabout: return json::parse(kRoundaboutDefaults);
    case FamilyId::kIntersection: return json::parse(kIntersectionDefaults);
  }
  return json::object();
}

nlohmann::json ConfigureFamilyDict(FamilyId id, const nlohmann::json& dict, const nlohmann::json& delta) {
  if (delta.is_null()) return dict;
  if (!delta.is_object()) throw InputError(fmt::format("{} config: {} is not a dict", FamilyEnvName(id), delta.dump()));
  const json defaults = DefaultFamilyDict(id);
  json out = dict;
  for (const auto& [key, v] : delta.items()) {
    if (!defaults.contains(key)) {
      std::string keys;
      for (const auto& [k, unused] : defaults.items()) keys += (keys.empty() ? "" : ", ") + k;
      throw InputError(fmt::format("{} config: unknown key '{}' (its keys: {})", FamilyEnvName(id), key, keys));
    }
    out[key] = v;  // highway-env's configure(): dict.update, so a nested dict replaces the whole dict
  }
  (void)FamilyConfigFromDict(id, out);  // every key checked before anything changes
  return out;
}

FamilyConfig FamilyConfigFromDict(FamilyId id, const nlohmann::json& dict) {
  const Reader r(dict, FamilyEnvName(id));
  FamilyConfig c;
  c.id = id;
  c.duration.reset();
  for (const auto& [key, v] : dict.items()) {
    if (RenderingKey(key)) continue;
    if (key == "observation") {
      ReadObservation(r, v, c.observation);
    } else if (key == "action") {
      ReadAction(r, v, c);
    } else if (key == "simulation_frequency") {
      c.simulation_frequency = r.Int(key, 1, 1000);
    } else if (key == "policy_frequency") {
      c.policy_frequency = r.Int(key, 1, 1000);
    } else if (key == "other_vehicles_type") {
      if (v != "highway_env.vehicle.behavior.IDMVehicle") throw r.Bad(key, v, "\"highway_env.vehicle.behavior.IDMVehicle\" (the only one modelled)");
    } else if (key == "manual_control" || key == "neighbour_vehicles_connected_lanes") {
      if (v != false) throw r.Bad(key, v, "false (the only value modelled)");
    } else if (key == "duration") {
      c.duration = r.Number(key, 0, 1e9);
    } else if (key == "collision_reward" || key == "right_lane_reward" || key == "high_speed_reward" ||
               key == "lane_change_reward" || key == "merging_speed_reward" || key == "arrived_reward") {
      const double w = r.Number(key, -1e9, 1e9);
      (key == "collision_reward"       ? c.collision_reward
       : key == "right_lane_reward"    ? c.right_lane_reward
       : key == "high_speed_reward"    ? c.high_speed_reward
       : key == "lane_change_reward"   ? c.lane_change_reward
       : key == "merging_speed_reward" ? c.merging_speed_reward
                                       : c.arrived_reward) = w;
    } else if (key == "reward_speed_range") {
      c.reward_speed_range = r.Range(key, v);
    } else if (key == "normalize_reward" || key == "offroad_terminal") {
      (key == "normalize_reward" ? c.normalize_reward : c.offroad_terminal) = r.Bool(key);
    } else if (key == "incoming_vehicle_destination") {
      c.incoming_vehicle_destination.reset();
      if (!v.is_null()) c.incoming_vehicle_destination = r.Int(key, 0, 2);
    } else if (key == "destination") {
      if (v.is_null() || v == "") {
        c.destination.clear();
      } else if (v == "o1" || v == "o2" || v == "o3") {
        c.destination = v.get<std::string>();
      } else {
        throw r.Bad(key, v, "\"o1\", \"o2\", \"o3\" or null (a random one)");
      }
    } else if (key == "controlled_vehicles") {
      (void)r.Int(key, 1, 1);
    } else if (key == "initial_vehicle_count") {
      c.initial_vehicle_count = r.Int(key, 1, 1000);
    } else if (key == "spawn_probability") {
      c.spawn_probability = r.Number(key, 0, 1);
    } else {
      throw InputError(fmt::format("{} config: unknown key '{}'", FamilyEnvName(id), key));
    }
  }
  if (c.simulation_frequency < c.policy_frequency) {
    throw InputError(fmt::format("{} config: simulation_frequency {} is below policy_frequency {}", FamilyEnvName(id),
                                 c.simulation_frequency, c.policy_frequency));
  }
  return c;
}

FamilyConfig DefaultFamilyConfig(FamilyId id) { return FamilyConfigFromDict(id, DefaultFamilyDict(id)); }

}  // namespace sratrl::env::family
