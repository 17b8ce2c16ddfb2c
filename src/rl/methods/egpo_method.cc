// EGPO-D (spec §4.3-4.4): the guardian replaces the student's proposal when the teacher finds it unlikely; the
// learner takes r - w_c c as its reward, one cost per takeover start, EGPO's PID multiplier on the takeover starts
// per episode, a normalised actor loss and the conservative critic term on takeover rows (terms of the learner).
#include <fmt/format.h>

#include <cmath>

#include "sratrl/rl/off_policy_method.h"
#include "registry.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {
namespace {

class Egpo final : public OffPolicyMethod {
 public:
  explicit Egpo(const TrainConfig& c) : c_(c.egpo), teacher_dir_(c.teacher) {}

  void ConfigureLearner(const TrainConfig& /*c*/, SacLagConfig& q) const override {
    q.lagrange_mode = LagrangeMode::kExternal;
    LagrangeConfig& m = q.multiplier;
    m.rule = LagrangeRule::kSoftplusPid;
    m.cadence = LagrangeCadence::kEpisodeEnd;
    m.limit = c_.takeover_limit;
    m.init = c_.lambda0;
    m.kp = c_.kp;
    m.ki = c_.ki;
    m.kd = c_.kd;
    m.episode_window = c_.window_episodes;
    q.alpha_cql = c_.alpha_cql;
    q.reward_min -= c_.native_cost_weight;  // it learns from r - w_c c
    q.normalize_actor = true;
    q.lambda_init = c_.lambda0;
  }
  void Attach(SacLag& /*learner*/, std::int64_t obs_dim) override {
    // After the learner, as before the method interface: the learner seeds LibTorch's generator, the teacher's
    // networks draw their (overwritten) initial weights from it.
    teacher_ = std::make_unique<FrozenPolicy>(teacher_dir_);
    teacher_->RequireObsDim(obs_dim, fmt::format("the teacher '{}'", teacher_dir_));
  }
  void AddTrainJson(const TrainConfig& /*c*/, nlohmann::json& j) const override {
    j["egpo"] = {{"epsilon", c_.epsilon},
                 {"alpha_cql", c_.alpha_cql},
                 {"takeover_limit", c_.takeover_limit},
                 {"kp", c_.kp},
                 {"ki", c_.ki},
                 {"kd", c_.kd},
                 {"window_episodes", c_.window_episodes},
                 {"lambda0", c_.lambda0},
                 {"native_cost_weight", c_.native_cost_weight},
                 {"one_step_delay", c_.one_step_delay}};
  }

  Choice Act(const float* obs, SacLag& learner, Pcg64& teacher_rng) override {
    const int proposal = static_cast<int>(learner.Act(obs, false));
    ActionProbs p = teacher_->LogProbs(obs);
    for (double& v : p) v = std::exp(v);
    const EgpoDecision e = EgpoDecide(proposal, p, flagged_, c_, teacher_rng);
    return {.action = e.action, .by_teacher = e.takeover, .takeover_start = e.takeover_start, .proposal = proposal};
  }
  [[nodiscard]] LearnedSignal Learned(const Choice& c, const env::StepResult& r) const override {
    return {r.reward - c_.native_cost_weight * r.cost, c.takeover_start ? 1.0 : 0.0};
  }
  [[nodiscard]] double EpisodeConstraint(double /*episode_cost*/, double takeover_starts) const override {
    return takeover_starts;
  }
  void EpisodeEnd() override { flagged_ = false; }

  void Save(GuidanceState& g) const override { g.flagged = flagged_; }
  void Load(const GuidanceState& g) override { flagged_ = g.flagged; }

 private:
  EgpoConfig c_;
  std::string teacher_dir_;
  std::unique_ptr<FrozenPolicy> teacher_;
  bool flagged_ = false;
};

}  // namespace

std::unique_ptr<OffPolicyMethod> MakeEgpo(const TrainConfig& c) { return std::make_unique<Egpo>(c); }

}  // namespace sratrl::rl
