// The recipe of docs/architecture.md, "a new method", done once: a method written against the off-policy interface
// alone (rl/off_policy_method.h), trained by the unchanged loop. The example is Jump-Start RL (Uchendu et al.,
// 2023): the teacher drives the first H steps of every episode, then the student. Its episode step is state of its
// own, so a resumed run must continue it (the OwnState hook); and every registry entry of the off-policy family has
// an implementation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/off_policy_method.h"
#include "sratrl/rl/policy_io.h"
#include "sratrl/rl/trainer.h"
#include "../support/tiny_training.h"

namespace sratrl::rl {
namespace {

class JumpStart final : public OffPolicyMethod {
 public:
  JumpStart(std::string teacher, std::int64_t guide_steps) : dir_(std::move(teacher)), guide_(guide_steps) {}
  void Attach(SacLag& /*learner*/, std::int64_t obs_dim) override {
    teacher_ = std::make_unique<FrozenPolicy>(dir_);
    teacher_->RequireObsDim(obs_dim, "the jump-start teacher");
  }
  Choice Act(const float* obs, SacLag& learner, Pcg64& teacher_rng) override {
    if (step_ >= guide_) return OffPolicyMethod::Act(obs, learner, teacher_rng);
    ActionProbs p = teacher_->LogProbs(obs);
    for (double& v : p) v = std::exp(v);
    return {.action = SampleAction(p, teacher_rng), .by_teacher = true};
  }
  void Observe(const env::StepResult& /*r*/) override { ++step_; }
  void EpisodeEnd() override { step_ = 0; }
  [[nodiscard]] std::vector<double> OwnState() const override { return {static_cast<double>(step_)}; }
  void SetOwnState(const std::vector<double>& s) override { step_ = static_cast<std::int64_t>(s.at(0)); }

 private:
  std::string dir_;
  std::int64_t guide_;
  std::unique_ptr<FrozenPolicy> teacher_;
  std::int64_t step_ = 0;  // of the running episode
};

constexpr std::int64_t kGuide = 3;

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 7;  // 7 steps: episodes cross the 100-step epochs, so a checkpoint falls inside one
  return e;
}

// The registry's facts of SAC-Lag apply (no teacher check, a cost critic); the method is the test's own.
TrainConfig Tiny(std::int64_t total) { return testing::TinyTraining(total, 5); }

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sratrl_recipe_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

class MethodRecipeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    teacher_ = TempDir("teacher");
    OffPolicyTrainer(TinyEnv(), Tiny(100), teacher_).Run(false);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(teacher_); }
  static std::unique_ptr<OffPolicyMethod> Method() { return std::make_unique<JumpStart>(teacher_, kGuide); }
  static std::string teacher_;
};
std::string MethodRecipeTest::teacher_;

TEST_F(MethodRecipeTest, ANewMethodDrivesTheLoopThroughTheInterfaceAlone) {
  const std::string dir = TempDir("jsrl");
  OffPolicyTrainer t(TinyEnv(), Tiny(300), dir, Method());
  t.Run(false);
  std::istringstream in(ReadFile(dir + "/episodes.csv"));
  std::string line;
  std::getline(in, line);
  int episodes = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) v.push_back(std::stod(cell));
    const double steps = v.at(5), teacher_steps = v.at(7), first = v.at(8);
    EXPECT_EQ(teacher_steps, std::min<double>(kGuide, steps)) << line;
    EXPECT_EQ(first, 0) << line;
    ++episodes;
  }
  EXPECT_GT(episodes, 20);
  for (const EpochRow& r : t.rows()) EXPECT_GT(r.intervention_rate, 0.3) << "3 of 7 steps are the teacher's";
  std::filesystem::remove_all(dir);
}

TEST_F(MethodRecipeTest, ItsOwnStateSurvivesAResumeInsideAnEpisode) {
  const std::string full = TempDir("jsrl_full"), part = TempDir("jsrl_part");
  OffPolicyTrainer(TinyEnv(), Tiny(300), full, Method()).Run(false);
  OffPolicyTrainer(TinyEnv(), Tiny(100), part, Method()).Run(false);
  // The checkpoint at step 100 falls inside an episode (no episode of the full run ends there).
  EXPECT_EQ(ReadFile(full + "/episodes.csv").find(",100,"), std::string::npos);
  OffPolicyTrainer(TinyEnv(), Tiny(300), part, Method()).Run(true);
  EXPECT_EQ(ReadFile(full + "/episodes.csv"), ReadFile(part + "/episodes.csv"));
  EXPECT_EQ(ReadFile(full + "/metrics.csv"), ReadFile(part + "/metrics.csv"));
  std::filesystem::remove_all(full);
  std::filesystem::remove_all(part);
}

TEST(MethodRegistryImplementation, EveryOffPolicyEntryHasAClass) {
  for (const MethodInfo& m : Methods()) {
    if (m.trainer != TrainerKind::kOffPolicy) continue;
    TrainConfig c;
    c.method = m.id;
    EXPECT_NE(MakeOffPolicyMethod(c), nullptr) << m.name;
  }
}

}  // namespace
}  // namespace sratrl::rl
