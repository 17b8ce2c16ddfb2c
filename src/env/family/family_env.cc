#include "sratrl/env/family/family_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "sratrl/env/family/roads.h"
#include "sratrl/sim/numeric.h"

namespace sratrl::env::family {
namespace {

using sim::Vec2;
using sim::net::LaneIndex;
using sim::net::Meta;
using sim::net::NetVehicle;
using sim::net::NetWorld;
using sim::net::ObjectKind;

constexpr double kPerceptionDistance = 5.0 * 40.0;  // AbstractEnv.PERCEPTION_DISTANCE = 5 * Vehicle.MAX_SPEED

bool Contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

}  // namespace

const char* FamilyEnvName(FamilyId id) {
  switch (id) {
    case FamilyId::kMerge: return "merge-v0";
    case FamilyId::kRoundabout: return "roundabout-v0";
    case FamilyId::kIntersection: return "intersection-v0";
  }
  return "?";
}

std::optional<FamilyId> FamilyIdNamed(const std::string& name) {
  for (const FamilyId id : {FamilyId::kMerge, FamilyId::kRoundabout, FamilyId::kIntersection}) {
    if (name == FamilyEnvName(id)) return id;
  }
  return std::nullopt;
}

FamilyEnv::FamilyEnv(FamilyId id, const nlohmann::json& delta)
    : dict_(ConfigureFamilyDict(id, DefaultFamilyDict(id), delta)) {
  config_ = FamilyConfigFromDict(id, dict_);
  SetActions();
  world_ = std::make_unique<NetWorld>(BuildRoad(), sim::net::NetWorldParams{});
}

void FamilyEnv::SetActions() {
  if (config_.longitudinal && config_.lateral) {
    actions_ = {Meta::kLaneLeft, Meta::kIdle, Meta::kLaneRight, Meta::kFaster, Meta::kSlower};
  } else if (config_.longitudinal) {
    actions_ = {Meta::kSlower, Meta::kIdle, Meta::kFaster};
  } else if (config_.lateral) {
    actions_ = {Meta::kLaneLeft, Meta::kIdle, Meta::kLaneRight};
  } else {
    throw std::invalid_argument("At least longitudinal or lateral actions must be included");
  }
}

void FamilyEnv::Configure(const nlohmann::json& delta) {
  nlohmann::json next = ConfigureFamilyDict(config_.id, pending_ ? pending_->second : dict_, delta);
  pending_ = std::make_pair(FamilyConfigFromDict(config_.id, next), std::move(next));
}

sim::net::RoadNetwork FamilyEnv::BuildRoad() const {
  switch (config_.id) {
    case FamilyId::kMerge: return MergeRoad();
    case FamilyId::kRoundabout: return RoundaboutRoad();
    case FamilyId::kIntersection: return IntersectionRoad();
  }
  return {};
}

NetVehicle& FamilyEnv::Ego() {
  for (NetVehicle& v : world_->vehicles()) {
    if (v.uid == ego_uid_) return v;
  }
  throw std::logic_error("the ego is not on the road");
}

const NetVehicle& FamilyEnv::Ego() const { return const_cast<FamilyEnv*>(this)->Ego(); }

NetVehicle& FamilyEnv::AddVehicle(NetVehicle v) {
  v.uid = next_uid_++;
  return world_->Add(std::move(v));
}

FamilyStep FamilyEnv::Reset(std::optional<std::uint64_t> seed) {
  if (pending_) {  // configure() takes effect at the reset, as highway-env's spaces and types do
    config_ = std::move(pending_->first);
    dict_ = std::move(pending_->second);
    pending_.reset();
    SetActions();
  }
  if (seed) rng_ = Pcg64(*seed);
  world_ = std::make_unique<NetWorld>(BuildRoad(), sim::net::NetWorldParams{});
  time_ = 0;
  env_frames_ = road_frames_ = 0;
  next_uid_ = 0;
  obs_range_.reset();
  MakeVehicles();
  return Result(-1);
}

FamilyStep FamilyEnv::StartFrom(NetWorld world, const Pcg64& rng, int ego_uid, int next_uid, long frames) {
  world_ = std::make_unique<NetWorld>(std::move(world));
  rng_ = rng;
  ego_uid_ = ego_uid;
  next_uid_ = next_uid;
  time_ = 0;
  env_frames_ = 0;
  road_frames_ = frames;
  obs_range_.reset();
  return Result(-1);
}

void FamilyEnv::MakeVehicles() {
  switch (config_.id) {
    case FamilyId::kMerge: MakeMergeVehicles(); break;
    case FamilyId::kRoundabout: MakeRoundaboutVehicles(); break;
    case FamilyId::kIntersection: MakeIntersectionVehicles(); break;
  }
}

void FamilyEnv::MakeMergeVehicles() {
  NetWorld& w = *world_;
  const auto& net = w.network();
  const int a = net.FindNode("a"), b = net.FindNode("b");
  w.AddObject(w.Make(ObjectKind::kObstacle, MergeObstaclePosition(net), 0, 0));
  const Vec2 ego_at = sim::net::LanePosition(net.GetLane({a, b, 1}), 30.0, 0.0);
  ego_uid_ = AddVehicle(w.MakeEgo(ego_at, 0, 30.0, config_.target_speeds)).uid;
  for (const auto& [s, speed] : {std::pair{90.0, 29.0}, {70.0, 31.0}, {5.0, 31.5}}) {
    const auto lane = static_cast<int>(rng_.Integers(2));
    const double longitudinal = s + rng_.Uniform(-5.0, 5.0);
    const Vec2 p = sim::net::LanePosition(net.GetLane({a, b, lane}), longitudinal, 0.0);
    const double v = speed + rng_.Uniform(-1.0, 1.0);
    AddVehicle(w.Make(ObjectKind::kIdm, p, 0, v));
  }
  const int j = net.FindNode("j"), k = net.FindNode("k");
  NetVehicle merger = w.Make(ObjectKind::kIdm, sim::net::LanePosition(net.GetLane({j, k, 0}), 110.0, 0.0), 0, 20.0);
  merger.target_speed = 30.0;
  AddVehicle(std::move(merger));
}

void FamilyEnv::MakeRoundaboutVehicles() {
  NetWorld& w = *world_;
  const auto& net = w.network();
  const double position_deviation = 2.0, speed_deviation = 2.0;
  const sim::net::Lane& ego_lane = net.GetLane({net.FindNode("ser"), net.FindNode("ses"), 0});
  NetVehicle ego = w.MakeEgo(sim::net::LanePosition(ego_lane, 125.0, 0.0), sim::net::HeadingAt(ego_lane, 140.0), 8.0,
                             config_.target_speeds);
  w.PlanRouteTo(ego, "nxs");
  ego_uid_ = AddVehicle(std::move(ego)).uid;
  static const std::array<const char*, 3> kDestinations = {"exr", "sxr", "nxr"};
  const auto destination = [&]() -> const char* { return kDestinations[static_cast<std::size_t>(rng_.Integers(3))]; };
  const auto add = [&](const char* from, const char* to, int id, double s_mean, bool incoming) {
    const double s = s_mean + rng_.StandardNormal() * position_deviation;
    const double v = 16.0 + rng_.StandardNormal() * speed_deviation;
    NetVehicle car = w.MakeOnLane(ObjectKind::kIdm, {net.FindNode(from), net.FindNode(to), id}, s, v);
    if (incoming && config_.incoming_vehicle_destination.has_value()) {
      w.PlanRouteTo(car, kDestinations[static_cast<std::size_t>(*config_.incoming_vehicle_destination)]);
    } else {
      w.PlanRouteTo(car, destination());
    }
    car.idm.delta = rng_.Uniform(car.idm.delta_min, car.idm.delta_max);  // randomize_behavior
    AddVehicle(std::move(car));
  };
  add("we", "sx", 1, 5.0, true);
  add("we", "sx", 0, 20.0 * 1.0, false);
  add("we", "sx", 0, 20.0 * -1.0, false);
  add("eer", "ees", 0, 50.0, false);
}

bool FamilyEnv::SpawnIntersectionVehicle(double longitudinal, double position_deviation, double speed_deviation,
                                         double spawn_probability, bool go_straight) {
  if (rng_.NextDouble() > spawn_probability) return false;
  std::vector<std::int64_t> route = rng_.ChoiceWithoutReplacement(4, 2);
  if (go_straight) route[1] = (route[0] + 2) % 4;
  NetWorld& w = *world_;
  const auto& net = w.network();

  const double s = longitudinal + 5.0 + rng_.StandardNormal() * position_deviation;
  const double v = 8.0 + rng_.StandardNormal() * speed_deviation;
  NetVehicle car = w.MakeOnLane(ObjectKind::kIdm, {net.FindNode(fmt::format("o{}", route[0])), net.FindNode(fmt::format("ir{}", route[0])), 0}, s, v);
  // intersection-v0's _make_vehicles sets these IDMVehicle class attributes (for its cars only here).
  car.idm.distance_wanted = 7;
  car.idm.comfort_acc_max = 6;
  car.idm.comfort_acc_min = -3;
  for (const NetVehicle& o : w.vehicles()) {
    if (sim::net::Norm2({o.position.x - car.position.x, o.position.y - car.position.y}) < 15) return false;
  }
  w.PlanRouteTo(car, fmt::format("o{}", route[1]));
  car.idm.delta = rng_.Uniform(car.idm.delta_min, car.idm.delta_max);
  AddVehicle(std::move(car));
  return true;
}

void FamilyEnv::MakeIntersectionVehicles() {
  const int n = config_.initial_vehicle_count;
  const double dt = 1.0 / config_.simulation_frequency;
  for (int t = 0; t + 1 < n; ++t) {
    const double at = static_cast<double>(t) * (80.0 / (n - 1));  // np.linspace(0, 80, n)[t]
    SpawnIntersectionVehicle(at, 1.0, 1.0, 0.6, false);
  }
  for (int k = 0; k < 3 * config_.simulation_frequency; ++k) {  // 3 s of the road alone
    world_->Act();
    Frame(dt);
  }
  SpawnIntersectionVehicle(60, 0.1, 0.0, 1.0, true);
  NetWorld& w = *world_;
  const auto& net = w.network();
  const sim::net::Lane& ego_lane = net.GetLane({net.FindNode("o0"), net.FindNode("ir0"), 0});
  const double s = 60.0 + 5.0 * rng_.Normal(1.0, 1.0);
  NetVehicle ego = w.MakeEgo(sim::net::LanePosition(ego_lane, s, 0.0), sim::net::HeadingAt(ego_lane, 60.0),
                             ego_lane.speed_limit, config_.target_speeds);
  // `config["destination"] or "o" + str(np_random.integers(1, 4))`
  w.PlanRouteTo(ego, !config_.destination.empty() ? config_.destination : fmt::format("o{}", 1 + rng_.Integers(3)));
  ego.speed_index = sim::SpeedToIndex(ego.target_speeds, ego_lane.speed_limit);
  ego.target_speed = ego.target_speeds[static_cast<std::size_t>(ego.speed_index)];
  const Vec2 at = ego.position;
  ego_uid_ = AddVehicle(std::move(ego)).uid;
  auto& vs = w.vehicles();
  vs.erase(std::remove_if(vs.begin(), vs.end(),
                          [&](const NetVehicle& v) {
                            return v.uid != ego_uid_ &&
                                   sim::net::Norm2({v.position.x - at.x, v.position.y - at.y}) < 20;
                          }),
           vs.end());
}

void FamilyEnv::ClearIntersectionVehicles() {
  const auto& net = world_->network();
  auto& vs = world_->vehicles();
  const auto leaving = [&](const NetVehicle& v) {
    const sim::net::Lane& lane = net.GetLane(v.lane_index);
    return Contains(net.NodeName(v.lane_index.from), "il") && Contains(net.NodeName(v.lane_index.to), "o") &&
           sim::net::LocalCoordinates(lane, v.position).s >= lane.length - 4 * v.length;
  };
  vs.erase(std::remove_if(vs.begin(), vs.end(),
                          [&](const NetVehicle& v) { return v.uid != ego_uid_ && (leaving(v) || !v.has_route); }),
           vs.end());
}

// ---- the regulated road (intersection-v0) ----------------------------------------------------------------------

namespace {

struct Rect {
  Vec2 center;
  double length, width, angle;
  double c, s;  // cos and sin of the angle, computed once (rect_corners and the point test each take them)
};

Rect MakeRect(Vec2 center, double length, double width, double angle) {
  return {center, length, width, angle, std::cos(angle), std::sin(angle)};
}

// utils.point_in_rotated_rectangle, with its rotation by +angle (a quirk: the inverse rotation is meant).
bool PointInRotatedRectangle(Vec2 p, const Rect& r) {
  const Vec2 d{p.x - r.center.x, p.y - r.center.y};
  const Vec2 ru{sim::net::Dot2({r.c, -r.s}, d), sim::net::Dot2({r.s, r.c}, d)};
  return -r.length / 2 <= ru.x && ru.x <= r.length / 2 && -r.width / 2 <= ru.y && ru.y <= r.width / 2;
}

// has_corner_inside(r1, r2): any of r1's corners, centre and edge midpoints in r2.
bool HasCornerInside(const Rect& r1, const Rect& r2) {
  const double hl = r1.length / 2, hw = r1.width / 2;
  const std::array<Vec2, 9> points = {Vec2{-hl - 0, 0 - hw}, Vec2{-hl + 0, -0.0 + hw}, Vec2{hl + 0, 0 + hw},
                                      Vec2{hl - 0, 0 - hw},  Vec2{0, 0},             Vec2{-hl, -0.0},
                                      Vec2{hl, 0},           Vec2{-0.0, -hw},        Vec2{0, hw}};
  for (const Vec2& q : points) {
    const Vec2 p{sim::net::Dot2({r1.c, -r1.s}, q) + r1.center.x, sim::net::Dot2({r1.s, r1.c}, q) + r1.center.y};
    if (PointInRotatedRectangle(p, r2)) return true;
  }
  return false;
}

constexpr int kPredictions = 11;  // np.arange(0.25, 3, 0.25)

}  // namespace

// predict_trajectory_constant_speed at t = 0.25 ... 2.75 s: along the route from the current lane's s.
std::array<FamilyEnv::Pose, 11> FamilyEnv::Predict(const NetVehicle& v) const {
  const auto& net = world_->network();
  const sim::net::Lane& lane = net.GetLane(v.lane_index);
  const double s = sim::net::LocalCoordinates(lane, v.position).s;
  const sim::net::Route single{v.lane_index};
  const sim::net::Route& route = v.has_route && !v.route.empty() ? v.route : single;
  std::array<Pose, kPredictions> out;
  for (int k = 0; k < kPredictions; ++k) {
    const auto [p, h] = net.PositionHeadingAlongRoute(route, s + v.speed * (0.25 * (k + 1)), 0, v.lane_index);
    out[static_cast<std::size_t>(k)] = {p, h};
  }
  return out;
}

bool FamilyEnv::ConflictPossible(const NetVehicle& a, const std::array<Pose, 11>& pa, const NetVehicle& b,
                                 const std::array<Pose, 11>& pb) const {
  for (std::size_t k = 0; k < kPredictions; ++k) {
    const Vec2 p1 = pa[k].position, p2 = pb[k].position;
    if (sim::net::Norm2({p2.x - p1.x, p2.y - p1.y}) > a.length) continue;
    const Rect r1 = MakeRect(p1, 1.5 * a.length, 0.9 * a.width, pa[k].heading);
    const Rect r2 = MakeRect(p2, 1.5 * b.length, 0.9 * b.width, pb[k].heading);
    if (HasCornerInside(r1, r2) || HasCornerInside(r2, r1)) return true;
  }
  return false;
}

void FamilyEnv::EnforceRoadRules() {
  auto& vs = world_->vehicles();
  const auto& net = world_->network();
  for (NetVehicle& v : vs) {
    if (!v.is_yielding) continue;
    if (v.yield_timer >= 0.0 * 2) {  // YIELD_DURATION * REGULATION_FREQUENCY
      v.target_speed = net.GetLane(v.lane_index).speed_limit;
      v.is_yielding = false;
    } else {
      ++v.yield_timer;
    }
  }
  // Each car's predicted poses once: a yield changes only target speeds, which the prediction does not read.
  std::vector<std::array<Pose, kPredictions>> predicted;
  predicted.reserve(vs.size());
  for (const NetVehicle& v : vs) predicted.push_back(Predict(v));
  for (std::size_t i = 0; i + 1 < vs.size(); ++i) {
    for (std::size_t j = i + 1; j < vs.size(); ++j) {
      if (!ConflictPossible(vs[i], predicted[i], vs[j], predicted[j])) continue;
      const int p1 = net.GetLane(vs[i].lane_index).priority, p2 = net.GetLane(vs[j].lane_index).priority;
      NetVehicle* yielding = nullptr;
      if (p1 > p2) {
        yielding = &vs[j];
      } else if (p1 < p2) {
        yielding = &vs[i];
      } else {
        const auto front_distance = [](const NetVehicle& from, const NetVehicle& to) {
          return sim::net::Dot2(from.Direction(), {to.position.x - from.position.x, to.position.y - from.position.y});
        };
        yielding = front_distance(vs[i], vs[j]) > front_distance(vs[j], vs[i]) ? &vs[i] : &vs[j];
      }
      if (yielding->kind == ObjectKind::kIdm) {  // the ego never yields
        yielding->target_speed = 0;
        yielding->is_yielding = true;
        yielding->yield_timer = 0;
      }
    }
  }
}

void FamilyEnv::Frame(double dt) {
  if (config_.id == FamilyId::kIntersection) {  // RegulatedRoad.step: rules after act, before the move
    ++road_frames_;
    if (road_frames_ % static_cast<long>(1 / dt / 2) == 0) EnforceRoadRules();
  }
  world_->Step(dt);
}

// ---- observation, reward, flags --------------------------------------------------------------------------------

std::vector<float> FamilyEnv::Observe() {
  const KinematicsConfig& oc = config_.observation;
  const NetVehicle& ego = Ego();
  const auto& net = world_->network();
  if (!obs_range_) {
    obs_range_ = oc.features_range;
    if (!obs_range_) {
      const double lanes = net.LaneCount(ego.lane_index.from, ego.lane_index.to);
      obs_range_ = {{{-5.0 * 40.0, 5.0 * 40.0}, {-4 * lanes, 4 * lanes}, {-2 * 40.0, 2 * 40.0}, {-2 * 40.0, 2 * 40.0}}};
    }
  }
  const auto row = [&](const NetVehicle& v, const NetVehicle* origin) {
    std::array<double, 7> d{};
    const Vec2 dir = v.Direction();
    d[0] = 1;
    d[1] = v.position.x;
    d[2] = v.position.y;
    d[3] = v.IsVehicle() ? v.speed * dir.x : 0.0;
    d[4] = v.IsVehicle() ? v.speed * dir.y : 0.0;
    d[5] = dir.x;
    d[6] = dir.y;
    if (origin != nullptr) {
      const Vec2 ov = origin->Velocity();
      d[1] -= origin->position.x;
      d[2] -= origin->position.y;
      d[3] -= ov.x;
      d[4] -= ov.y;
    }
    return d;
  };
  std::vector<std::array<double, 7>> rows = {row(ego, nullptr)};
  for (const NetVehicle* v : world_->CloseObjectsTo(ego, kPerceptionDistance, oc.vehicles_count - 1, oc.see_behind,
                                                     !oc.include_obstacles)) {
    rows.push_back(row(*v, oc.absolute ? nullptr : &ego));
  }
  const std::size_t nf = oc.features.size();
  std::vector<float> obs(static_cast<std::size_t>(oc.vehicles_count) * nf, 0.0F);
  for (std::size_t r = 0; r < rows.size() && r < static_cast<std::size_t>(oc.vehicles_count); ++r) {
    for (std::size_t f = 0; f < nf; ++f) {
      const int k = static_cast<int>(oc.features[f]);
      double x = rows[r][static_cast<std::size_t>(k)];
      if (oc.normalize && k >= 1 && k <= 4) {
        const auto [lo, hi] = (*obs_range_)[static_cast<std::size_t>(k - 1)];
        x = sim::Lmap(x, lo, hi, -1, 1);
        if (oc.clip) x = sim::Clip(x, -1, 1);
      }
      obs[r * nf + f] = static_cast<float>(x);
    }
  }
  return obs;
}

bool FamilyEnv::HasArrived(const NetVehicle& v) const {
  const auto& net = world_->network();
  const sim::net::Lane& lane = net.GetLane(v.lane_index);
  return Contains(net.NodeName(v.lane_index.from), "il") && Contains(net.NodeName(v.lane_index.to), "o") &&
         sim::net::LocalCoordinates(lane, v.position).s >= 25;
}

std::vector<std::pair<std::string, double>> FamilyEnv::Rewards(int action) const {
  const NetVehicle& ego = Ego();
  const double crashed = ego.crashed ? 1 : 0;
  const double lane_change = action == 0 || action == 2 ? 1 : 0;  // `action in [0, 2]` on the index
  switch (config_.id) {
    case FamilyId::kMerge: {
      const auto& net = world_->network();
      const LaneIndex merge_lane{net.FindNode("b"), net.FindNode("c"), 2};
      double merging = 0;
      for (const NetVehicle& v : world_->vehicles()) {
        if (v.lane_index == merge_lane) merging += (v.target_speed - v.speed) / v.target_speed;
      }
      return {{"collision_reward", crashed},
              {"right_lane_reward", ego.lane_index.id / 1.0},
              {"high_speed_reward", sim::Lmap(ego.speed, config_.reward_speed_range.first,
                                              config_.reward_speed_range.second, 0, 1)},
              {"lane_change_reward", lane_change},
              {"merging_speed_reward", merging}};
    }
    case FamilyId::kRoundabout:
      return {{"collision_reward", crashed},
              {"high_speed_reward", ego.speed_index / (3.0 - 1)},  // MDPVehicle.DEFAULT_TARGET_SPEEDS.size - 1
              {"lane_change_reward", lane_change},
              {"on_road_reward", world_->OnRoad(ego) ? 1.0 : 0.0}};
    case FamilyId::kIntersection: {
      const double scaled =
          sim::Lmap(ego.speed, config_.reward_speed_range.first, config_.reward_speed_range.second, 0, 1);
      return {{"collision_reward", crashed},
              {"high_speed_reward", sim::Clip(scaled, 0, 1)},
              {"arrived_reward", HasArrived(ego) ? 1.0 : 0.0},
              {"on_road_reward", world_->OnRoad(ego) ? 1.0 : 0.0}};
    }
  }
  return {};
}

double FamilyEnv::Reward(const std::vector<std::pair<std::string, double>>& terms) const {
  const auto weight = [&](const std::string& name) -> double {  // config.get(name, 0)
    if (name == "collision_reward") return config_.collision_reward;
    if (name == "right_lane_reward") return config_.right_lane_reward;
    if (name == "high_speed_reward") return config_.high_speed_reward;
    if (name == "lane_change_reward") return config_.lane_change_reward;
    if (name == "merging_speed_reward") return config_.merging_speed_reward;
    if (name == "arrived_reward") return config_.arrived_reward;
    return 0;
  };
  double sum = 0;  // Python 3.11's sum(): plain, left to right, in the dict's order
  for (const auto& [name, value] : terms) sum += weight(name) * value;
  const auto term = [&](const char* name) {
    for (const auto& [n, v] : terms) {
      if (n == name) return v;
    }
    return 0.0;
  };
  switch (config_.id) {
    case FamilyId::kMerge:
      return sim::Lmap(sum, config_.collision_reward + config_.merging_speed_reward,
                       config_.high_speed_reward + config_.right_lane_reward, 0, 1);
    case FamilyId::kRoundabout:
      if (config_.normalize_reward) sum = sim::Lmap(sum, config_.collision_reward, config_.high_speed_reward, 0, 1);
      return sum * term("on_road_reward");
    case FamilyId::kIntersection: {
      double r = term("arrived_reward") != 0 ? config_.arrived_reward : sum;
      r *= term("on_road_reward");
      if (config_.normalize_reward) r = sim::Lmap(r, config_.collision_reward, config_.arrived_reward, 0, 1);
      return r / 1;  // the mean over the one controlled vehicle
    }
  }
  return sum;
}

bool FamilyEnv::Terminated() const {
  const NetVehicle& ego = Ego();
  switch (config_.id) {
    case FamilyId::kMerge: return ego.crashed || ego.position.x > 370;
    case FamilyId::kRoundabout: return ego.crashed;
    case FamilyId::kIntersection:
      return ego.crashed || HasArrived(ego) || (config_.offroad_terminal && !world_->OnRoad(ego));
  }
  return false;
}

FamilyStep FamilyEnv::Result(int action) {
  FamilyStep r;
  r.obs = Observe();
  r.reward_terms = Rewards(action);
  r.reward = Reward(r.reward_terms);
  r.terminated = Terminated();
  r.truncated = config_.duration.has_value() && time_ >= *config_.duration;
  r.speed = Ego().speed;
  r.crashed = Ego().crashed;
  return r;
}

FamilyStep FamilyEnv::Step(int action) {
  if (action < 0 || action >= NumActions()) throw std::invalid_argument("action out of range");
  time_ += 1.0 / config_.policy_frequency;
  const int frames = config_.simulation_frequency / config_.policy_frequency;
  const double dt = 1.0 / config_.simulation_frequency;
  for (int f = 0; f < frames; ++f) {
    if (env_frames_ % frames == 0) world_->ActMeta(Ego(), actions_[static_cast<std::size_t>(action)]);
    world_->Act();
    Frame(dt);
    ++env_frames_;
    if (frame_observer_) frame_observer_(env_frames_);
  }
  FamilyStep r = Result(action);
  if (config_.id == FamilyId::kIntersection) {
    ClearIntersectionVehicles();
    SpawnIntersectionVehicle(0, 1.0, 1.0, config_.spawn_probability, false);
  }
  return r;
}

}  // namespace sratrl::env::family
