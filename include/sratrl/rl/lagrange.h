// The Lagrange multipliers of every constrained method, in one place (algorithms-spec §2.4, §3.6, §3.7, §4.3).
// A multiplier sees an estimate of the constrained quantity on the scale of its limit and moves toward enforcing
// estimate <= limit. The rules differ only in how they move; which one a method uses is data (LagrangeRule), and
// each rule's whole state is a flat vector for checkpoints. No LibTorch: the dual variables are scalars.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace sratrl::rl {

enum class LagrangeRule {
  kSoftplusAdam,   // beta = softplus(zeta), Adam on L = beta (limit - J)  (WCSAC, SAC-Lag mode A)
  kProjectedAdam,  // lambda >= 0, Adam on L = -lambda (J - limit), then projection (OmniSafe SAC-Lag mode B, PPO-Lag)
  kPid,            // OmniSafe's PID-Lagrangian (Stooke et al. 2020; PID-Lag)
  kSoftplusPid,    // lambda = softplus(kp e + ki sum e + kd de), no anti-windup (EGPO's code)
};

/// Where the multiplier's estimate comes from, and so when it is updated.
enum class LagrangeCadence {
  kGradientStep,  // every gradient step, from the critic's cost-to-go over the batch (mode A)
  kUpdatePhase,   // once per update phase, from the mean cost of recent finished episodes (mode B)
  kEpisodeEnd,    // at every episode end, from the mean of recent episodes' constrained count (EGPO's takeovers)
  kEpoch,         // once per epoch, from the mean cost of recent finished episodes (PPO-Lag / PID-Lag)
};

struct LagrangeConfig {
  LagrangeRule rule = LagrangeRule::kSoftplusAdam;
  LagrangeCadence cadence = LagrangeCadence::kGradientStep;
  double limit = 0;  // on the estimate's scale
  double init = 0;   // zeta_0 (softplus rules: the PID output's initial value), lambda_0 (projected, PID)
  // Adam rules.
  double lr = 5e-3, adam_eps = 1e-4;
  // Bound on one update of the dual variable (zeta or lambda): |step| <= max_step. Softplus is 1-Lipschitz, so
  // |delta beta| <= max_step too. Infinity: Adam's own step, about lr in the sign direction.
  double max_step = std::numeric_limits<double>::infinity();
  double max_value = std::numeric_limits<double>::infinity();  // projected and PID rules: lambda <= max_value
  // Adam rules: the multiplier never falls below min_value (softplus: zeta >= softplus^-1(min_value); 0: no floor).
  // A floor stops the softplus dual winding up during slack: at zeta = -14 its gradient sigma(zeta)(b - J) is
  // ~1e-6 and it takes epochs to re-engage after a violation (docs/learning.md, "wind-up").
  double min_value = 0;
  // PID rules.
  double kp = 0, ki = 0, kd = 0;
  std::int64_t d_delay = 10;          // kPid: derivative against the EMA d_delay updates ago
  double ema_p = 0.95, ema_d = 0.95;  // kPid: EMAs of the error (P term) and of the cost (D term)
  std::int64_t episode_window = 10;   // kUpdatePhase / kEpisodeEnd / kEpoch: finished episodes averaged
};

class LagrangeMultiplier {
 public:
  virtual ~LagrangeMultiplier() = default;
  /// The current multiplier (>= 0).
  [[nodiscard]] virtual double value() const = 0;
  /// One update from an estimate of the constrained quantity (same scale as the limit); NaN estimates are ignored.
  virtual void Update(double estimate) = 0;
  [[nodiscard]] virtual std::vector<double> State() const = 0;
  /// Restores State(); InputError for a state of the wrong shape.
  virtual void SetState(const std::vector<double>& state) = 0;
  [[nodiscard]] const LagrangeConfig& config() const { return config_; }

 protected:
  explicit LagrangeMultiplier(const LagrangeConfig& c) : config_(c) {}
  LagrangeConfig config_;
};

[[nodiscard]] std::unique_ptr<LagrangeMultiplier> MakeLagrangeMultiplier(const LagrangeConfig& config);

/// Adam on one scalar, LibTorch 1.13's operator order (beta1 0.9, beta2 0.999), in double precision.
struct ScalarAdam {
  double lr = 1e-3, eps = 1e-8, m = 0, v = 0;
  std::int64_t t = 0;
  /// The step to add to the parameter for gradient g.
  double Step(double g);
};

/// Mean of the last N values pushed (the episode windows of the episode-cost rules); NaN while empty.
class RecentMean {
 public:
  explicit RecentMean(std::int64_t capacity) : capacity_(capacity) {}
  void Push(double v);
  [[nodiscard]] double Mean() const;
  [[nodiscard]] bool empty() const { return values_.empty(); }
  [[nodiscard]] std::vector<double> State() const { return {values_.begin(), values_.end()}; }
  void SetState(const std::vector<double>& s);

 private:
  std::int64_t capacity_;
  std::deque<double> values_;
};

/// "softplus_adam", "projected_adam", "pid", "softplus_pid" (names in files and CLI); InputError for others.
[[nodiscard]] LagrangeRule ParseLagrangeRule(const std::string& name);
[[nodiscard]] std::string LagrangeRuleName(LagrangeRule rule);

}  // namespace sratrl::rl
