// Rewards and the THW cost as pure functions of a few numbers (no simulator types).
#pragma once

#include <cmath>

#include "sratrl/sim/numeric.h"

namespace sratrl::env {

/// highway-v0's reward terms (HighwayEnv._rewards).
struct HighwayRewardTerms {
  double collision = 0;   // 1 if crashed
  double right_lane = 0;  // target lane / max(lanes - 1, 1)
  double high_speed = 0;  // clip(lmap(v cos h, [v_lo, v_hi], [0, 1]), 0, 1)
  double on_road = 1;     // 1 if on the current lane (margin 0)
};

struct HighwayRewardWeights {
  double collision = -1, right_lane = 0.1, high_speed = 0.4, speed_lo = 20, speed_hi = 30;
  bool normalize = true;
};

[[nodiscard]] inline HighwayRewardTerms HighwayTerms(const HighwayRewardWeights& w, bool crashed, int target_lane,
                                                     int lanes, double forward_speed, bool on_road) {
  HighwayRewardTerms t;
  t.collision = crashed ? 1.0 : 0.0;
  t.right_lane = target_lane / static_cast<double>(std::max(lanes - 1, 1));
  t.high_speed = sim::Clip(sim::Lmap(forward_speed, w.speed_lo, w.speed_hi, 0, 1), 0, 1);
  t.on_road = on_road ? 1.0 : 0.0;
  return t;
}

/// HighwayEnv._reward: weighted sum (in dict order), optional (R - c) / (h + r - c) normalisation, times on_road.
[[nodiscard]] inline double HighwayReward(const HighwayRewardWeights& w, const HighwayRewardTerms& t) {
  double r = 0;
  r += w.collision * t.collision;
  r += w.right_lane * t.right_lane;
  r += w.high_speed * t.high_speed;
  r += 0.0 * t.on_road;
  if (w.normalize) r = sim::Lmap(r, w.collision, w.high_speed + w.right_lane, 0, 1);
  return r * t.on_road;
}

/// The paper's target-task terms (eqs. 5-7).
struct LaneChangeTerms {
  double safety = 0;      // r_s: -1 on collision
  double efficiency = 0;  // r_e = min((v - v_min) / (v_max - v_min), 1)
  double goal = 0;        // r_g = 1 - |lane - goal| / lanes
};

/// r_g = 1 - |lane - goal| / lanes (eq. 7).
[[nodiscard]] inline double GoalTerm(int lane, int goal_lane, int lanes) {
  return 1.0 - std::abs(lane - goal_lane) / static_cast<double>(lanes);
}

[[nodiscard]] inline LaneChangeTerms LaneChangeRewardTerms(bool crashed, double speed, double v_min, double v_max,
                                                           int lane, int goal_lane, int lanes) {
  return {crashed ? -1.0 : 0.0, std::min((speed - v_min) / (v_max - v_min), 1.0), GoalTerm(lane, goal_lane, lanes)};
}

/// r = w_s r_s + w_e r_e + w_g r_g (eq. 4).
[[nodiscard]] inline double LaneChangeReward(double w_s, double w_e, double w_g, const LaneChangeTerms& t) {
  return w_s * t.safety + w_e * t.efficiency + w_g * t.goal;
}

/// THW cost of one gap (eq. 8): max(0, 1 - d / (T_safe max(v, eps))), d the bumper-to-bumper gap clipped at 0.
[[nodiscard]] inline double ThwCost(double bumper_gap, double ego_speed, double t_safe, double eps) {
  const double d = std::max(bumper_gap, 0.0);
  return std::max(0.0, 1.0 - d / (t_safe * std::max(ego_speed, eps)));
}

}  // namespace sratrl::env
