#include "sratrl/env/family/family_reference.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "sratrl/core/check.h"
#include "sratrl/core/json_value.h"
#include "sratrl/env/diff_table.h"
#include "sratrl/env/family/family_env.h"

namespace sratrl::env::family {
namespace {

using json = nlohmann::json;
using sim::net::LaneIndex;
using sim::net::NetVehicle;
using sim::net::ObjectKind;
using sim::net::RoadNetwork;

const json& At(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(fmt::format("{}: missing key '{}'", where, key));
  return j.at(key);
}

template <typename T>
T Get(const json& j, const char* key, const std::string& where) {
  return JsonAs<T>(At(j, key, where), fmt::format("{}: '{}'", where, key));
}

double Number(const json& j, const char* key, const std::string& where) {
  const json& v = At(j, key, where);
  if (!v.is_number()) throw InputError(fmt::format("{}: '{}' is {}, not a number", where, key, v.dump()));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(fmt::format("{}: '{}' is not finite", where, key));
  return x;
}

const json& Array(const json& j, const char* key, const std::string& where) {
  const json& v = At(j, key, where);
  if (!v.is_array()) throw InputError(fmt::format("{}: '{}' is not an array", where, key));
  return v;
}

int NodeOf(const RoadNetwork& net, const json& name, const std::string& where) {
  if (!name.is_string()) throw InputError(fmt::format("{}: a node name is {}, not a string", where, name.dump()));
  const int n = net.FindNode(name.get<std::string>());
  if (n < 0) throw InputError(fmt::format("{}: node '{}' is not in the env's road", where, name.get<std::string>()));
  return n;
}

// A [from, to, id] tuple that names a lane of `net` (id null: highway-env's None, allowed where `none_ok`).
LaneIndex LaneOf(const RoadNetwork& net, const json& j, const std::string& where, bool none_ok) {
  if (!j.is_array() || j.size() != 3) throw InputError(fmt::format("{}: a lane index is {}, not [from, to, id]", where, j.dump()));
  LaneIndex i{NodeOf(net, j[0], where), NodeOf(net, j[1], where), LaneIndex::kNoId};
  if (!j[2].is_null() || !none_ok) i.id = JsonAs<int>(j[2], where + ": a lane id");
  const int lanes = net.LaneCount(i.from, i.to);
  if (lanes == 0) throw InputError(fmt::format("{}: the road has no edge {} -> {}", where, j[0].dump(), j[1].dump()));
  if (i.id != LaneIndex::kNoId && (i.id < 0 || i.id >= lanes)) {
    throw InputError(fmt::format("{}: lane {} does not exist ({} lanes on that edge)", where, j.dump(), lanes));
  }
  return i;
}

std::array<std::uint64_t, 6> RngState(const json& j, const std::string& where) {
  const auto u128 = [&](const char* key) {
    const json& v = At(j, key, where);
    if (!v.is_string() || v.get<std::string>().empty()) throw InputError(fmt::format("{}: '{}' is not a decimal string", where, key));
    Uint128 x = 0;
    for (const char c : v.get<std::string>()) {
      if (c < '0' || c > '9') throw InputError(fmt::format("{}: '{}' is not a decimal string", where, key));
      const Uint128 next = x * 10 + static_cast<unsigned>(c - '0');
      if (next / 10 != x) throw InputError(fmt::format("{}: '{}' does not fit 128 bits", where, key));
      x = next;
    }
    return x;
  };
  const Uint128 state = u128("state"), inc = u128("inc");
  return {static_cast<std::uint64_t>(state >> 64), static_cast<std::uint64_t>(state),
          static_cast<std::uint64_t>(inc >> 64),   static_cast<std::uint64_t>(inc),
          Get<std::uint64_t>(j, "has_uint32", where), Get<std::uint32_t>(j, "uinteger", where)};
}

// A recorded vehicle as the simulator's, for the replay from the recorded state.
NetVehicle VehicleOf(const sim::net::NetWorld& w, const json& v, const std::string& where) {
  const std::string cls = Get<std::string>(v, "class", where);
  if (cls != "MDPVehicle" && cls != "IDMVehicle") {
    throw InputError(fmt::format("{}: class '{}' is not MDPVehicle or IDMVehicle", where, cls));
  }
  const auto& net = w.network();
  NetVehicle n = w.Make(cls == "MDPVehicle" ? ObjectKind::kMdp : ObjectKind::kIdm,
                        {Number(v, "x", where), Number(v, "y", where)}, Number(v, "heading", where),
                        Number(v, "speed", where));
  n.uid = Get<int>(v, "uid", where);
  n.length = Number(v, "LENGTH", where);
  n.width = Number(v, "WIDTH", where);
  n.diagonal = std::sqrt(n.length * n.length + n.width * n.width);
  n.lane_index = LaneOf(net, At(v, "lane_index", where), where + " lane_index", false);
  n.target_lane_index = LaneOf(net, At(v, "target_lane_index", where), where + " target_lane_index", false);
  n.crashed = Get<bool>(v, "crashed", where);
  n.target_speed = Number(v, "target_speed", where);
  n.route.clear();
  for (const json& r : Array(v, "route", where)) n.route.push_back(LaneOf(net, r, where + " route", true));
  n.has_route = !n.route.empty();
  if (v.contains("is_yielding")) {
    n.is_yielding = Get<bool>(v, "is_yielding", where);
    n.yield_timer = Get<int>(v, "yield_timer", where);
  }
  if (n.kind == ObjectKind::kIdm) {
    n.timer = Number(v, "timer", where);
    n.enable_lane_change = Get<bool>(v, "enable_lane_change", where);
    const json& p = At(v, "idm_params", where);
    const std::string pw = where + " idm_params";
    n.idm.acc_max = Number(p, "ACC_MAX", pw);
    n.idm.comfort_acc_max = Number(p, "COMFORT_ACC_MAX", pw);
    n.idm.comfort_acc_min = Number(p, "COMFORT_ACC_MIN", pw);
    n.idm.distance_wanted = Number(p, "DISTANCE_WANTED", pw);
    n.idm.time_wanted = Number(p, "TIME_WANTED", pw);
    n.idm.delta = Number(p, "DELTA", pw);
    n.mobil.politeness = Number(p, "POLITENESS", pw);
    n.mobil.min_acc_gain = Number(p, "LANE_CHANGE_MIN_ACC_GAIN", pw);
    n.mobil.max_braking_imposed = Number(p, "LANE_CHANGE_MAX_BRAKING_IMPOSED", pw);
    n.mobil.lane_change_delay = Number(p, "LANE_CHANGE_DELAY", pw);
  } else {
    n.target_speeds.clear();
    for (const json& s : Array(v, "target_speeds", where)) n.target_speeds.push_back(JsonAs<double>(s, where + " target_speeds"));
    if (n.target_speeds.empty()) throw InputError(where + ": 'target_speeds' is empty");
    n.speed_index = Get<int>(v, "speed_index", where);
    if (n.speed_index < 0 || n.speed_index >= static_cast<int>(n.target_speeds.size())) {
      throw InputError(fmt::format("{}: speed_index {} is outside target_speeds", where, n.speed_index));
    }
  }
  return n;
}

class FamilyComparison {
 public:
  FamilyComparison(const json& doc, bool from_seed) : doc_(doc), from_seed_(from_seed) {}

  CaseComparison Run() {
    const std::string env_id = Get<std::string>(doc_, "env_id", "family");
    const auto id = FamilyIdNamed(env_id);
    if (!id) throw InputError(fmt::format("family: env_id '{}' is not merge-v0, roundabout-v0 or intersection-v0", env_id));
    FamilyEnv env(*id);
    CompareRoad(env.BuildRoad());
    const json& initial = At(doc_, "initial", "family");
    FamilyStep first = from_seed_ ? env.Reset(Get<std::uint64_t>(doc_, "seed", "family")) : Restore(env, initial);
    d_.SetContext("reset");
    CompareVehicles(env, Array(initial, "vehicles", "family: initial"), "initial", false);
    CompareObs(At(initial, "obs", "family: initial"), first.obs, "reset obs");
    std::map<long, const json*> frames;
    for (const json& f : Array(doc_, "frames", "family")) frames[Get<long>(f, "frame", "family: a frame")] = &f;
    env.SetFrameObserver([&](long frame) {
      const auto it = frames.find(frame);
      if (it == frames.end()) return;
      d_.SetContext(fmt::format("frame {}", frame));
      CompareFrame(env, Array(*it->second, "vehicles", fmt::format("family: frame {}", frame)));
    });
    for (const json& s : Array(doc_, "steps", "family")) {
      const int t = Get<int>(s, "t", "family: a step");
      const std::string where = fmt::format("family: step {}", t);
      const int action = Get<int>(s, "action", where);
      if (action < 0 || action >= env.NumActions()) throw InputError(fmt::format("{}: action {} is out of range", where, action));
      const FamilyStep r = env.Step(action);
      d_.SetContext(fmt::format("step {}", t));
      d_.Add("reward", Number(s, "reward", where), r.reward);
      d_.AddBool("terminated", Get<bool>(s, "terminated", where), r.terminated);
      d_.AddBool("truncated", Get<bool>(s, "truncated", where), r.truncated);
      d_.Add("time", Number(s, "time", where), env.time());
      const json& terms = At(s, "info_rewards", where);
      for (const auto& [name, value] : r.reward_terms) {
        d_.Add("info.rewards." + name, terms.contains(name) ? JsonAs<double>(terms.at(name), where + " " + name) : NAN,
               value);
      }
      CompareObs(At(s, "obs", where), r.obs, where + " obs");
      CompareVehicles(env, Array(s, "vehicles", where), where, true);
      if (s.contains("rng_after")) {
        const auto want = RngState(s.at("rng_after"), where + " rng_after");
        d_.AddBool("rng_after", true, want == env.rng().GetState());
      }
    }
    return d_.Finish(from_seed_ ? "seed" : "initial");
  }

 private:
  FamilyStep Restore(FamilyEnv& env, const json& initial) {
    sim::net::NetWorld world(env.BuildRoad(), sim::net::NetWorldParams{});
    int ego_uid = -1, next_uid = 0;
    const json& vehicles = Array(initial, "vehicles", "family: initial");
    for (std::size_t k = 0; k < vehicles.size(); ++k) {
      const std::string where = fmt::format("family: initial vehicle {}", k);
      NetVehicle v = VehicleOf(world, vehicles[k], where);
      if (Get<bool>(vehicles[k], "is_ego", where)) ego_uid = v.uid;
      next_uid = std::max(next_uid, v.uid + 1);
      world.Add(std::move(v));
    }
    if (ego_uid < 0) throw InputError("family: initial: no vehicle is the ego");
    for (const json& o : Array(At(doc_, "road", "family"), "objects", "family: road")) {
      const std::string where = "family: road object";
      if (Get<std::string>(o, "class", where) != "Obstacle") throw InputError(where + ": only Obstacle is known");
      world.AddObject(world.Make(ObjectKind::kObstacle, {Number(o, "x", where), Number(o, "y", where)},
                                 Number(o, "heading", where), 0));
    }
    // The uids of vehicles removed during reset (intersection-v0) are spent: the next spawn takes the next free one.
    for (const json& s : doc_.value("spawn_log", json::array())) {
      if (Get<int>(s, "policy_step", "family: spawn_log") > 0) break;
      if (s.contains("vehicle") && s["vehicle"].is_object()) {
        next_uid = std::max(next_uid, Get<int>(s["vehicle"], "uid", "family: spawn_log") + 1);
      }
    }
    Pcg64 rng(0);
    rng.SetState(RngState(At(doc_, "rng_after_reset", "family"), "family: rng_after_reset"));
    const long frames = env.config().id == FamilyId::kIntersection ? 3L * env.config().simulation_frequency : 0;
    return env.StartFrom(std::move(world), rng, ego_uid, next_uid, frames);
  }

  void CompareRoad(const RoadNetwork& net) {
    const json& lanes = Array(At(doc_, "road", "family"), "lanes", "family: road");
    std::size_t k = 0;
    d_.SetContext("road");
    for (const auto& e : net.Edges()) {
      for (std::size_t id = 0; id < e.lanes.size(); ++id, ++k) {
        if (k >= lanes.size()) throw InputError(fmt::format("family: road: {} lanes, the env has more", lanes.size()));
        const std::string where = fmt::format("family: road lane {}", k);
        const LaneIndex want = LaneOf(net, At(lanes[k], "index", where), where, false);
        d_.AddBool("road.lane_index", true, want == LaneIndex{e.from, e.to, static_cast<int>(id)}, static_cast<int>(k));
        const std::string cls = Get<std::string>(lanes[k], "class", where);
        if (cls != "StraightLane" && cls != "SineLane" && cls != "CircularLane") {
          throw InputError(fmt::format("{}: lane class '{}' is not StraightLane, SineLane or CircularLane", where, cls));
        }
        const sim::net::Lane& l = e.lanes[id];
        d_.Add("road.length", Number(lanes[k], "length", where), l.length, static_cast<int>(k));
        d_.Add("road.width", Number(lanes[k], "width", where), l.width, static_cast<int>(k));
        d_.Add("road.speed_limit", Number(lanes[k], "speed_limit", where), l.speed_limit, static_cast<int>(k));
      }
    }
    if (k != lanes.size()) throw InputError(fmt::format("family: road: {} lanes, the env has {}", lanes.size(), k));
  }

  const NetVehicle* Find(const FamilyEnv& env, int uid) {
    for (const NetVehicle& v : env.world().vehicles()) {
      if (v.uid == uid) return &v;
    }
    return nullptr;
  }

  void CompareVehicles(const FamilyEnv& env, const json& rows, const std::string& where, bool after_step) {
    const auto& net = env.world().network();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const json& r = rows[k];
      const std::string vw = fmt::format("{} vehicle {}", where, k);
      const int uid = Get<int>(r, "uid", vw);
      const NetVehicle* v = Find(env, uid);
      d_.AddBool("vehicles.present", true, v != nullptr, uid);
      if (v == nullptr) continue;
      d_.Add("vehicles.x", Number(r, "x", vw), v->position.x, uid);
      d_.Add("vehicles.y", Number(r, "y", vw), v->position.y, uid);
      d_.Add("vehicles.heading", Number(r, "heading", vw), v->heading, uid);
      d_.Add("vehicles.speed", Number(r, "speed", vw), v->speed, uid);
      d_.AddBool("vehicles.crashed", Get<bool>(r, "crashed", vw), v->crashed, uid);
      if (r.contains("target_speed")) d_.Add("vehicles.target_speed", Number(r, "target_speed", vw), v->target_speed, uid);
      d_.AddBool("vehicles.lane_index", true, LaneOf(net, At(r, "lane_index", vw), vw, false) == v->lane_index, uid);
      d_.AddBool("vehicles.target_lane_index", true,
                 LaneOf(net, At(r, "target_lane_index", vw), vw, false) == v->target_lane_index, uid);
      if (r.contains("route")) {
        sim::net::Route route;
        for (const json& x : Array(r, "route", vw)) route.push_back(LaneOf(net, x, vw + " route", true));
        d_.AddBool("vehicles.route", true, route == v->route, uid);
      }
      if (r.contains("is_yielding")) d_.AddBool("vehicles.is_yielding", Get<bool>(r, "is_yielding", vw), v->is_yielding, uid);
      if (after_step) {
        d_.Add("vehicles.steering", Number(r, "steering", vw), v->steering, uid);
        d_.Add("vehicles.acceleration", Number(r, "acceleration", vw), v->acceleration, uid);
        if (r.contains("timer")) d_.Add("vehicles.timer", Number(r, "timer", vw), v->timer, uid);
      }
    }
    d_.Add("vehicles.count", static_cast<double>(rows.size()), static_cast<double>(env.world().vehicles().size()));
  }

  // A frame row is [index in road.vehicles, x, y, heading, speed, crashed] (the recorder's frames use the index).
  void CompareFrame(const FamilyEnv& env, const json& rows) {
    const auto& vehicles = env.world().vehicles();
    d_.Add("frames.count", static_cast<double>(rows.size()), static_cast<double>(vehicles.size()));
    for (const json& r : rows) {
      if (!r.is_array() || r.size() != 6) throw InputError("family: a frame row is not [index, x, y, heading, speed, crashed]");
      const int i = JsonAs<int>(r[0], "family: a frame row's index");
      if (i < 0 || i >= static_cast<int>(vehicles.size())) {
        d_.AddBool("frames.present", true, false, i);
        continue;
      }
      const NetVehicle& v = vehicles[static_cast<std::size_t>(i)];
      d_.Add("frames.x", JsonAs<double>(r[1], "frame x"), v.position.x, i);
      d_.Add("frames.y", JsonAs<double>(r[2], "frame y"), v.position.y, i);
      d_.Add("frames.heading", JsonAs<double>(r[3], "frame heading"), v.heading, i);
      d_.Add("frames.speed", JsonAs<double>(r[4], "frame speed"), v.speed, i);
      d_.AddBool("frames.crashed", JsonAs<bool>(r[5], "frame crashed"), v.crashed, i);
    }
  }

  void CompareObs(const json& rows, const std::vector<float>& obs, const std::string& where) {
    if (!rows.is_array()) throw InputError(where + " is not an array of rows");
    std::size_t k = 0;
    for (const json& row : rows) {
      if (!row.is_array()) throw InputError(where + ": a row is not an array");
      for (const json& x : row) {
        const double want = JsonAs<double>(x, where);
        d_.Add("obs", want, k < obs.size() ? static_cast<double>(obs[k]) : NAN, static_cast<int>(k));
        ++k;
      }
    }
    if (k != obs.size()) d_.Add("obs.size", static_cast<double>(k), static_cast<double>(obs.size()));
  }

  const json& doc_;
  bool from_seed_;
  env::DiffTable d_;
};

json Parse(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("family: malformed JSON ({})", e.what()));
  }
}

}  // namespace

bool IsFamilyReference(const std::string& json_text) {
  const json doc = json::parse(json_text, nullptr, false);
  return doc.is_object() && doc.contains("schema") && doc["schema"] == "family-1";
}

CaseComparison CompareFamilyCase(const std::string& json_text, bool from_seed) {
  const json doc = Parse(json_text);
  if (!doc.is_object() || doc.value("schema", json()) != "family-1") throw InputError("family: 'schema' is not 'family-1'");
  try {
    return FamilyComparison(doc, from_seed).Run();
  } catch (const std::out_of_range& e) {  // a lane the recording's vehicles reach that the road lacks
    throw InputError(fmt::format("family: {}", e.what()));
  }
}

}  // namespace sratrl::env::family
