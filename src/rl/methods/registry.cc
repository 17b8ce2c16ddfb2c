// The implementations of the registry's entries (core/methods.h names them): the trainer of each, and the
// off-policy method classes, one line per method.
#include "registry.h"

#include <utility>

#include "sratrl/rl/off_policy_method.h"
#include "sratrl/core/methods.h"
#include "sratrl/rl/ppo_lag.h"

namespace sratrl::rl {

std::unique_ptr<OffPolicyMethod> MakeOffPolicyMethod(const TrainConfig& c) {
  using Maker = std::unique_ptr<OffPolicyMethod> (*)(const TrainConfig&);
  static constexpr std::pair<Method, Maker> kMakers[] = {
      {Method::kSacLag, MakeSacLag},
      {Method::kSac, MakeSacLag},  // SAC-Lag without a cost critic (the registry's uses_cost)
      {Method::kSratrl, MakeSratrl},
      {Method::kEgpo, MakeEgpo},
      {Method::kFt, MakeFineTuning},
  };
  for (const auto& [method, make] : kMakers) {
    if (method == c.method) return make(c);
  }
  throw std::logic_error("no off-policy implementation of method '" + std::string(Info(c.method).name) + "'");
}

std::unique_ptr<Trainer> MakeTrainer(const env::EnvConfig& env_config, const TrainConfig& train,
                                     const PpoLagConfig& ppo, std::string out_dir) {
  if (Info(train.method).trainer == TrainerKind::kOnPolicy) {
    return std::make_unique<PpoTrainer>(env_config, train, ppo, std::move(out_dir));
  }
  return std::make_unique<OffPolicyTrainer>(env_config, train, std::move(out_dir));
}

}  // namespace sratrl::rl
