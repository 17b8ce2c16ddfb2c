// The interface of the off-policy methods (SAC-Lag, SAC, SRATRL, EGPO-D, FT): the hooks that the one training loop
// (rl/trainer.cc) calls, so that the loop knows none of their names. Each method is one class in its own file of
// src/rl/methods/; registry.cc there makes the one a run names (docs/architecture.md: adding a method).
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>
#include <nlohmann/json.hpp>

#include "sratrl/core/rng.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/replay_buffer.h"
#include "sratrl/rl/sac_lag.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {

/// Who acts at one step, and what the method's replay row records of it.
struct Choice {
  int action = 0;
  bool by_teacher = false;
  bool takeover_start = false;  // EGPO-D: a takeover begins here (the event its multiplier constrains)
  double teacher_logp = 0.0;    // SRATRL: log pi_T(a|s) of the executed action
  int proposal = 0;             // EGPO-D: the student's proposed action a_S
};

/// The reward and cost the learner stores for a step (the task's own, but EGPO-D's: spec §4.3).
struct LearnedSignal {
  double reward = 0, cost = 0;
};

/// The behaviour policy's state that survives a resume: the checkpoint's "guidance" record, these 11 values in this
/// order (the layout of every checkpoint written so far). The loop owns the who-drove counters; the method its
/// latch, threshold, guardian flag and replay mix.
struct GuidanceState {
  bool latched = false;   // SRATRL: the teacher drives to the episode's end
  double c_prev = 0.0;    // SRATRL: the previous step's cost
  double tau = 0.0;       // SRATRL: the takeover threshold
  bool flagged = false;   // EGPO-D: the previous step was flagged
  double episode_teacher_steps = 0, episode_teacher_cost = 0, episode_takeovers = 0, episode_first_teacher = -1;
  double crashes_teacher = 0, cost_teacher = 0;  // run totals
  double eta = std::nan("");  // SRATRL: the replay mix of the epoch (NaN before the first epoch end)

  [[nodiscard]] std::vector<double> ToVector() const;
  /// InputError unless 11 values.
  [[nodiscard]] static GuidanceState FromVector(const std::vector<double>& v);
};

class OffPolicyMethod {
 public:
  virtual ~OffPolicyMethod() = default;
  OffPolicyMethod() = default;
  OffPolicyMethod(const OffPolicyMethod&) = delete;
  OffPolicyMethod& operator=(const OffPolicyMethod&) = delete;

  /// The learner's configuration for this method (its terms switched on, its multiplier), before the learner exists.
  virtual void ConfigureLearner(const TrainConfig& /*c*/, SacLagConfig& /*learner*/) const {}
  /// Once the learner exists: what the method takes of its teacher (InputError for a teacher that does not fit).
  virtual void Attach(SacLag& /*learner*/, std::int64_t /*obs_dim*/) {}
  /// The method's own keys of train.json (`c`: the run's resolved configuration).
  virtual void AddTrainJson(const TrainConfig& /*c*/, nlohmann::json& /*j*/) const {}
  /// Whether the teacher's rows go to a replay of their own (SRATRL's D^T).
  [[nodiscard]] virtual bool SeparateTeacherReplay() const { return false; }

  /// Who acts at this step (the learner samples its own action; `teacher_rng` draws the teacher's).
  virtual Choice Act(const float* obs, SacLag& learner, Pcg64& teacher_rng);
  /// What the learner stores of the step.
  [[nodiscard]] virtual LearnedSignal Learned(const Choice& /*c*/, const env::StepResult& r) const {
    return {r.reward, r.cost};
  }
  /// After the step: the method sees its cost.
  virtual void Observe(const env::StepResult& /*r*/) {}
  /// The episode's constrained quantity, for a multiplier that reads episode means: the task's cost by default.
  [[nodiscard]] virtual double EpisodeConstraint(double episode_cost, double /*takeover_starts*/) const {
    return episode_cost;
  }
  virtual void EpisodeEnd() {}

  /// Before each update phase; the window's rate is the intervention rate r-hat (paper, section V).
  virtual void BeginPhase(const InterventionWindow& /*window*/) {}
  /// One minibatch of the phase.
  virtual Batch Sample(const ReplayBuffer& student, const ReplayBuffer& /*teacher*/, std::int64_t batch, Pcg64& rng) {
    return student.Sample(batch, rng);
  }
  /// At the epoch's end (the window closed): adapts the method's state and fills its columns of the row.
  virtual void EndEpoch(const InterventionWindow& /*window*/, EpochRow& /*row*/) {}

  /// Checkpoint state: the method's fields of the guidance record, and any state of its own (written as the
  /// record "method_state" when not empty; a method whose state is empty reads none).
  virtual void Save(GuidanceState& /*g*/) const {}
  virtual void Load(const GuidanceState& /*g*/) {}
  [[nodiscard]] virtual std::vector<double> OwnState() const { return {}; }
  virtual void SetOwnState(const std::vector<double>& /*state*/) {}
};

/// The method a run names (src/rl/methods/registry.cc): one line per method of the off-policy family.
[[nodiscard]] std::unique_ptr<OffPolicyMethod> MakeOffPolicyMethod(const TrainConfig& c);

}  // namespace sratrl::rl
