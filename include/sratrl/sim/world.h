// The highway simulation: parameters + traffic state + the frame update of highway-env's Road (spec §0, §5, §6).
//
// One frame = every vehicle acts on the same pre-frame state (ego first, then IDM cars in order), then every vehicle
// moves, then each pair is tested for collision once. Lanes are kept as x-sorted member lists so neighbour search
// and collision culling are not quadratic; the per-frame transcendental math is batched (math_kernels.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sratrl/sim/controller.h"
#include "sratrl/sim/params.h"
#include "sratrl/sim/traffic.h"

namespace sratrl::sim {

/// A car moved by the caller, not by its own model (a replayed recording): its state after the frame's move.
struct ScriptedPose {
  int vehicle = 0;
  double x = 0, y = 0, heading = 0, speed = 0;
};

/// Front and rear neighbour indices in a lane (-1 when there is none).
struct Neighbours {
  int front = -1;
  int rear = -1;
};

class World {
 public:
  explicit World(const SimParams& params);

  /// Replaces the traffic; index 0 is the ego.
  void Reset(std::span<const VehicleInit> vehicles, int ego_speed_index);

  /// MDPVehicle.act(meta_action): updates the ego's target lane / speed (applied on a policy step's first frame).
  void ApplyEgoAction(MetaAction action);

  /// One simulation frame of length params().dt: act (ego, then IDM/MOBIL cars in order, all on the pre-frame
  /// state, and clip_actions), move every car, refresh lane lists, then the pairwise collision pass.
  void Frame() { Frame({}); }
  /// The same with `scripted` cars placed at their given state after the move, before the lane update and the
  /// collision pass (their own commands are computed and discarded). The caller keeps them from deciding lane
  /// changes (target lane = lane, timer 0).
  void Frame(std::span<const ScriptedPose> scripted);

  /// Road.neighbour_vehicles(vehicle, lane): nearest member ahead (equal x counts as ahead) and behind.
  [[nodiscard]] Neighbours FindNeighbours(int vehicle, int lane) const;

  /// IDM acceleration of `follower` behind `leader` (-1: free road) with `params_of`'s exponent (MOBIL semantics).
  [[nodiscard]] double IdmAccelerationOf(int params_of, int follower, int leader) const;

  /// MOBIL decision of vehicle `i` for lane `candidate` on the current state.
  [[nodiscard]] bool Mobil(int i, int candidate) const;

  [[nodiscard]] const SimParams& params() const { return params_; }
  [[nodiscard]] const Traffic& traffic() const { return traffic_; }
  [[nodiscard]] Traffic& mutable_traffic() { return traffic_; }

  /// The collision pass alone (Road.step's pairwise handle_collisions) on the current state.
  void DetectCollisions() { HandleCollisions(); }

  /// Recomputes the derived data (directions, lanes, sorted order) after an outside edit of traffic().
  void Refresh();

 private:
  void ChangeLanePolicy(int i);
  void ComputeCommands();
  void OwnLaneAcceleration();
  void Integrate(std::span<const ScriptedPose> scripted);
  void HandleCollisions();
  void SortAndIndex(bool after_move);
  void RebuildLanes();
  [[nodiscard]] double DesiredGap(int follower, int leader) const;
  [[nodiscard]] Neighbours SearchLane(int vehicle, int lane) const;

  SimParams params_;
  double two_sqrt_ab_;      // 2 sqrt(a b) of the IDM desired gap
  double max_diagonal_ = 0;      // the largest car's diagonal (bounds the collision candidates' x distance)
  std::vector<double> diagonal_;  // Vehicle.diagonal of each car (all equal in the synthetic scenarios)
  bool simd_;               // the SIMD kernels are available on this CPU
  bool act_phase_ = false;  // inside ComputeCommands: free_road_ and log_ratio_ are this frame's
  bool pending_impacts_ = true;  // some car has a predicted-collision push to apply at the next step
  Traffic traffic_;
  // Derived per frame.
  std::vector<int> order_;  // vehicle indices sorted by (x, index)
  // Per lane k, the members (|r| <= w/2 + 1) sorted by (x, index): lane_idx_[k * n + s] for s < lane_count_[k]
  // (flat, preallocated: no allocation per frame).
  std::vector<int> lane_idx_;
  std::vector<int> lane_pos_;    // lane_pos_[v * lanes + k]: members of lane k before car v in (x, index) order
  bool lane_pos_valid_ = false;  // lane_pos_ is current and there is no x tie
  std::vector<int> lane_count_;
  std::vector<int> own_front_, own_rear_;   // neighbours in the own lane; own_front_ = -2: not known (tie)
  std::vector<std::uint32_t> member_mask_;  // bit k: the car is a member of lane k
  std::vector<int> own_lane_;               // lane each car had when the lists were last checked
  std::vector<double> free_road_;           // own IDM free-road term (valid during the act phase only)
  std::vector<double> log_ratio_;           // simd: log(v / v0) of each car (for MOBIL with another delta)
  std::vector<double> sorted_x_;            // x of order_[k]
  std::vector<double> own_acc_;             // IDM acceleration behind the own-lane leader (act phase only)
  // Scratch.
  std::vector<double> r_, v0_, half_tan_, vx_, vy_, w_;
  std::vector<int> all_idx_, changed_idx_, changing_, deciding_, crashed_;
  std::vector<std::int64_t> move_flags_;  // Integrate: which of heading (bit 0) and y (bit 1) changed
  std::vector<int> moved_idx_;   // cars whose lane data must be re-evaluated (moved_count_ of them)
  int moved_count_ = 0;
  bool lanes_in_range_ = false;  // every car was within [0, length] at the last lane update
  std::vector<std::pair<int, int>> pairs_;
};

}  // namespace sratrl::sim
