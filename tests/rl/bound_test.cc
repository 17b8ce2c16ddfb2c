// Theorem 1's measurement (rl/bound.h) on two tiny trained runs: its limiting cases are exact (a student that is its
// own teacher: zero gap and zero bound; a threshold the cost never exceeds: pi_mix is the student, omega = 0), and
// the bound is never below the measured gap or below the step before Pinsker's inequality.
#include "sratrl/rl/bound.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "sratrl/env/registry.h"
#include "sratrl/rl/trainer.h"
#include "../support/tiny_training.h"

namespace sratrl::rl {
namespace {

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 8;
  return e;
}

std::string TrainTiny(const std::string& name, std::uint64_t seed) {
  const auto dir = std::filesystem::temp_directory_path() / ("sratrl_bound_" + name + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  TrainConfig c = testing::TinyTraining(200, seed);
  c.eval_episodes = 0;
  OffPolicyTrainer t(TinyEnv(), c, dir.string());
  t.Run(false);
  return dir.string();
}

class BoundTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    student_dir_ = TrainTiny("student", 1);
    teacher_dir_ = TrainTiny("teacher", 2);
  }
  static void TearDownTestSuite() {  // per-process folders: remove them, or every run leaves two behind
    std::filesystem::remove_all(student_dir_);
    std::filesystem::remove_all(teacher_dir_);
  }
  static std::string student_dir_, teacher_dir_;
};
std::string BoundTest::student_dir_, BoundTest::teacher_dir_;

BoundOptions Options(double tau) {
  BoundOptions o;
  o.episodes = 6;
  o.tau = tau;
  return o;
}

TEST_F(BoundTest, AStudentThatIsItsOwnTeacherHasZeroGapAndZeroBound) {
  FrozenPolicy a(student_dir_), b(student_dir_);
  const BoundResult r = MeasureBound(a, b, TinyEnv(), Options(0.0));
  EXPECT_EQ(r.mean_l1, 0.0);
  EXPECT_EQ(r.bound, 0.0);  // omega = 1 by convention when the policies agree everywhere
  EXPECT_EQ(r.gap.mean, 0.0);  // the same action draws: identical episodes
  EXPECT_EQ(r.j_mix.mean, r.j_teacher.mean);
}

TEST_F(BoundTest, AThresholdNeverExceededMakesPiMixTheStudent) {
  FrozenPolicy s(student_dir_), t(teacher_dir_);
  const BoundResult r = MeasureBound(s, t, TinyEnv(), Options(1.0));  // THW cost <= 1: the latch never fires
  EXPECT_EQ(r.teacher_share, 0.0);
  EXPECT_EQ(r.omega, 0.0);
  EXPECT_EQ(r.j_mix.mean, r.j_student.mean);
  EXPECT_GT(r.mean_l1, 0.0);
}

TEST_F(BoundTest, BoundHoldsAndIsAboveTheStepBeforePinsker) {
  FrozenPolicy s(student_dir_), t(teacher_dir_);
  const BoundResult r = MeasureBound(s, t, TinyEnv(), Options(0.0));
  EXPECT_GT(r.teacher_share, 0.0);
  EXPECT_GT(r.omega, 0.0);
  EXPECT_LT(r.omega, 1.0);
  EXPECT_GT(r.delta_min, 0.0);
  EXPECT_LE(r.delta_min, r.delta_q01);
  EXPECT_LE(r.bound_q01, r.bound);
  EXPECT_LE(r.lemma_bound, r.bound);
  EXPECT_GE(r.bound, std::abs(r.gap.mean));
  EXPECT_NEAR(r.bound,
              std::sqrt(2.0) * (1 - r.omega) * r.r_max * std::sqrt(-std::log(r.delta_min)) / (0.01 * 0.01), 1e-9 * r.bound);
  EXPECT_LT(r.vacuous_above_gamma, 1.0);
}

}  // namespace
}  // namespace sratrl::rl
