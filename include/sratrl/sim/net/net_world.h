// The network simulator (shared/docs/family-spec.md §1.4–§1.6): highway-env's vehicles on a RoadNetwork, for the
// envs whose lanes curve, end and branch (merge-v0, roundabout-v0, intersection-v0). The laws are highway-env's
// (Vehicle / ControlledVehicle / MDPVehicle / IDMVehicle, Road, RegulatedRoad), evaluated in its order, and built from
// the highway-v0 simulator's pure pieces (bicycle step, speed and steering control, IDM terms, SAT polygons). The
// vehicle set changes during an episode; vehicles are compared by their stable uid. Generic and scalar on purpose:
// at <= 20 vehicles and <= 32 lanes a frame is a few microseconds; highway-v0 keeps its own fast World.
#pragma once

#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "sratrl/sim/controller.h"
#include "sratrl/sim/net/road_network.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim::net {

enum class ObjectKind : std::uint8_t { kMdp, kIdm, kObstacle };

/// One road object: the ego (MDPVehicle), an IDM car (IDMVehicle) or an obstacle (Obstacle, 2 x 2 m, never moves).
struct NetVehicle {
  int uid = 0;
  ObjectKind kind = ObjectKind::kIdm;
  Vec2 position;
  double heading = 0;  // (set it through SetHeading, which keeps Direction in step)
  double speed = 0;
  double length = 5, width = 2, diagonal = 0;
  LaneIndex lane_index, target_lane_index;
  double target_speed = 0;
  bool has_route = false;  // highway-env's route None vs a list
  Route route;
  double steering = 0, acceleration = 0;  // the action of the last act
  bool crashed = false;
  bool has_impact = false;
  Vec2 impact;
  // IDMVehicle (its class attributes as this car's own: intersection-v0 changes three of them for its cars).
  IdmParams idm;
  MobilParams mobil;
  double timer = 0;
  bool enable_lane_change = true;
  // MDPVehicle
  std::vector<double> target_speeds;
  int speed_index = 0;
  // RegulatedRoad
  bool is_yielding = false;
  int yield_timer = 0;

  [[nodiscard]] bool IsVehicle() const { return kind != ObjectKind::kObstacle; }
  /// (cos h, sin h), as highway-env's `direction` property computes it, cached per heading (SetHeading).
  [[nodiscard]] Vec2 Direction() const { return direction_; }
  [[nodiscard]] Vec2 Velocity() const { return {speed * direction_.x, speed * direction_.y}; }
  void SetHeading(double h);

 private:
  Vec2 direction_{1, 0};
};

struct NetWorldParams {
  BodyParams body;
  ControllerParams control;
};

/// highway-env's meta-actions by name (DiscreteMetaAction's labels).
enum class Meta : std::uint8_t { kLaneLeft, kIdle, kLaneRight, kFaster, kSlower };

class NetWorld {
 public:
  NetWorld(RoadNetwork network, NetWorldParams params) : network_(std::move(network)), params_(params) {}

  [[nodiscard]] const RoadNetwork& network() const { return network_; }
  [[nodiscard]] const NetWorldParams& params() const { return params_; }

  /// A vehicle as highway-env constructs one at `position`: its lane is the closest (with heading), the target lane
  /// that lane, target speed = `target_speed` or, when that is 0 or absent (Python's `or`), the speed; an IDM car's
  /// timer is ((x + y) pi) % 1. Not added to the road.
  [[nodiscard]] NetVehicle Make(ObjectKind kind, Vec2 position, double heading, double speed,
                                double target_speed = 0) const;
  /// RoadObject.make_on_lane: at lane.position(s, 0) with the lane's heading at s.
  [[nodiscard]] NetVehicle MakeOnLane(ObjectKind kind, const LaneIndex& lane, double s, double speed) const;
  /// An MDPVehicle with its target speeds: speed_index of its target speed, target speed snapped to it.
  [[nodiscard]] NetVehicle MakeEgo(Vec2 position, double heading, double speed, std::vector<double> target_speeds) const;
  /// ControlledVehicle.plan_route_to: [current lane] + the BFS path's edges with None ids.
  void PlanRouteTo(NetVehicle& v, std::string_view destination) const;

  /// Adds to road.vehicles (the uid is the caller's).
  NetVehicle& Add(NetVehicle v);
  void AddObject(NetVehicle o);
  [[nodiscard]] std::vector<NetVehicle>& vehicles() { return vehicles_; }
  [[nodiscard]] const std::vector<NetVehicle>& vehicles() const { return vehicles_; }
  [[nodiscard]] const std::vector<NetVehicle>& objects() const { return objects_; }

  /// The ego's meta-action (action_type.act): MDPVehicle.act(label).
  void ActMeta(NetVehicle& ego, Meta action);
  /// Road.act: every vehicle acts in order.
  void Act();
  /// Road.step: every vehicle moves, then collisions for the pairs (i, j > i) and (i, each object).
  void Step(double dt);

  /// Road.neighbour_vehicles(v, lane): the nearest object ahead (s_v >= s; the last of equals) and behind on `lane`
  /// among vehicles then objects, each within on_lane(margin 1).
  [[nodiscard]] std::pair<const NetVehicle*, const NetVehicle*> NeighbourVehicles(const NetVehicle& v,
                                                                                const LaneIndex& lane) const;
  /// s of `other` minus s of `self` along self's current lane.
  [[nodiscard]] double LaneDistanceTo(const NetVehicle& self, const NetVehicle& other) const;
  /// Road.close_objects_to: vehicles (then objects) within Euclidean `distance`, not behind by more than two
  /// lengths (unless see_behind, vehicles only), sorted stably by |lane distance|, the first `count`.
  [[nodiscard]] std::vector<const NetVehicle*> CloseObjectsTo(const NetVehicle& v, double distance, int count,
                                                              bool see_behind, bool vehicles_only) const;
  /// RoadObject.on_road: on its current lane (margin 0).
  [[nodiscard]] bool OnRoad(const NetVehicle& v) const;

  /// IDMVehicle.acceleration with `params`'s IDM constants (the asking car's) for `ego` behind `front`.
  [[nodiscard]] double IdmAcceleration(const NetVehicle& params, const NetVehicle* ego, const NetVehicle* front) const;
  [[nodiscard]] double DesiredGap(const NetVehicle& params, const NetVehicle& ego, const NetVehicle& front) const;

 private:
  void ControlledAct(NetVehicle& v, Meta action);
  void IdmAct(NetVehicle& v);
  void FollowRoad(NetVehicle& v) const;
  [[nodiscard]] double Steering(const NetVehicle& v, const LaneIndex& target) const;
  void ChangeLanePolicy(NetVehicle& v);
  [[nodiscard]] bool Mobil(const NetVehicle& v, const LaneIndex& lane) const;
  void MoveVehicle(NetVehicle& v, double dt);
  void HandleCollision(NetVehicle& a, NetVehicle& b, double dt);

  RoadNetwork network_;
  NetWorldParams params_;
  std::vector<NetVehicle> vehicles_;
  std::vector<NetVehicle> objects_;
};

}  // namespace sratrl::sim::net
