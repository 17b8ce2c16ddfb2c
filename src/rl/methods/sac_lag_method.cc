// SAC-Lag (spec §1-2) and plain SAC: the learner acts alone and learns from the task's reward and cost; SAC is the
// same loop without a cost critic (the registry's uses_cost), so neither adds a hook.
#include "sratrl/rl/off_policy_method.h"
#include "registry.h"

namespace sratrl::rl {

std::unique_ptr<OffPolicyMethod> MakeSacLag(const TrainConfig& /*c*/) { return std::make_unique<OffPolicyMethod>(); }

}  // namespace sratrl::rl
