// The registry of training methods: every name `train --algo`, `reproduce`'s plan, the report and --help know, with
// what the rest of the program needs to know about each (which trainer runs it, whether it learns from a teacher
// and which of the teacher's files it reads, whether a teacher may act during training). Free of LibTorch, so that
// experiments (plan, report) and the no-torch build read the same list; rl/methods/registry.cc maps each entry to
// its implementation. Adding a method: one line here, one line there, and its own file (docs/architecture.md).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sratrl {

enum class Method { kSacLag, kSac, kSratrl, kEgpo, kFt, kPpoLag };

/// Which training loop runs a method.
enum class TrainerKind { kOffPolicy, kOnPolicy };

/// How a teacher takes part in training.
enum class Guidance {
  kNone,       // no teacher, or (FT) only its networks at the start
  kLatch,      // SRATRL: cost-triggered takeover until the episode ends (the mixture of Theorem 1)
  kGuardian,   // EGPO-D: the teacher replaces actions it finds unlikely
};

struct MethodInfo {
  Method id;
  std::string_view name;     // as `--algo` takes it and train.json records it
  std::string_view label;    // in tables and figures
  std::string_view summary;  // for --help
  TrainerKind trainer;
  bool needs_teacher;           // --teacher RUN_DIR
  bool teacher_checkpoint;      // reads the teacher's checkpoint.pt (all its networks), not only actor.pt
  bool uses_cost;               // trains a cost critic and a multiplier
  Guidance guidance;
  bool compared;                // a row of the methods' comparison (paper Table II), in this order
};

/// Every method, in the order of --help and of the comparison tables (paper Table II: SRATRL first).
[[nodiscard]] std::span<const MethodInfo> Methods();
/// The entry of `name`, or nullptr.
[[nodiscard]] const MethodInfo* FindMethod(std::string_view name);
/// The entry of `name`; an unknown name is an InputError listing the known ones.
[[nodiscard]] const MethodInfo& MethodNamed(std::string_view name);
[[nodiscard]] const MethodInfo& Info(Method m);
/// The names, in registry order.
[[nodiscard]] std::vector<std::string> MethodNames();
/// The names of the compared methods (paper Table II's rows), in order.
[[nodiscard]] std::vector<std::string> ComparedMethodNames();
/// The methods a programme's teacher may be trained with: off-policy (FT copies its networks), without a teacher.
[[nodiscard]] std::vector<std::string> TeacherMethodNames();

/// The off-policy methods' gradient-step engine when a command names none (`train --engine`, `reproduce`'s plan):
/// the native one since it matched LibTorch's learning outcomes (docs/learning.md, "The native engine"). A run
/// records its engine in train.json; runs from before the option record none and were LibTorch's.
inline constexpr std::string_view kDefaultEngine = "native";
inline constexpr std::string_view kUnrecordedEngine = "torch";
/// The engine a run's train.json (an object) records: its "engine", kUnrecordedEngine where it has none.
[[nodiscard]] std::string RecordedEngine(const nlohmann::json& train_json);

}  // namespace sratrl
