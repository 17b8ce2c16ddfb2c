#include "sratrl/rl/off_policy_method.h"

#include "sratrl/core/check.h"

namespace sratrl::rl {

std::vector<double> GuidanceState::ToVector() const {
  return {latched ? 1.0 : 0.0,   c_prev,       tau,          flagged ? 1.0 : 0.0, episode_teacher_steps,
          episode_teacher_cost,  episode_takeovers, episode_first_teacher, crashes_teacher, cost_teacher, eta};
}

GuidanceState GuidanceState::FromVector(const std::vector<double>& v) {
  if (v.size() != 11) throw InputError("corrupt checkpoint: guidance state");
  GuidanceState g;
  g.latched = v[0] != 0;
  g.c_prev = v[1];
  g.tau = v[2];
  g.flagged = v[3] != 0;
  g.episode_teacher_steps = v[4];
  g.episode_teacher_cost = v[5];
  g.episode_takeovers = v[6];
  g.episode_first_teacher = v[7];
  g.crashes_teacher = v[8];
  g.cost_teacher = v[9];
  g.eta = v[10];
  return g;
}

Choice OffPolicyMethod::Act(const float* obs, SacLag& learner, Pcg64& /*teacher_rng*/) {
  return {.action = static_cast<int>(learner.Act(obs, false))};
}

}  // namespace sratrl::rl
