// The makers of the off-policy methods, one per file of this folder (registry.cc picks by the run's method).
#pragma once

#include <memory>

namespace sratrl::rl {

class OffPolicyMethod;
struct TrainConfig;

std::unique_ptr<OffPolicyMethod> MakeSacLag(const TrainConfig& c);
std::unique_ptr<OffPolicyMethod> MakeSratrl(const TrainConfig& c);
std::unique_ptr<OffPolicyMethod> MakeEgpo(const TrainConfig& c);
std::unique_ptr<OffPolicyMethod> MakeFineTuning(const TrainConfig& c);

}  // namespace sratrl::rl
