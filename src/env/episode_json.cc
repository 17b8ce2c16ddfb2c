#include "sratrl/env/episode_json.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "sratrl/core/check.h"
#include "sratrl/core/json_value.h"
#include "sratrl/env/diff_table.h"
#include "sratrl/env/registry.h"

namespace sratrl::env {

using nlohmann::json;

EpisodeRecorder::EpisodeRecorder(const HighwayEnv& env) : config_toml_(ToToml(env.config())) {}

void EpisodeRecorder::Record(const HighwayEnv& env, int action, const StepResult* result,
                             const std::string& driver) {
  const auto& t = env.world().traffic();
  json step;
  step["t"] = env.policy_steps();
  step["time"] = env.time();
  step["action"] = action < 0 ? json(nullptr) : json(action);
  if (result != nullptr) {
    step["reward"] = result->reward;
    step["cost"] = result->cost;
    step["terminated"] = result->terminated;
    step["truncated"] = result->truncated;
  }
  if (!driver.empty()) step["driver"] = driver;
  json vehicles = json::array();
  for (int i = 0; i < t.size(); ++i) {
    vehicles.push_back({t.x[i], t.y[i], t.heading[i], t.speed[i], t.lane[i], t.target_lane[i], t.crashed[i] != 0});
  }
  step["vehicles"] = std::move(vehicles);
  steps_.push_back(step.dump());
}

std::string EpisodeRecorder::Dump() const {
  std::string out =
      "{\n\"schema_version\": 1,\n\"vehicle_fields\": [\"x\",\"y\",\"heading\",\"speed\",\"lane\","
      "\"target_lane\",\"crashed\"],\n\"config_toml\": " +
      json(config_toml_).dump() + ",\n\"steps\": [\n";
  for (std::size_t i = 0; i < steps_.size(); ++i) out += steps_[i] + (i + 1 < steps_.size() ? ",\n" : "\n");
  return out + "]\n}\n";
}

namespace {

template <typename T>
T Get(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(fmt::format("{}: missing key '{}'", where, key));
  return JsonAs<T>(j.at(key), fmt::format("{}: key '{}'", where, key));
}

// json::value(key, default), read through JsonAs; `where` names the object in the error.
template <typename T>
T ValueOr(const json& j, const char* key, T def, const std::string& where = "case: config") {
  return j.contains(key) ? JsonAs<T>(j.at(key), fmt::format("{} '{}'", where, key)) : def;
}

}  // namespace

RecordedEpisode ParseEpisodeJson(const std::string& json_text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", source, e.what()));
  }
  if (!doc.is_object()) throw InputError(fmt::format("{}: not an episode (expected a JSON object)", source));
  const int version = Get<int>(doc, "schema_version", source);
  if (version != 1) throw InputError(fmt::format("{}: schema_version {} (this build reads 1)", source, version));
  RecordedEpisode ep;
  ep.config = ParseEnvConfig(Get<std::string>(doc, "config_toml", source), source + ": config_toml");
  Validate(ep.config);
  const auto steps = Get<json>(doc, "steps", source);
  if (!steps.is_array() || steps.empty()) throw InputError(fmt::format("{}: 'steps' must be a non-empty array", source));
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const json& j = steps[k];
    const std::string where = fmt::format("{}: steps[{}]", source, k);
    if (!j.is_object()) throw InputError(where + ": not an object");
    RecordedStep st;
    st.t = Get<int>(j, "t", where);
    st.time = Get<double>(j, "time", where);
    st.action = j.contains("action") && !j["action"].is_null() ? Get<int>(j, "action", where) : -1;
    if (st.action < -1 || st.action >= kNumActions) throw InputError(fmt::format("{}: action {} outside [0, 5)", where, st.action));
    if (k > 0) {
      st.reward = Get<double>(j, "reward", where);
      st.cost = Get<double>(j, "cost", where);
      st.terminated = Get<bool>(j, "terminated", where);
      st.truncated = Get<bool>(j, "truncated", where);
    }
    if (j.contains("driver")) st.driver = Get<std::string>(j, "driver", where);
    const auto vehicles = Get<json>(j, "vehicles", where);
    if (!vehicles.is_array() || vehicles.empty()) throw InputError(where + ": 'vehicles' must be a non-empty array");
    for (std::size_t v = 0; v < vehicles.size(); ++v) {
      const json& row = vehicles[v];
      const std::string vw = fmt::format("{}.vehicles[{}]", where, v);
      if (!row.is_array() || row.size() != 7) throw InputError(vw + ": expected 7 fields (x, y, heading, speed, lane, target_lane, crashed)");
      try {
        st.vehicles.push_back({row[0].get<double>(), row[1].get<double>(), row[2].get<double>(), row[3].get<double>(),
                               JsonAs<int>(row[4], vw + " lane"), JsonAs<int>(row[5], vw + " target_lane"), row[6].get<bool>()});
      } catch (const json::exception& e) {
        throw InputError(fmt::format("{}: wrong field type ({})", vw, e.what()));
      }
      const auto& b = st.vehicles.back();
      if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.heading) || !std::isfinite(b.speed)) {
        throw InputError(vw + ": non-finite value");
      }
    }
    ep.steps.push_back(std::move(st));
  }
  return ep;
}

namespace {

EnvConfig ConfigFromCase(const json& doc, const std::string& math) {
  const auto env_id = Get<std::string>(doc, "env_id", "case");
  if (env_id != "highway-v0" && env_id != "highway-fast-v0") {
    throw InputError(fmt::format("case: unsupported env_id '{}' (highway-v0 or highway-fast-v0)", env_id));
  }
  EnvConfig c = ScenarioDefaults(env_id);
  const json& cfg = doc.at("config");
  auto check_type = [&](const char* key, const char* expected) {
    if (cfg.contains(key) && cfg.at(key).at("type") != expected) {
      throw InputError(fmt::format("case: unsupported {} type (only {})", key, expected));
    }
  };
  check_type("observation", "Kinematics");
  check_type("action", "DiscreteMetaAction");
  if (ValueOr(cfg, "controlled_vehicles", 1) != 1) throw InputError("case: only controlled_vehicles = 1 is supported");
  if (ValueOr(cfg, "neighbour_vehicles_connected_lanes", false)) {
    throw InputError("case: neighbour_vehicles_connected_lanes = true is not supported");
  }
  c.lanes = ValueOr(cfg, "lanes_count", c.lanes);
  c.vehicles_count = ValueOr(cfg, "vehicles_count", c.vehicles_count);
  c.simulation_frequency = ValueOr(cfg, "simulation_frequency", c.simulation_frequency);
  c.policy_frequency = ValueOr(cfg, "policy_frequency", c.policy_frequency);
  c.duration = ValueOr(cfg, "duration", c.duration);
  c.vehicles_density = ValueOr(cfg, "vehicles_density", c.vehicles_density);
  c.ego_spacing = ValueOr(cfg, "ego_spacing", c.ego_spacing);
  if (cfg.contains("initial_lane_id") && !cfg.at("initial_lane_id").is_null()) {
    c.initial_lane = JsonAs<int>(cfg.at("initial_lane_id"), "case: config 'initial_lane_id'");
  }
  c.collision_reward = ValueOr(cfg, "collision_reward", c.collision_reward);
  c.right_lane_reward = ValueOr(cfg, "right_lane_reward", c.right_lane_reward);
  c.high_speed_reward = ValueOr(cfg, "high_speed_reward", c.high_speed_reward);
  if (cfg.contains("reward_speed_range")) {
    c.reward_speed_min = cfg.at("reward_speed_range").at(0).get<double>();
    c.reward_speed_max = cfg.at("reward_speed_range").at(1).get<double>();
  }
  c.normalize_reward = ValueOr(cfg, "normalize_reward", c.normalize_reward);
  c.offroad_terminal = ValueOr(cfg, "offroad_terminal", c.offroad_terminal);
  c.math = math;
  Validate(c);
  return c;
}

// The recorded vehicles of a case; their lane indices must name lanes of the case's road (`lanes` of them): the
// simulator indexes its per-lane tables with them (found by the reference_json harness: a lane index of 3 on a
// 3-lane road read past the lane tables in the reset's cost).
std::vector<sim::VehicleInit> VehiclesFromCase(const json& vehicles, int lanes) {
  std::vector<sim::VehicleInit> out;
  for (const json& v : vehicles) {
    const std::string where = fmt::format("initial.vehicles[{}]", out.size());
    sim::VehicleInit init;
    init.x = Get<double>(v, "x", where);
    init.y = Get<double>(v, "y", where);
    init.heading = Get<double>(v, "heading", where);
    init.speed = Get<double>(v, "speed", where);
    init.lane = JsonAs<int>(v.at("lane_index").at(2), "case: " + where + ".lane_index");
    init.target_lane = JsonAs<int>(v.at("target_lane_index").at(2), "case: " + where + ".target_lane_index");
    for (const auto& [name, lane] :
         {std::pair{"lane_index", init.lane}, std::pair{"target_lane_index", init.target_lane}}) {
      if (lane < 0 || lane >= lanes) {
        throw InputError(
            fmt::format("case: {}.{} is lane {}, outside the road's lanes 0..{}", where, name, lane, lanes - 1));
      }
    }
    init.target_speed = Get<double>(v, "target_speed", where);
    init.crashed = Get<bool>(v, "crashed", where);
    init.check_collisions = ValueOr(v, "check_collisions", true, "case: " + where);
    if (!Get<bool>(v, "is_ego", where)) {
      init.timer = Get<double>(v, "timer", where);
      init.delta = v.at("idm_params").at("DELTA").get<double>();
    }
    out.push_back(init);
  }
  if (out.empty()) throw InputError("case: initial.vehicles is empty");
  return out;
}

void CompareVehicles(DiffTable& d, const std::string& prefix, const json& rows, const sim::Traffic& t, bool full) {
  if (static_cast<int>(rows.size()) != t.size()) {
    throw InputError(fmt::format("case: {} has {} vehicles, the simulator {}", prefix, rows.size(), t.size()));
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const json& r = rows[k];
    const int index = JsonAs<int>(r.at(0), fmt::format("case: {} row {}", prefix, k));
    if (index < 0 || index >= t.size()) {
      throw InputError(fmt::format("case: {} row {} names vehicle {} of {}", prefix, k, index, t.size()));
    }
    const auto i = static_cast<std::size_t>(index);
    d.Add(prefix + ".x", r.at(1).get<double>(), t.x[i], static_cast<int>(i));
    d.Add(prefix + ".y", r.at(2).get<double>(), t.y[i], static_cast<int>(i));
    d.Add(prefix + ".heading", r.at(3).get<double>(), t.heading[i], static_cast<int>(i));
    d.Add(prefix + ".speed", r.at(4).get<double>(), t.speed[i], static_cast<int>(i));
    if (!full) {
      d.AddBool(prefix + ".crashed", r.at(5).get<bool>(), t.crashed[i] != 0, static_cast<int>(i));
      continue;
    }
    d.Add(prefix + ".lane_id", r.at(5).get<double>(), t.lane[i], static_cast<int>(i));
    d.Add(prefix + ".target_lane_id", r.at(6).get<double>(), t.target_lane[i], static_cast<int>(i));
    d.Add(prefix + ".target_speed", r.at(7).get<double>(), t.target_speed[i], static_cast<int>(i));
    d.AddBool(prefix + ".crashed", r.at(8).get<bool>(), t.crashed[i] != 0, static_cast<int>(i));
    if (!r.at(9).is_null()) d.Add(prefix + ".timer", r.at(9).get<double>(), t.timer[i], static_cast<int>(i));
    d.Add(prefix + ".steering", r.at(10).get<double>(), t.steering[i], static_cast<int>(i));
    d.Add(prefix + ".acceleration", r.at(11).get<double>(), t.acceleration[i], static_cast<int>(i));
  }
}

// The recorded observation must have the simulator's shape (found by the reference_json harness: a recorded row with
// more entries than the observation has columns read past its buffer).
void CompareObs(DiffTable& d, const json& expected, const std::vector<float>& obs, int cols) {
  const std::size_t rows = obs.size() / static_cast<std::size_t>(cols);
  bool shaped = expected.is_array() && expected.size() == rows;
  for (std::size_t r = 0; shaped && r < rows; ++r) {
    shaped = expected[r].is_array() && expected[r].size() == static_cast<std::size_t>(cols);
  }
  if (!shaped) {
    throw InputError(fmt::format("case: a recorded observation is not {} rows of {} values: {:.80}", rows, cols,
                                 expected.dump()));
  }
  for (std::size_t r = 0; r < expected.size(); ++r) {
    for (std::size_t c = 0; c < expected[r].size(); ++c) {
      d.Add("obs", expected[r][c].get<double>(), obs[r * static_cast<std::size_t>(cols) + c],
            static_cast<int>(r * static_cast<std::size_t>(cols) + c));
    }
  }
}

}  // namespace

CaseComparison CompareHighwayEnvCase(const std::string& json_text, bool from_seed, const std::string& math) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("case: malformed JSON: {}", e.what()));
  }
  try {
    const EnvConfig config = ConfigFromCase(doc, math);
    HighwayEnv env(config);
    const auto recorded = VehiclesFromCase(doc.at("initial").at("vehicles"), config.lanes);
    std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
    DiffTable d;
    d.SetContext("initial");
    if (from_seed) {
      env.Reset(Get<std::uint64_t>(doc, "seed", "case"), obs.data());
      const auto& t = env.world().traffic();
      if (t.size() != static_cast<int>(recorded.size())) {
        throw InputError(
            fmt::format("case: {} vehicles recorded, {} spawned from the seed", recorded.size(), t.size()));
      }
      for (std::size_t i = 0; i < recorded.size(); ++i) {
        d.Add("initial.x", recorded[i].x, t.x[i]);
        d.Add("initial.y", recorded[i].y, t.y[i]);
        d.Add("initial.speed", recorded[i].speed, t.speed[i]);
        d.Add("initial.lane", recorded[i].lane, t.lane[i]);
        d.Add("initial.target_speed", recorded[i].target_speed, t.target_speed[i]);
        if (i > 0) {
          d.Add("initial.timer", recorded[i].timer, t.timer[i]);
          d.Add("initial.delta", recorded[i].delta, t.delta[i]);
        }
      }
    } else {
      env.ResetFromVehicles(recorded, obs.data());
    }
    d.SetContext("reset");
    CompareObs(d, doc.at("initial").at("obs"), obs, kObsFeatures);
    // Frames of the first policy steps.
    const json& frames = doc.at("frames");
    env.SetFrameObserver([&](int frame) {
      for (const json& f : frames) {
        d.SetContext(fmt::format("frame {}", frame));
        if (JsonAs<int>(f.at("frame"), "case: a frame's 'frame'") == frame)
          CompareVehicles(d, "frame", f.at("vehicles"), env.world().traffic(), false);
      }
    });
    const json& steps = doc.at("steps");
    std::size_t policy_steps = 0;
    for (const json& s : steps) policy_steps += JsonAs<int>(s.at("t"), "case: a step's 't'") > 0 ? 1 : 0;
    if (policy_steps == 0) throw InputError("case: 'steps' holds no policy step after t = 0: nothing to compare");
    if (doc.contains("actions") && doc.at("actions").size() != policy_steps) {
      throw InputError(fmt::format("case: 'actions' has {} entries, 'steps' {} policy steps", doc.at("actions").size(),
                                   policy_steps));
    }
    for (const json& s : steps) {
      const int t_step = JsonAs<int>(s.at("t"), "case: a step's 't'");
      d.SetContext(fmt::format("step {}", t_step));
      if (t_step > 0) {
        StepResult r;
        const int action = JsonAs<int>(s.at("action"), "case: a step's 'action'");
        if (action < 0 || action >= kNumActions) {
          throw InputError(fmt::format("case: step {}: action {} outside [0, {})", t_step, action, kNumActions));
        }
        obs = env.Step(action, &r);
        d.SetContext(fmt::format("step {}", t_step));
        d.Add("reward", s.at("reward").get<double>(), r.reward);
        d.AddBool("terminated", s.at("terminated").get<bool>(), r.terminated);
        d.AddBool("truncated", s.at("truncated").get<bool>(), r.truncated);
        const json& ir = s.at("info_rewards");
        d.Add("info_rewards.collision_reward", ir.at("collision_reward").get<double>(), r.info.term[0]);
        d.Add("info_rewards.right_lane_reward", ir.at("right_lane_reward").get<double>(), r.info.term[1]);
        d.Add("info_rewards.high_speed_reward", ir.at("high_speed_reward").get<double>(), r.info.term[2]);
        d.Add("info_rewards.on_road_reward", ir.at("on_road_reward").get<double>(), r.info.term[3]);
        d.Add("time", s.at("time").get<double>(), env.time());
      }
      CompareVehicles(d, "vehicle", s.at("vehicles"), env.world().traffic(), true);
      CompareObs(d, s.at("obs"), obs, kObsFeatures);
      d.Add("ego_speed_index", s.at("ego_speed_index").get<double>(), env.world().traffic().ego_speed_index);
    }
    return d.Finish(from_seed ? "seed" : "initial");
  } catch (const json::exception& e) {
    throw InputError(fmt::format("case: unexpected structure: {}", e.what()));
  }
}

}  // namespace sratrl::env
