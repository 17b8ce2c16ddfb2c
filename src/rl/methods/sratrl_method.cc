// SRATRL (spec §6, the paper's section V): the cost-triggered takeover with its adaptive threshold tau, the
// teacher's log pi_T(a|s) for the value shaping and the compatibility weights (terms of the learner), and the dual
// replay D^S / D^T mixed by eta.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "sratrl/rl/off_policy_method.h"
#include "registry.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {
namespace {

class Sratrl final : public OffPolicyMethod {
 public:
  explicit Sratrl(const TrainConfig& c)
      : c_(c.sratrl), teacher_dir_(c.teacher), tau_(c_.ci ? c_.tau0 : c_.tau_fixed) {}

  void ConfigureLearner(const TrainConfig& /*c*/, SacLagConfig& learner) const override {
    learner.value_shaping = c_.rs;  // the method's own copy of c.sratrl
    learner.compat_weighting = c_.cw;
  }
  void Attach(SacLag& /*learner*/, std::int64_t obs_dim) override {
    // After the learner, as before the method interface: the learner seeds LibTorch's generator, the teacher's
    // networks draw their (overwritten) initial weights from it.
    teacher_ = std::make_unique<FrozenPolicy>(teacher_dir_);
    teacher_->RequireObsDim(obs_dim, fmt::format("the teacher '{}'", teacher_dir_));
  }
  void AddTrainJson(const TrainConfig& c, nlohmann::json& j) const override {
    const SacLagConfig& q = c.sac;
    j["sratrl"] = {{"ci", c_.ci},           {"rs", c_.rs},
                   {"cw", c_.cw},           {"tau0", c_.tau0},
                   {"tau_max", c_.tau_max}, {"tau_fixed", c_.tau_fixed},
                   {"kappa", c_.kappa},     {"r_star", c_.r_star},
                   {"window_epochs", c_.window_epochs}, {"eta_min", c_.eta_min},
                   {"eta_max", c_.eta_max}, {"teacher_greedy", c_.teacher_greedy},
                   {"rho_min", q.rho_min}, {"rho_max", q.rho_max},
                   {"logp_floor", q.logp_floor}, {"rho_on_cost_critic", q.rho_on_cost_critic}};
  }
  [[nodiscard]] bool SeparateTeacherReplay() const override { return true; }

  Choice Act(const float* obs, SacLag& learner, Pcg64& teacher_rng) override {
    const ActionProbs logp = teacher_->LogProbs(obs);
    Choice d;
    d.by_teacher = latch_.TeacherActs(tau_);
    if (d.by_teacher) {
      ActionProbs p{};
      for (std::size_t a = 0; a < p.size(); ++a) p[a] = std::exp(logp[a]);
      d.action = c_.teacher_greedy ? Argmax(p) : SampleAction(p, teacher_rng);
    } else {
      d.action = static_cast<int>(learner.Act(obs, false));
    }
    d.teacher_logp = logp[static_cast<std::size_t>(d.action)];
    return d;
  }
  void Observe(const env::StepResult& r) override { latch_.Observe(r.cost); }
  void EpisodeEnd() override { latch_.EpisodeEnd(); }

  // eta = clip(r-hat) is adapted at epoch ends (paper, section V); before the first one ends, the running rate of the
  // first epoch.
  void BeginPhase(const InterventionWindow& window) override {
    phase_eta_ = std::isnan(eta_) ? std::clamp(window.Rate(), c_.eta_min, c_.eta_max) : eta_;
    sum_eta_ += phase_eta_;
    ++phases_;
  }
  Batch Sample(const ReplayBuffer& student, const ReplayBuffer& teacher, std::int64_t batch, Pcg64& rng) override {
    return ReplayBuffer::SampleMixed(student, teacher, phase_eta_, batch, rng);
  }
  void EndEpoch(const InterventionWindow& window, EpochRow& row) override {
    if (c_.ci) tau_ = UpdateThreshold(tau_, window.Rate(), c_);
    eta_ = std::clamp(window.Rate(), c_.eta_min, c_.eta_max);
    row.threshold = tau_;
    row.eta = sum_eta_ / std::max(phases_, 1.0);
    sum_eta_ = phases_ = 0;
  }

  void Save(GuidanceState& g) const override {
    g.latched = latch_.teacher;
    g.c_prev = latch_.c_prev;
    g.tau = tau_;
    g.eta = eta_;
  }
  void Load(const GuidanceState& g) override {
    latch_.teacher = g.latched;
    latch_.c_prev = g.c_prev;
    tau_ = g.tau;
    eta_ = g.eta;
  }

 private:
  SratrlConfig c_;
  std::string teacher_dir_;
  std::unique_ptr<FrozenPolicy> teacher_;
  TakeoverLatch latch_;
  double tau_;
  double eta_ = std::nan("");  // set at each epoch end
  double phase_eta_ = 0, sum_eta_ = 0, phases_ = 0;  // of this epoch (it starts right after a checkpoint)
};

}  // namespace

std::unique_ptr<OffPolicyMethod> MakeSratrl(const TrainConfig& c) { return std::make_unique<Sratrl>(c); }

}  // namespace sratrl::rl
