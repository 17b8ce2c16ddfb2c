// Teacher guidance of the behaviour policy, without LibTorch: SRATRL's cost-triggered takeover with its adaptive
// threshold and intervention-rate window (algorithms-spec §6.4, §6.5, §6.8; the paper's section V) and EGPO-D's
// takeover rule (§4.3; its PID multiplier on takeover starts is a rule of rl/lagrange.h). Every piece is a small
// value type with a flat state for checkpoints.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "sratrl/core/rng.h"

namespace sratrl::rl {

inline constexpr int kActions = 5;
using ActionProbs = std::array<double, kActions>;

struct SratrlConfig {
  bool ci = true;  // adaptive threshold; false ("w/o CI"): tau stays at tau_fixed
  bool rs = true;  // teacher-guided value shaping beta log pi_T(a|s)
  bool cw = true;  // compatibility weights rho on teacher rows
  double tau0 = 0.0, tau_max = 1.0;
  double tau_fixed = 0.5;  // w/o CI [DECISION]: a fixed mid-range trigger
  double kappa = 0.5;      // [PAPER]
  double r_star = 0.05;    // [PAPER]
  // r-hat = mean intervention rate of the last W epochs (the paper's sliding window; it gives no W). W = 1: the
  // regulator reacts to the epoch that has just ended, as spec §6.8 with its 4000-step window did.
  std::int64_t window_epochs = 1;
  double eta_min = 0.0, eta_max = 1.0;
  bool teacher_greedy = false;
};

/// tau <- clip(tau + kappa (r* - rate), 0, tau_max) (spec §6.8): rises when the teacher is rarely needed.
[[nodiscard]] double UpdateThreshold(double tau, double rate, const SratrlConfig& c);

/// The intervention rate r-hat of the paper's section V: the fraction of an epoch's steps executed by the teacher,
/// averaged over the last W epochs. Before the first epoch ends it is the running rate of the current epoch.
class InterventionWindow {
 public:
  explicit InterventionWindow(std::int64_t epochs) : epochs_(epochs) {}
  /// One env step of the current epoch.
  void Push(bool teacher);
  /// Closes the current epoch: its rate enters the window.
  void EndEpoch();
  [[nodiscard]] double Rate() const;
  [[nodiscard]] double CurrentEpochRate() const;
  [[nodiscard]] std::vector<double> State() const;
  void SetState(const std::vector<double>& state);

 private:
  std::int64_t epochs_;
  std::deque<double> rates_;  // of the last W closed epochs
  std::int64_t steps_ = 0, teacher_ = 0;  // of the current epoch
};

/// SRATRL's takeover latch (spec §6.4): the teacher acts from the step after the student's cost exceeded tau
/// (strict >) until the episode ends.
struct TakeoverLatch {
  bool teacher = false;
  double c_prev = 0.0;
  /// Decides who acts at this step; tau is read here only, so a later change never releases a takeover.
  bool TeacherActs(double tau) {
    if (!teacher && c_prev > tau) teacher = true;
    return teacher;
  }
  void Observe(double cost) { c_prev = cost; }
  void EpisodeEnd() { *this = {}; }
};

/// The thresholds of a latch curve (rollout --latch-curve, calibrate, eval's "latch").
inline constexpr std::array<double, 10> kLatchTaus = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};

/// The intervention rate SRATRL's latch would produce for a driver whose per-step costs are `episodes`: the teacher
/// acts from the step after the first cost > tau to the episode end (the driver's own later steps are not replaced
/// in the data, so this is the rate for a student that drives like it). Teacher steps / all steps; 0 for no steps.
/// Inline: `sratrl rollout --latch-curve` uses it in builds without LibTorch (no rl library).
[[nodiscard]] inline double LatchInterventionRate(const std::vector<std::vector<double>>& episodes, double tau) {
  double teacher = 0, steps = 0;
  for (const std::vector<double>& costs : episodes) {
    TakeoverLatch latch;
    for (const double c : costs) {
      teacher += latch.TeacherActs(tau) ? 1 : 0;
      latch.Observe(c);
    }
    steps += static_cast<double>(costs.size());
  }
  return steps > 0 ? teacher / steps : 0.0;
}

/// Samples an action from probabilities with one uniform draw (inverse CDF).
[[nodiscard]] int SampleAction(const ActionProbs& p, Pcg64& rng);
[[nodiscard]] int Argmax(const ActionProbs& p);

struct EgpoConfig {
  double epsilon = 0.05;         // takeover when pi_T(a_S|s) < epsilon
  double alpha_cql = 3.0;        // conservative critic term on takeover rows
  double takeover_limit = 2.0;   // takeover starts per episode
  double kp = 5.0, ki = 0.01, kd = 0.1;
  std::int64_t window_episodes = 5;
  double lambda0 = 1e-8;
  double native_cost_weight = 1.0;  // r' = r - w_c c_native (cost_to_reward)
  bool one_step_delay = false;      // true: EGPO code's delay (execute a_S at the first flagged step)
};

/// The guardian's decision at one step (spec §4.3).
struct EgpoDecision {
  int action = 0;              // executed
  bool takeover = false;       // the teacher's action was executed
  bool takeover_start = false; // charged one takeover cost
};

/// Decides with the student's proposal a_S, the teacher's probabilities and whether the previous step was flagged;
/// a_T is sampled from p_T masked to p_T >= epsilon. Updates `flagged_prev`.
[[nodiscard]] EgpoDecision EgpoDecide(int proposal, const ActionProbs& teacher, bool& flagged_prev,
                                      const EgpoConfig& c, Pcg64& rng);

}  // namespace sratrl::rl
