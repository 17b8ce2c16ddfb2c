#include "sratrl/sim/net/net_world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sratrl/sim/bicycle.h"
#include "sratrl/sim/collision.h"
#include "sratrl/sim/idm.h"
#include "sratrl/sim/numeric.h"

namespace sratrl::sim::net {
namespace {

int Sign(int x) { return (x > 0) - (x < 0); }

}  // namespace

void NetVehicle::SetHeading(double h) {
  heading = h;
  direction_ = {std::cos(h), std::sin(h)};
}

NetVehicle NetWorld::Make(ObjectKind kind, Vec2 position, double heading, double speed, double target_speed) const {
  NetVehicle v;
  v.kind = kind;
  v.position = position;
  v.SetHeading(heading);
  v.speed = speed;
  if (kind == ObjectKind::kObstacle) v.length = v.width = 2;
  v.diagonal = std::sqrt(v.length * v.length + v.width * v.width);
  v.lane_index = network_.ClosestLaneIndex(position, heading);
  v.target_lane_index = v.lane_index;
  v.target_speed = target_speed != 0 ? target_speed : speed;  // `target_speed or self.speed`
  // IDMVehicle: timer = np.sum(position) * pi % LANE_CHANGE_DELAY.
  if (kind == ObjectKind::kIdm) v.timer = FloorMod((position.x + position.y) * std::numbers::pi, v.mobil.lane_change_delay);
  return v;
}

NetVehicle NetWorld::MakeOnLane(ObjectKind kind, const LaneIndex& lane, double s, double speed) const {
  const Lane& l = network_.GetLane(lane);
  return Make(kind, LanePosition(l, s, 0), HeadingAt(l, s), speed);
}

NetVehicle NetWorld::MakeEgo(Vec2 position, double heading, double speed, std::vector<double> target_speeds) const {
  NetVehicle v = Make(ObjectKind::kMdp, position, heading, speed);
  v.target_speeds = std::move(target_speeds);
  v.speed_index = SpeedToIndex(v.target_speeds, v.target_speed);
  v.target_speed = v.target_speeds[static_cast<std::size_t>(v.speed_index)];
  return v;
}

void NetWorld::PlanRouteTo(NetVehicle& v, std::string_view destination) const {
  const int goal = network_.FindNode(destination);
  const std::vector<int> path = goal < 0 ? std::vector<int>{} : network_.ShortestPath(v.lane_index.to, goal);
  v.has_route = true;
  v.route = {v.lane_index};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) v.route.push_back({path[i], path[i + 1], LaneIndex::kNoId});
}

NetVehicle& NetWorld::Add(NetVehicle v) {
  vehicles_.push_back(std::move(v));
  return vehicles_.back();
}

void NetWorld::AddObject(NetVehicle o) { objects_.push_back(std::move(o)); }

// ---- acting ----------------------------------------------------------------------------------------------------

void NetWorld::FollowRoad(NetVehicle& v) const {
  const Lane& target = network_.GetLane(v.target_lane_index);
  if (AfterEnd(target, LocalCoordinates(target, v.position).s)) {
    v.target_lane_index = network_.NextLane(v.target_lane_index, v.has_route ? &v.route : nullptr, v.position);
  }
}

double NetWorld::Steering(const NetVehicle& v, const LaneIndex& target) const {
  const Lane& lane = network_.GetLane(target);
  const LaneCoords c = LocalCoordinates(lane, v.position);
  const double tau_pursuit = 0.5 * params_.control.tau_heading;
  const double future_heading = HeadingAt(lane, c.s + v.speed * tau_pursuit);
  return SteeringControl(params_.control, v.length / 2, c.r, v.heading, v.speed, future_heading);
}

void NetWorld::ControlledAct(NetVehicle& v, Meta action) {
  FollowRoad(v);
  if (action == Meta::kLaneRight || action == Meta::kLaneLeft) {
    const int n = network_.LaneCount(v.target_lane_index.from, v.target_lane_index.to);
    LaneIndex candidate = v.target_lane_index;
    candidate.id = std::clamp(candidate.id + (action == Meta::kLaneRight ? 1 : -1), 0, n - 1);
    if (IsReachableFrom(network_.GetLane(candidate), v.position)) v.target_lane_index = candidate;
  }
  const double max_steering = params_.control.max_steering;
  v.steering = Clip(Steering(v, v.target_lane_index), -max_steering, max_steering);
  v.acceleration = SpeedControl(params_.control, v.target_speed, v.speed);
}

void NetWorld::ActMeta(NetVehicle& ego, Meta action) {
  if (action == Meta::kFaster || action == Meta::kSlower) {
    // MDPVehicle: relative to the index of the *current* speed.
    const int last = static_cast<int>(ego.target_speeds.size()) - 1;
    const int index = SpeedToIndex(ego.target_speeds, ego.speed) + (action == Meta::kFaster ? 1 : -1);
    ego.speed_index = std::clamp(index, 0, last);
    ego.target_speed = ego.target_speeds[static_cast<std::size_t>(ego.speed_index)];
    ControlledAct(ego, Meta::kIdle);
    return;
  }
  ControlledAct(ego, action);
}

void NetWorld::Act() {
  for (NetVehicle& v : vehicles_) {
    if (v.kind == ObjectKind::kMdp) {
      ControlledAct(v, Meta::kIdle);
    } else if (v.kind == ObjectKind::kIdm) {
      IdmAct(v);
    }
  }
}

double NetWorld::DesiredGap(const NetVehicle& params, const NetVehicle& ego, const NetVehicle& front) const {
  const Vec2 ve = ego.Velocity(), vf = front.Velocity();
  const double dv = Dot2({ve.x - vf.x, ve.y - vf.y}, ego.Direction());
  return IdmDesiredGap(params.idm, ego.speed, dv);
}

double NetWorld::IdmAcceleration(const NetVehicle& params, const NetVehicle* ego, const NetVehicle* front) const {
  if (ego == nullptr || !ego->IsVehicle()) return 0;
  const double v0 = IdmClippedTargetSpeed(ego->target_speed, network_.GetLane(ego->lane_index).speed_limit);
  double acc = IdmFreeRoad(params.idm, params.idm.delta, ego->speed, v0);
  if (front != nullptr) {
    const double d = LaneDistanceTo(*ego, *front);
    acc -= IdmInteraction(params.idm, DesiredGap(params, *ego, *front), d);
  }
  return acc;
}

bool NetWorld::Mobil(const NetVehicle& v, const LaneIndex& lane) const {
  const auto [new_preceding, new_following] = NeighbourVehicles(v, lane);
  const double new_following_a = IdmAcceleration(v, new_following, new_preceding);
  const double new_following_pred_a = IdmAcceleration(v, new_following, &v);
  if (new_following_pred_a < -v.mobil.max_braking_imposed) return false;
  const auto [old_preceding, old_following] = NeighbourVehicles(v, v.lane_index);
  const double self_pred_a = IdmAcceleration(v, &v, new_preceding);
  if (v.has_route && !v.route.empty() && v.route.front().id != LaneIndex::kNoId) {
    // A route planned from this lane: never change away from its lane, and not into a hard brake.
    if (Sign(lane.id - v.target_lane_index.id) != Sign(v.route.front().id - v.target_lane_index.id)) return false;
    if (self_pred_a < -v.mobil.max_braking_imposed) return false;
    return true;
  }
  const double self_a = IdmAcceleration(v, &v, old_preceding);
  const double old_following_a = IdmAcceleration(v, old_following, &v);
  const double old_following_pred_a = IdmAcceleration(v, old_following, old_preceding);
  const double jerk = self_pred_a - self_a +
                      v.mobil.politeness * (new_following_pred_a - new_following_a + old_following_pred_a -
                                            old_following_a);
  return !(jerk < v.mobil.min_acc_gain);
}

void NetWorld::ChangeLanePolicy(NetVehicle& v) {
  if (!(v.lane_index == v.target_lane_index)) {
    // Abort a lane change when another car is heading for the same lane too close ahead.
    if (v.lane_index.SameRoad(v.target_lane_index)) {
      for (const NetVehicle& o : vehicles_) {
        if (&o == &v || o.lane_index == v.target_lane_index || o.kind == ObjectKind::kObstacle) continue;
        if (!(o.target_lane_index == v.target_lane_index)) continue;
        const double d = LaneDistanceTo(v, o);
        const double d_star = DesiredGap(v, v, o);
        if (0 < d && d < d_star) {
          v.target_lane_index = v.lane_index;
          break;
        }
      }
    }
    return;
  }
  if (!(v.mobil.lane_change_delay < v.timer)) return;  // utils.do_every
  v.timer = 0;
  for (const LaneIndex& side : network_.SideLanes(v.lane_index)) {
    if (!IsReachableFrom(network_.GetLane(side), v.position)) continue;
    if (std::abs(v.speed) < 1) continue;
    if (Mobil(v, side)) v.target_lane_index = side;
  }
}

void NetWorld::IdmAct(NetVehicle& v) {
  if (v.crashed) return;  // (its last action stays; the step brakes a crashed car)
  FollowRoad(v);
  if (v.enable_lane_change) ChangeLanePolicy(v);
  const double max_steering = params_.control.max_steering;
  v.steering = Clip(Steering(v, v.target_lane_index), -max_steering, max_steering);
  double acc = IdmAcceleration(v, &v, NeighbourVehicles(v, v.lane_index).first);
  if (!(v.lane_index == v.target_lane_index)) {
    acc = std::min(acc, IdmAcceleration(v, &v, NeighbourVehicles(v, v.target_lane_index).first));
  }
  v.acceleration = Clip(acc, -v.idm.acc_max, v.idm.acc_max);
}

// ---- moving ----------------------------------------------------------------------------------------------------

void NetWorld::MoveVehicle(NetVehicle& v, double dt) {
  if (v.kind == ObjectKind::kIdm) v.timer += dt;
  if (v.crashed) {  // clip_actions
    v.steering = 0;
    v.acceleration = -1.0 * v.speed;
  }
  const double acc = LimitAcceleration(params_.body, v.speed, v.acceleration);
  v.acceleration = acc;
  const KinematicState next = BicycleStep(params_.body, {v.position.x, v.position.y, v.heading, v.speed}, v.steering,
                                          acc, dt);
  v.position = {next.x, next.y};
  if (v.has_impact) {
    v.position = {v.position.x + v.impact.x, v.position.y + v.impact.y};
    v.crashed = true;
    v.has_impact = false;
  }
  v.SetHeading(next.heading);
  v.speed = next.speed;
  v.lane_index = network_.ClosestLaneIndex(v.position, v.heading, v.lane_index);  // on_state_update
}

void NetWorld::HandleCollision(NetVehicle& a, NetVehicle& b, double dt) {
  const Vec2 delta{b.position.x - a.position.x, b.position.y - a.position.y};
  if (Norm2(delta) > (a.diagonal + b.diagonal) / 2 + a.speed * dt) return;
  const Vec2 da = a.Direction(), db = b.Direction();
  const Polygon pa = VehiclePolygon(a.position.x, a.position.y, da.x, da.y, a.length, a.width);
  const Polygon pb = VehiclePolygon(b.position.x, b.position.y, db.x, db.y, b.length, b.width);
  const Vec2 va = a.Velocity(), vb = b.Velocity();
  const CollisionResult r = ArePolygonsIntersecting(pa, pb, {va.x * dt, va.y * dt}, {vb.x * dt, vb.y * dt});
  if (r.will_intersect) {
    if (b.kind == ObjectKind::kObstacle) {
      a.has_impact = true;
      a.impact = r.translation;
    } else if (a.kind == ObjectKind::kObstacle) {
      b.has_impact = true;
      b.impact = r.translation;
    } else {
      a.has_impact = b.has_impact = true;
      a.impact = {r.translation.x / 2, r.translation.y / 2};
      b.impact = {-r.translation.x / 2, -r.translation.y / 2};
    }
  }
  if (r.intersecting) a.crashed = b.crashed = true;
}

void NetWorld::Step(double dt) {
  for (NetVehicle& v : vehicles_) MoveVehicle(v, dt);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    for (std::size_t j = i + 1; j < vehicles_.size(); ++j) HandleCollision(vehicles_[i], vehicles_[j], dt);
    for (NetVehicle& o : objects_) HandleCollision(vehicles_[i], o, dt);
  }
}

// ---- perception ------------------------------------------------------------------------------------------------

double NetWorld::LaneDistanceTo(const NetVehicle& self, const NetVehicle& other) const {
  const Lane& lane = network_.GetLane(self.lane_index);
  return LocalCoordinates(lane, other.position).s - LocalCoordinates(lane, self.position).s;
}

std::pair<const NetVehicle*, const NetVehicle*> NetWorld::NeighbourVehicles(const NetVehicle& v,
                                                                            const LaneIndex& lane_index) const {
  const Lane& lane = network_.GetLane(lane_index);
  const double s = LocalCoordinates(lane, v.position).s;
  const NetVehicle* front = nullptr;
  const NetVehicle* rear = nullptr;
  double s_front = 0, s_rear = 0;
  const auto consider = [&](const NetVehicle& o) {
    if (&o == &v || !MaybeOnLane(lane, o.position, 1)) return;
    const LaneCoords c = LocalCoordinates(lane, o.position);
    if (!OnLane(lane, c, 1)) return;
    if (s <= c.s && (front == nullptr || c.s <= s_front)) {
      s_front = c.s;
      front = &o;
    }
    if (c.s < s && (rear == nullptr || c.s > s_rear)) {
      s_rear = c.s;
      rear = &o;
    }
  };
  for (const NetVehicle& o : vehicles_) consider(o);
  for (const NetVehicle& o : objects_) consider(o);
  return {front, rear};
}

std::vector<const NetVehicle*> NetWorld::CloseObjectsTo(const NetVehicle& v, double distance, int count,
                                                        bool see_behind, bool vehicles_only) const {
  const double behind = -2 * v.length;
  std::vector<std::pair<double, const NetVehicle*>> found;
  const auto near = [&](const NetVehicle& o) {
    return Norm2({o.position.x - v.position.x, o.position.y - v.position.y}) < distance;
  };
  for (const NetVehicle& o : vehicles_) {
    if (&o == &v || !near(o)) continue;
    const double d = LaneDistanceTo(v, o);
    if (see_behind || behind < d) found.emplace_back(std::abs(d), &o);
  }
  if (!vehicles_only) {
    for (const NetVehicle& o : objects_) {
      if (!near(o)) continue;
      const double d = LaneDistanceTo(v, o);
      if (behind < d) found.emplace_back(std::abs(d), &o);
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<const NetVehicle*> out;
  for (const auto& [d, o] : found) {
    if (count > 0 && static_cast<int>(out.size()) == count) break;
    out.push_back(o);
  }
  return out;
}

bool NetWorld::OnRoad(const NetVehicle& v) const {
  const Lane& lane = network_.GetLane(v.lane_index);
  return OnLane(lane, LocalCoordinates(lane, v.position), 0);
}

}  // namespace sratrl::sim::net
