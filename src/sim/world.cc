#include "sratrl/sim/world.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "sratrl/sim/bicycle.h"
#include "sratrl/sim/collision.h"
#include "sratrl/sim/idm.h"
#include "sratrl/sim/math_kernels.h"
#include "sratrl/sim/mobil.h"
#include "sratrl/sim/road.h"

namespace sratrl::sim {

// The per-frame passes are also compiled for AVX2 and picked at load time (GCC ifunc); the arithmetic is the same
// IEEE operations without contraction, so both clones give identical results.
// Clang (the fuzzing and sanitizer builds) cannot clone member functions defined after their first use: one version.
// Nor under ThreadSanitizer: the ifunc resolver runs during relocation, before TSan's runtime exists, and crashes.
#if defined(__clang__) || defined(__SANITIZE_THREAD__)
#define SRATRL_HOT
#else
#define SRATRL_HOT [[gnu::target_clones("avx2", "default")]]
#endif

World::World(const SimParams& params)
    : params_(params),
      two_sqrt_ab_(IdmTwoSqrtAb(params.idm)),
      simd_(SimdAvailable()) {}

void World::Reset(std::span<const VehicleInit> vehicles, int ego_speed_index) {
  for (const VehicleInit& v : vehicles) {  // the per-lane tables are indexed by these: a reader must have checked them
    if (v.lane < 0 || v.lane >= params_.road.lanes || v.target_lane < 0 || v.target_lane >= params_.road.lanes) {
      throw std::invalid_argument("World::Reset: a vehicle's lane or target lane is not a lane of the road");
    }
  }
  Traffic& t = traffic_;
  t.Resize(static_cast<int>(vehicles.size()));
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const VehicleInit& v = vehicles[i];
    t.x[i] = v.x;
    t.y[i] = v.y;
    t.heading[i] = v.heading;
    t.speed[i] = v.speed;
    t.lane[i] = v.lane;
    t.target_lane[i] = v.target_lane;
    t.target_speed[i] = v.target_speed;
    t.crashed[i] = v.crashed ? 1 : 0;
    t.timer[i] = v.timer;
    t.delta[i] = v.delta;
    t.check_collisions[i] = v.check_collisions ? 1 : 0;
    t.length[i] = v.length;
    t.width[i] = v.width;
  }
  t.ego_speed_index = ego_speed_index;
  Refresh();
}

void World::Refresh() {
  Traffic& t = traffic_;
  const int n = t.size();
  all_idx_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all_idx_[i] = i;
  diagonal_.resize(static_cast<std::size_t>(n));
  max_diagonal_ = 0;
  for (int i = 0; i < n; ++i) {
    if (t.length[i] == 0) t.length[i] = params_.body.length;
    if (t.width[i] == 0) t.width[i] = params_.body.width;
    diagonal_[i] = std::sqrt(t.length[i] * t.length[i] + t.width[i] * t.width[i]);
    max_diagonal_ = std::max(max_diagonal_, diagonal_[i]);
  }
  BatchSinCos(params_.exact_math, n, all_idx_.data(), t.heading.data(), t.cos_h.data(), t.sin_h.data());
  order_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order_[i] = i;
  member_mask_.clear();  // forces a full rebuild of the lane lists
  lane_pos_valid_ = false;
  pending_impacts_ = true;  // the state may carry impacts set from outside
  SortAndIndex(false);
}

void World::ApplyEgoAction(MetaAction action) {
  Traffic& t = traffic_;
  const int last_lane = params_.road.lanes - 1;
  switch (action) {
    case MetaAction::kFaster:
    case MetaAction::kSlower: {
      const int step = action == MetaAction::kFaster ? 1 : -1;
      const int last = static_cast<int>(params_.ego.target_speeds.size()) - 1;
      t.ego_speed_index = std::clamp(SpeedToIndex(params_.ego, t.speed[0]) + step, 0, last);
      t.target_speed[0] = params_.ego.target_speeds[t.ego_speed_index];
      break;
    }
    case MetaAction::kLaneLeft:
    case MetaAction::kLaneRight: {
      const int step = action == MetaAction::kLaneRight ? 1 : -1;
      const int cand = std::clamp(t.target_lane[0] + step, 0, last_lane);
      if (IsReachableFrom(params_.road, cand, t.x[0], t.y[0])) t.target_lane[0] = cand;
      break;
    }
    case MetaAction::kIdle:
      break;
  }
}

void World::Frame(std::span<const ScriptedPose> scripted) {
  ComputeCommands();
  Integrate(scripted);
  SortAndIndex(true);
  HandleCollisions();
}

// ---- neighbours and IDM ------------------------------------------------------------------------------------------

Neighbours World::FindNeighbours(int vehicle, int lane) const {
  if (lane == traffic_.lane[vehicle] && own_front_[vehicle] != -2) return {own_front_[vehicle], own_rear_[vehicle]};
  return SearchLane(vehicle, lane);
}

Neighbours World::SearchLane(int vehicle, int lane) const {
  const std::size_t n = order_.size();
  const int* idx = lane_idx_.data() + static_cast<std::size_t>(lane) * n;
  const int count = lane_count_[static_cast<std::size_t>(lane)];
  if (lane_pos_valid_) {
    // No x ties: the members before the car's place in the list are behind it, the others (but itself) ahead.
    const auto lanes = static_cast<std::size_t>(params_.road.lanes);
    const int p = lane_pos_[static_cast<std::size_t>(vehicle) * lanes + static_cast<std::size_t>(lane)];
    const int ahead = p + static_cast<int>((member_mask_[vehicle] >> lane) & 1U);
    return {ahead < count ? idx[ahead] : -1, p > 0 ? idx[p - 1] : -1};
  }
  const double* x = traffic_.x.data();
  const double s = x[vehicle];
  // First member with x >= s.
  const int first = static_cast<int>(std::partition_point(idx, idx + count, [&](int v) { return x[v] < s; }) - idx);
  Neighbours nb;
  // Front: the smallest x >= s; among equal x the last in road order wins.
  double front_x = 0;
  for (int k = first; k < count; ++k) {
    if (idx[k] == vehicle) continue;
    if (nb.front >= 0 && x[idx[k]] != front_x) break;
    nb.front = idx[k];
    front_x = x[idx[k]];
  }
  // Rear: the largest x < s; among equal x the first in road order wins.
  double rear_x = 0;
  for (int k = first - 1; k >= 0; --k) {
    if (nb.rear >= 0 && x[idx[k]] != rear_x) break;
    nb.rear = idx[k];
    rear_x = x[idx[k]];
  }
  return nb;
}

double World::DesiredGap(int follower, int leader) const {
  const Traffic& t = traffic_;
  const double c = t.cos_h[follower], s = t.sin_h[follower], v = t.speed[follower];
  const double dvx = v * c - t.speed[leader] * t.cos_h[leader];
  const double dvy = v * s - t.speed[leader] * t.sin_h[leader];
  return IdmDesiredGap(params_.idm, two_sqrt_ab_, v, dvx * c + dvy * s);
}

double World::IdmAccelerationOf(int params_of, int follower, int leader) const {
  if (follower < 0) return 0.0;
  const Traffic& t = traffic_;
  const IdmParams& p = params_.idm;
  const double v0 = IdmClippedTargetSpeed(t.target_speed[follower], params_.road.speed_limit);
  double acc = 0;
  if (params_of == follower && act_phase_) {
    acc = free_road_[follower];
  } else if (!params_.exact_math && act_phase_ && simd_) {
    acc = p.comfort_acc_max * (1 - std::exp(t.delta[params_of] * log_ratio_[follower]));
  } else {
    acc = IdmFreeRoad(p, t.delta[params_of], t.speed[follower], v0);
  }
  if (leader >= 0)
    acc -= IdmInteraction(p, DesiredGap(follower, leader), t.x[leader] - t.x[follower], params_.exact_math);
  return acc;
}

bool World::Mobil(int i, int candidate) const {
  const Traffic& t = traffic_;
  const Neighbours nb_new = FindNeighbours(i, candidate);
  MobilInputs in;
  in.self_pred = IdmAccelerationOf(i, i, nb_new.front);
  if (params_.mobil.politeness == 0 && act_phase_) {
    in.self_now = own_acc_[i];  // this frame's own-lane acceleration, computed for every car
    // Both tests must pass and have no side effects, so the cheap incentive test (cached free-road terms) goes
    // first; the other drivers' terms are multiplied by 0 and cannot change the decision (all finite).
    if (in.self_pred - in.self_now < params_.mobil.min_acc_gain) return false;
    in.new_follower_pred = IdmAccelerationOf(i, nb_new.rear, i);
    return MobilAccepts(params_.mobil, in);
  }
  const Neighbours nb_old = FindNeighbours(i, t.lane[i]);
  in.self_now = IdmAccelerationOf(i, i, nb_old.front);
  in.new_follower_pred = IdmAccelerationOf(i, nb_new.rear, i);
  in.new_follower = IdmAccelerationOf(i, nb_new.rear, nb_new.front);
  in.old_follower = IdmAccelerationOf(i, nb_old.rear, i);
  in.old_follower_pred = IdmAccelerationOf(i, nb_old.rear, nb_old.front);
  return MobilAccepts(params_.mobil, in);
}

void World::ChangeLanePolicy(int i) {
  Traffic& t = traffic_;
  const int target = t.target_lane[i];
  if (t.lane[i] != target) {
    // Abort the change if another vehicle heading for the same lane is just ahead. Only cars that are changing
    // lane (listed in changing_) can qualify, and which one triggers the abort does not matter.
    for (const int v : changing_) {
      if (v == i || t.lane[v] == target || t.target_lane[v] != target) continue;
      const double d = t.x[v] - t.x[i];
      if (0 < d && d < DesiredGap(i, v)) {
        t.target_lane[i] = t.lane[i];
        break;
      }
    }
    return;
  }
  if (!(params_.mobil.lane_change_delay < t.timer[i])) return;
  t.timer[i] = 0;
  const int lane = t.lane[i];
  for (const int cand : {lane - 1, lane + 1}) {
    if (cand < 0 || cand >= params_.road.lanes) continue;
    if (!IsReachableFrom(params_.road, cand, t.x[i], t.y[i])) continue;
    if (std::abs(t.speed[i]) < 1) continue;
    if (Mobil(i, cand)) t.target_lane[i] = cand;
  }
  if (t.target_lane[i] != lane) changing_.push_back(i);
}

void World::OwnLaneAcceleration() {
  const Traffic& t = traffic_;
  const int n = t.size();
  own_acc_.resize(static_cast<std::size_t>(n));
  const OwnLaneInputs in{own_front_.data(), t.x.data(),      t.speed.data(),
                         t.cos_h.data(),    t.sin_h.data(), free_road_.data()};
  if (!BatchOwnLaneIdm(params_.exact_math, params_.idm, two_sqrt_ab_, n, in, own_acc_.data())) return;
  for (int i = 0; i < n; ++i) {  // leaders not known from the lane lists (an x tie): the general search
    if (own_front_[i] == -2) own_acc_[i] = IdmAccelerationOf(i, i, SearchLane(i, t.lane[i]).front);
  }
}

// ---- one frame ---------------------------------------------------------------------------------------------------

SRATRL_HOT void World::ComputeCommands() {
  Traffic& t = traffic_;
  const int n = t.size();
  const auto m = static_cast<std::size_t>(n);
  r_.resize(m);
  v0_.resize(m);
  free_road_.resize(m);
  log_ratio_.resize(m);
  changing_.resize(m);
  deciding_.resize(m);
  crashed_.resize(m);
  act_phase_ = true;
  // Own free-road terms first: they depend only on the pre-frame state and the (already updated) ego target.
  const double speed_limit = params_.road.speed_limit;
  for (int i = 0; i < n; ++i) v0_[i] = IdmClippedTargetSpeed(t.target_speed[i], speed_limit);
  BatchFreeRoad(params_.exact_math, params_.idm.comfort_acc_max, n, t.speed.data(), v0_.data(), t.delta.data(),
                free_road_.data(), log_ratio_.data());
  OwnLaneAcceleration();
  // The cars changing lane, and the IDM cars that run the lane-change policy (changing, or at a decision point),
  // listed without a branch per car (most cars are neither).
  const double delay = params_.mobil.lane_change_delay;
  int changing = 0, deciding = 0, crashed_count = 0;
  {
    const int* __restrict lane = t.lane.data();
    const int* __restrict target_lane = t.target_lane.data();
    const double* __restrict timer = t.timer.data();
    const std::uint8_t* __restrict crashed = t.crashed.data();
    int* __restrict changing_idx = changing_.data();
    int* __restrict deciding_idx = deciding_.data();
    int* __restrict crashed_idx = crashed_.data();
    for (int i = 0; i < n; ++i) {
      // Bitwise, not short-circuit: no branch.
      const int is_changing = lane[i] != target_lane[i];
      const int is_crashed = crashed[i] != 0;
      changing_idx[changing] = i;
      changing += is_changing;
      deciding_idx[deciding] = i;
      deciding += static_cast<int>(i > 0) & (is_crashed ^ 1) & (is_changing | static_cast<int>(delay < timer[i]));
      crashed_idx[crashed_count] = i;
      crashed_count += is_crashed;
    }
  }
  changing_.resize(static_cast<std::size_t>(changing));  // ChangeLanePolicy appends the cars it sends off
  for (int k = 0; k < deciding; ++k) ChangeLanePolicy(deciding_[k]);
  for (int i = 0; i < n; ++i) r_[i] = LaneLateral(params_.road, t.target_lane[i], t.y[i]);
  half_tan_.resize(m);
  BatchSteering(params_.exact_math, params_.control, params_.body.length / 2, n, r_.data(), t.heading.data(),
                t.speed.data(), t.steering.data(), half_tan_.data());
  const IdmParams& idm = params_.idm;
  const BodyParams& body = params_.body;
  const double dt = params_.dt;
  double* __restrict acc = t.acceleration.data();
  double* __restrict steering = t.steering.data();
  double* __restrict timer = t.timer.data();
  const double* __restrict speed = t.speed.data();
  const double* __restrict own_acc = own_acc_.data();
  // IDM cars: own-lane IDM, clipped; the ego: steering + unbounded speed tracking.
  for (int i = 1; i < n; ++i) {
    timer[i] += dt;  // IDMVehicle.step; the act phase has read every timer by now
    acc[i] = Clip(own_acc[i], -idm.acc_max, idm.acc_max);
  }
  acc[0] = SpeedControl(params_.control, t.target_speed[0], speed[0]);
  // A car changing lane also keeps behind the leader in its target lane (the clip commutes with the min).
  for (const int i : changing_) {
    if (i == 0 || t.lane[i] == t.target_lane[i]) continue;  // the ego, or a change aborted this frame
    const double target = IdmAccelerationOf(i, i, FindNeighbours(i, t.target_lane[i]).front);
    acc[i] = Clip(std::min(own_acc[i], target), -idm.acc_max, idm.acc_max);
  }
  // clip_actions: a crashed car steers straight and brakes with a = -v (whatever its last command), and the speed
  // guard limits every car's acceleration (as selects: at most one of the two bounds applies, and min/max with an
  // infinity is exact, so the loop vectorises).
  for (int k = 0; k < crashed_count; ++k) {
    const int i = crashed_[k];
    steering[i] = 0;
    half_tan_[i] = 0;
    acc[i] = -1.0 * speed[i];
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double max_speed = body.max_speed, min_speed = body.min_speed;
  for (int i = 0; i < n; ++i) {
    const double v = speed[i];
    const double hi = v > max_speed ? 1.0 * (max_speed - v) : kInf;
    const double lo = v < min_speed ? 1.0 * (min_speed - v) : -kInf;
    acc[i] = std::max(std::min(acc[i], hi), lo);
  }
  act_phase_ = false;  // the free-road cache is only valid for this frame's act phase
}

namespace {

// The Euler step of every car (the accelerations already through clip_actions), and which of its heading (bit 0)
// and y (bit 1) changed bits. A function of its own so that the restrict qualifiers hold and the loop vectorises.
SRATRL_HOT void MoveAll(int n, double dt, double* __restrict x, double* __restrict y, double* __restrict heading,
                        double* __restrict v, const double* __restrict vx, const double* __restrict vy,
                        const double* __restrict w, const double* __restrict acc, std::int64_t* __restrict flags) {
  for (int i = 0; i < n; ++i) {
    x[i] += vx[i] * dt;
    const double ny = y[i] + vy[i] * dt;
    const double h = heading[i] + w[i] * dt;
    const std::int64_t h_changed = std::bit_cast<std::uint64_t>(h) != std::bit_cast<std::uint64_t>(heading[i]);
    const std::int64_t y_changed = std::bit_cast<std::uint64_t>(ny) != std::bit_cast<std::uint64_t>(y[i]);
    flags[i] = h_changed | (y_changed << 1);
    y[i] = ny;
    heading[i] = h;
    v[i] += acc[i] * dt;
  }
}

}  // namespace

SRATRL_HOT void World::Integrate(std::span<const ScriptedPose> scripted) {
  Traffic& t = traffic_;
  const int n = t.size();
  const auto m = static_cast<std::size_t>(n);
  const double dt = params_.dt;
  const BodyParams body = params_.body;
  vx_.resize(m);
  vy_.resize(m);
  w_.resize(m);
  const BicycleInputs in{t.steering.data(), half_tan_.data(), t.heading.data(),
                         t.cos_h.data(),    t.sin_h.data(),   t.speed.data()};
  BatchBicycleRates(params_.exact_math, body.length / 2, n, in, vx_.data(), vy_.data(), w_.data());
  // A car can be listed twice (moved, then pushed by an impact or placed by the caller): room for that.
  changed_idx_.resize(2 * m);
  moved_idx_.resize(3 * m);
  move_flags_.resize(m);
  int changed = 0, moved = 0;
  MoveAll(n, dt, t.x.data(), t.y.data(), t.heading.data(), t.speed.data(), vx_.data(), vy_.data(), w_.data(),
          t.acceleration.data(), move_flags_.data());
  {
    const std::int64_t* __restrict flags = move_flags_.data();
    int* __restrict changed_idx = changed_idx_.data();
    int* __restrict moved_idx = moved_idx_.data();
    for (int i = 0; i < n; ++i) {  // the two lists, without a branch
      changed_idx[changed] = i;
      changed += static_cast<int>(flags[i] & 1);
      moved_idx[moved] = i;
      moved += static_cast<int>(flags[i] != 0);
    }
  }
  // A predicted collision of the previous frame: pushed apart (after the move, as Vehicle.step) and crashed.
  if (pending_impacts_) {
    for (int i = 0; i < n; ++i) {
      if (!t.has_impact[i]) continue;
      t.x[i] += t.impact_x[i];
      t.y[i] += t.impact_y[i];
      t.crashed[i] = 1;
      t.has_impact[i] = 0;
      moved_idx_[moved++] = i;  // may repeat a car: the lane updates below are idempotent
    }
    pending_impacts_ = false;
  }
  for (const ScriptedPose& p : scripted) {
    const auto i = static_cast<std::size_t>(p.vehicle);
    t.x[i] = p.x;
    t.y[i] = p.y;
    t.heading[i] = p.heading;
    t.speed[i] = p.speed;
    changed_idx_[static_cast<std::size_t>(changed++)] = p.vehicle;
    moved_idx_[static_cast<std::size_t>(moved++)] = p.vehicle;
  }
  BatchSinCos(params_.exact_math, changed, changed_idx_.data(), t.heading.data(), t.cos_h.data(), t.sin_h.data());
  moved_count_ = moved;  // on_state_update (the closest lane) follows in SortAndIndex, which knows the x range
}

SRATRL_HOT void World::SortAndIndex(bool after_move) {
  const Traffic& t = traffic_;
  const std::size_t n = order_.size();
  // Global x order: refresh the keys; sort only if they are no longer strictly increasing.
  sorted_x_.resize(n);
  bool sorted = true;
  for (std::size_t a = 0; a < n; ++a) {
    sorted_x_[a] = t.x[order_[a]];
    sorted &= a == 0 || sorted_x_[a - 1] < sorted_x_[a];
  }
  if (!sorted) {
    // Insertion sort by (x, index): the order changes by a few swaps per frame at most.
    for (std::size_t a = 1; a < n; ++a) {
      const int v = order_[a];
      const double xv = sorted_x_[a];
      std::size_t b = a;
      while (b > 0 && (sorted_x_[b - 1] > xv || (sorted_x_[b - 1] == xv && order_[b - 1] > v))) {
        order_[b] = order_[b - 1];
        sorted_x_[b] = sorted_x_[b - 1];
        --b;
      }
      order_[b] = v;
      sorted_x_[b] = xv;
    }
  }
  // on_state_update: the closest lane. While every car stays within [0, length] (before and after this move), a
  // car's closest lane and lane memberships depend on its y and heading only (road.h's fast path, the bands below),
  // so only the cars Integrate listed (y or heading changed, or pushed by an impact) are re-evaluated.
  const RoadParams& road = params_.road;
  const double width = road.lane_width;
  // After Refresh (after_move false) the lanes are the given ones, and the next move re-evaluates every car.
  const bool in_range = n > 0 && 0 <= sorted_x_[0] && sorted_x_[n - 1] <= road.length;
  const bool moved_only = after_move && in_range && lanes_in_range_;
  lanes_in_range_ = after_move && in_range;
  if (moved_idx_.size() < n) moved_idx_.resize(n);  // Integrate may have listed more (repeats): keep them
  if (!moved_only) {
    moved_count_ = static_cast<int>(n);
    for (std::size_t v = 0; v < n; ++v) moved_idx_[v] = static_cast<int>(v);
  }
  const bool rebuild = member_mask_.size() != n || lane_idx_.size() != static_cast<std::size_t>(road.lanes) * n;
  if (rebuild) {
    member_mask_.assign(n, 0);
    own_lane_.assign(n, -1);
  }
  if (after_move) {
    // Most listed cars drift by a few ulp near their lane centre after a lane change: within 0.99 m of it (below
    // the 1 m where the next lane's band starts and the 0.45 lane widths of ClosestLane's fast path) and in range,
    // such a car keeps its lane and its one-lane membership. The others are kept on the list and re-evaluated.
    int kept = 0;
    for (int k = 0; k < moved_count_; ++k) {
      const int i = moved_idx_[k];
      const int lane = t.lane[i];
      const bool settled = moved_only && std::abs(t.y[i] - width * lane) < 0.99 &&
                           member_mask_[i] == (1U << (lane & 31)) && own_lane_[i] == lane;
      if (settled) continue;
      moved_idx_[kept++] = i;
      traffic_.lane[i] = ClosestLane(road, t.x[i], t.y[i], t.heading[i]);
    }
    moved_count_ = kept;
  }
  // Lane membership (centre within lane_width/2 + 1 m; a car between two lanes is in both) as a bit mask per car.
  const double half_band = road.lane_width / 2 + 1.0;
  const double inv_width = 1.0 / road.lane_width;  // only picks the candidate lanes; membership is exact
  const int last_lane = road.lanes - 1;
  const double x_lo = -kLaneVehicleLength, x_hi = road.length + kLaneVehicleLength;
  const double* __restrict xs_all = t.x.data();
  const double* __restrict ys_all = t.y.data();
  const int* __restrict lane = t.lane.data();
  const int* __restrict moved = moved_idx_.data();
  std::uint32_t* __restrict masks = member_mask_.data();
  int* __restrict own_lane = own_lane_.data();
  bool changed = false;
  for (int k = 0; k < moved_count_; ++k) {
    const int v = moved[k];
    const double x = xs_all[v], y = ys_all[v];
    // Poses stay near the road (a replay's recorded states are bounded where they enter: RequirePlausible), so the
    // cast below is in range.
    const double fy = y * inv_width;
    int lo = static_cast<int>(fy);
    lo -= fy < lo ? 1 : 0;
    // The two candidate lanes lo and lo + 1 (a lane's band is narrower than two lane widths).
    const double r0 = y - width * lo, r1 = y - width * (lo + 1);
    const bool on_road = x_lo <= x && x < x_hi;
    const bool m0 = on_road && lo >= 0 && lo <= last_lane && std::abs(r0) <= half_band;
    const bool m1 = on_road && lo + 1 >= 0 && lo + 1 <= last_lane && std::abs(r1) <= half_band;
    const std::uint32_t mask = (m0 ? 1U << (lo & 31) : 0U) | (m1 ? 1U << ((lo + 1) & 31) : 0U);
    changed |= (mask != masks[v]) | (lane[v] != own_lane[v]);
    masks[v] = mask;
    own_lane[v] = lane[v];
  }
  // The lane lists are subsequences of the global order: with the same members and the order unchanged (strictly
  // increasing, so no x ties either) they are still valid.
  if (rebuild || changed || !sorted) RebuildLanes();
}

SRATRL_HOT void World::RebuildLanes() {
  const Traffic& t = traffic_;
  const std::size_t n = order_.size();
  const auto lanes = static_cast<std::size_t>(params_.road.lanes);
  lane_idx_.resize(lanes * n);
  lane_count_.assign(lanes, 0);
  own_front_.assign(n, -2);
  own_rear_.assign(n, -1);
  // One pass in x order appends each car to the lists of its lanes; a car's own-lane neighbours are the members
  // appended just before and just after it. A car off the road's ends is in no list and keeps -2 (the search).
  std::array<int, 32> tail;  // last member appended to each lane (member masks have 32 bits)
  tail.fill(-1);
  const int* __restrict lane = t.lane.data();
  lane_pos_.resize(lanes * n);
  for (std::size_t a = 0; a < n; ++a) {
    const int v = order_[a];
    int* pos = lane_pos_.data() + static_cast<std::size_t>(v) * lanes;
    for (std::size_t k = 0; k < lanes; ++k) pos[k] = lane_count_[k];  // (a few lanes: no memmove call)
    for (std::uint32_t mask = member_mask_[v]; mask != 0; mask &= mask - 1) {
      const int k = std::countr_zero(mask);
      lane_idx_[static_cast<std::size_t>(k) * n + static_cast<std::size_t>(lane_count_[k]++)] = v;
      const int prev = tail[k];
      if (prev >= 0 && lane[prev] == k) own_front_[prev] = v;
      if (lane[v] == k) {
        own_rear_[v] = prev;
        own_front_[v] = -1;  // until a member follows
      }
      tail[k] = v;
    }
  }
  // An exact x tie is left to the general search (its tie rules are subtle and it almost never happens).
  bool tie = false;
  for (std::size_t a = 1; a < n; ++a) tie |= sorted_x_[a - 1] == sorted_x_[a];
  if (tie) own_front_.assign(n, -2);
  lane_pos_valid_ = !tie;
}

SRATRL_HOT void World::HandleCollisions() {
  Traffic& t = traffic_;
  const auto Pose = [&t](int i) {
    return CarPose{t.x[i], t.y[i], t.cos_h[i], t.sin_h[i], t.speed[i], t.length[i], t.width[i]};
  };
  const int n = t.size();
  const double dt = params_.dt;
  const double diagonal = max_diagonal_;
  double max_lane[4] = {0, 0, 0, 0};  // four independent maxima: no serial dependency through one register
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    for (int l = 0; l < 4; ++l) max_lane[l] = std::max(max_lane[l], t.speed[k + l]);
  }
  for (; k < n; ++k) max_lane[0] = std::max(max_lane[0], t.speed[k]);
  const double max_speed = std::max(std::max(max_lane[0], max_lane[1]), std::max(max_lane[2], max_lane[3]));
  // Any pair that can pass the pre-check has |dx| <= diagonal + speed * dt <= bound.
  const double bound = diagonal + max_speed * dt;
  pairs_.clear();
  for (std::size_t a = 0; a < order_.size(); ++a) {
    for (std::size_t b = a + 1; b < order_.size(); ++b) {
      if (sorted_x_[b] - sorted_x_[a] > bound) break;
      const int i = std::min(order_[a], order_[b]), j = std::max(order_[a], order_[b]);
      if (!(t.check_collisions[i] || t.check_collisions[j])) continue;
      // Cars side by side in adjacent lanes (most candidates) are settled without polygons; the others go through
      // _is_colliding's pre-check, with the lower index's speed, then the SAT.
      if (SeparatedAlongLateralAxis(Pose(i), Pose(j), dt)) continue;
      const double dx = t.x[j] - t.x[i], dy = t.y[j] - t.y[i];
      if (std::sqrt(dx * dx + dy * dy) > (diagonal_[i] + diagonal_[j]) / 2 + t.speed[i] * dt) continue;
      pairs_.emplace_back(i, j);
    }
  }
  // highway-env visits pairs in (i, j > i) order, and a later pair overwrites an earlier impact.
  std::sort(pairs_.begin(), pairs_.end());
  for (const auto& [i, j] : pairs_) {
    const Polygon pa = VehiclePolygon(t.x[i], t.y[i], t.cos_h[i], t.sin_h[i], t.length[i], t.width[i]);
    const Polygon pb = VehiclePolygon(t.x[j], t.y[j], t.cos_h[j], t.sin_h[j], t.length[j], t.width[j]);
    const Vec2 da{t.speed[i] * t.cos_h[i] * dt, t.speed[i] * t.sin_h[i] * dt};
    const Vec2 db{t.speed[j] * t.cos_h[j] * dt, t.speed[j] * t.sin_h[j] * dt};
    const CollisionResult res = ArePolygonsIntersecting(pa, pb, da, db);
    if (res.will_intersect) {
      pending_impacts_ = true;
      t.has_impact[i] = t.has_impact[j] = 1;
      t.impact_x[i] = res.translation.x / 2;
      t.impact_y[i] = res.translation.y / 2;
      t.impact_x[j] = -res.translation.x / 2;
      t.impact_y[j] = -res.translation.y / 2;
    }
    if (res.intersecting) t.crashed[i] = t.crashed[j] = 1;
  }
}

}  // namespace sratrl::sim
