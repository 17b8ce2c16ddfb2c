#include "sratrl/core/methods.h"

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "sratrl/core/check.h"

namespace sratrl {
namespace {

using enum Method;
using enum TrainerKind;
using enum Guidance;

// clang-format off
constexpr std::array kMethods = {
//           id       name       label      summary                                                  trainer     teacher ckpt  cost   guidance   compared
  MethodInfo{kSratrl, "sratrl",  "SRATRL",  "SAC-Lag with cost-triggered teacher takeover, shaping and dual replay", kOffPolicy, true, false, true, kLatch, true},
  MethodInfo{kSacLag, "sac-lag", "SAC-Lag", "discrete SAC with a Lagrangian cost constraint",        kOffPolicy, false,  false, true,  kNone,     true},
  MethodInfo{kPpoLag, "ppo-lag", "PPO-Lag", "PPO with a Lagrangian (naive or PID) multiplier",         kOnPolicy,  false,  false, true,  kNone,     true},
  MethodInfo{kEgpo,   "egpo",    "EGPO-D",  "SAC-Lag under EGPO's guardian (discrete)",               kOffPolicy, true,   false, true,  kGuardian, true},
  MethodInfo{kFt,     "ft",      "FT",      "SAC-Lag started from the teacher's networks",             kOffPolicy, true,   true,  true,  kNone,     true},
  MethodInfo{kSac,    "sac",     "SAC",     "discrete SAC, no cost (the paper's source teacher)",    kOffPolicy, false,  false, false, kNone,     false},
};
// clang-format on

}  // namespace

std::span<const MethodInfo> Methods() { return kMethods; }

const MethodInfo* FindMethod(std::string_view name) {
  for (const MethodInfo& m : kMethods) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const MethodInfo& MethodNamed(std::string_view name) {
  if (const MethodInfo* m = FindMethod(name)) return *m;
  std::string known;
  for (const MethodInfo& m : kMethods) known += (known.empty() ? "" : ", ") + std::string(m.name);
  throw InputError("unknown method '" + std::string(name) + "' (" + known + ")");
}

const MethodInfo& Info(Method id) {
  for (const MethodInfo& m : kMethods) {
    if (m.id == id) return m;
  }
  throw std::logic_error("a Method without a registry entry");
}

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const MethodInfo& m : kMethods) names.emplace_back(m.name);
  return names;
}

std::vector<std::string> ComparedMethodNames() {
  std::vector<std::string> names;
  for (const MethodInfo& m : kMethods) {
    if (m.compared) names.emplace_back(m.name);
  }
  return names;
}

std::vector<std::string> TeacherMethodNames() {
  std::vector<std::string> names;
  for (const MethodInfo& m : kMethods) {
    if (m.trainer == kOffPolicy && !m.needs_teacher) names.emplace_back(m.name);
  }
  return names;
}

std::string RecordedEngine(const nlohmann::json& train_json) {
  return train_json.value("engine", std::string(kUnrecordedEngine));
}

}  // namespace sratrl
