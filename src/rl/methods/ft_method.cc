// Fine-tuning (spec §5): SAC-Lag started from the teacher's actor, reward critics and temperature (a SAC teacher
// has no trained cost critic: the student keeps its own fresh one); then it trains alone.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "sratrl/rl/off_policy_method.h"
#include "registry.h"
#include "sratrl/core/check.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {
namespace {

class FineTuning final : public OffPolicyMethod {
 public:
  explicit FineTuning(const TrainConfig& c) : teacher_dir_(c.teacher) {}

  void Attach(SacLag& learner, std::int64_t /*obs_dim*/) override {
    const std::unique_ptr<SacLag> source = LoadLearner(teacher_dir_);
    const SacLagConfig& s = source->config();
    const SacLagConfig& q = learner.config();
    if (s.obs_dim != q.obs_dim || s.hidden != q.hidden) {
      throw InputError(fmt::format("ft: the teacher '{}' has observation width {} and hidden sizes [{}]; this run {} "
                                   "and [{}]: fine-tuning copies its networks, so both must match",
                                   teacher_dir_, s.obs_dim, fmt::join(s.hidden, ", "), q.obs_dim,
                                   fmt::join(q.hidden, ", ")));
    }
    if (s.critic_layer_norm != q.critic_layer_norm || (s.use_cost && s.episodic_cost != q.episodic_cost)) {
      throw InputError(fmt::format("ft: the teacher '{}' has other critics (critic_layer_norm {}, episodic cost {}; "
                                   "this run {}, {}): use the teacher's --critic-norm and --cost-horizon",
                                   teacher_dir_, s.critic_layer_norm, s.episodic_cost, q.critic_layer_norm,
                                   q.episodic_cost));
    }
    learner.InitFromTeacher(*source);
  }

 private:
  std::string teacher_dir_;
};

}  // namespace

std::unique_ptr<OffPolicyMethod> MakeFineTuning(const TrainConfig& c) { return std::make_unique<FineTuning>(c); }

}  // namespace sratrl::rl
