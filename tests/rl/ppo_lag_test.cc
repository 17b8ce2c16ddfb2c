// PPO-Lag and PID-Lag (algorithms-spec §7.3): GAE on hand-computed paths, the PID multiplier's response, and the
// training loop's resume equality and run-directory compatibility with eval.
#include "sratrl/rl/ppo_lag.h"

#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {
namespace {

TEST(GaeTest, TerminalPathBootstrapsZero) {
  const std::vector<double> a = Gae({1, 1, 1}, {0.5, 0.5, 0.5}, 0.0, 0.99, 0.95);
  EXPECT_NEAR(a[0], 2.373068, 1e-6);
  EXPECT_NEAR(a[1], 1.465250, 1e-6);
  EXPECT_NEAR(a[2], 0.5, 1e-12);
  EXPECT_NEAR(a[0] + 0.5, 2.873068, 1e-6) << "value target R = A + V";
}

TEST(GaeTest, TruncatedPathBootstrapsTheFinalValue) {
  const std::vector<double> a = Gae({1, 1, 1}, {0.5, 0.5, 0.5}, 0.5, 0.99, 0.95);
  EXPECT_NEAR(a[0], 2.810915, 1e-6);
  EXPECT_NEAR(a[1], 1.930798, 1e-6);
  EXPECT_NEAR(a[2], 0.995, 1e-12);
}

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 8;
  return e;
}

TrainConfig Tiny(std::int64_t total) {
  TrainConfig t;
  t.method = Method::kPpoLag;
  t.total_steps = total;
  t.epoch_steps = 100;
  t.eval_episodes = 1;
  t.seed = 2;
  t.record_every_epochs = 1;
  return t;
}

PpoLagConfig TinyPpo(const std::string& lagrangian) {
  PpoLagConfig p;
  p.hidden = {16, 16};
  p.update_iters = 3;
  p.minibatch = 32;
  p.lagrangian = ParsePpoLagrangian(lagrangian);
  p.cost_limit = 0.5;
  return p;
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sratrl_ppo_test_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

TEST(PpoTrainerTest, ResumedRunEqualsTheUninterruptedRunInBothMultiplierModes) {
  for (const std::string mode : {"naive", "pid"}) {
    const std::string full_dir = TempDir(mode + "_full"), part_dir = TempDir(mode + "_part");
    PpoTrainer full(TinyEnv(), Tiny(300), TinyPpo(mode), full_dir);
    full.Run(false);
    {
      // Killed after epoch 2 of the same configuration (the learning-rate schedule depends on the run length).
      PpoTrainer first(TinyEnv(), Tiny(300), TinyPpo(mode), part_dir);
      struct Killed {};
      EXPECT_THROW(first.Run(false,
                             [](const EpochRow& r, double) {
                               if (r.epoch == 2) throw Killed{};
                             }),
                   Killed);
    }
    PpoTrainer resumed(TinyEnv(), Tiny(300), TinyPpo(mode), part_dir);
    resumed.Run(true);
    EXPECT_EQ(ReadFile(full_dir + "/metrics.csv"), ReadFile(part_dir + "/metrics.csv")) << mode;
    ASSERT_EQ(full.rows().size(), 3u);
    for (const int epoch : {1, 2, 3}) {  // the recorded training episodes too, every step driven by the student
      const std::string name = "/train_episodes/epoch_" + std::to_string(epoch) + ".json";
      EXPECT_EQ(ReadFile(full_dir + name), ReadFile(part_dir + name)) << mode << name;
      const env::RecordedEpisode ep = env::ParseEpisodeJson(ReadFile(full_dir + name), name);
      for (std::size_t k = 1; k < ep.steps.size(); ++k) EXPECT_EQ(ep.steps[k].driver, "student");
    }
    // The random initial policy crashes often, far above d = 0.5 per episode: the multiplier must rise.
    EXPECT_GT(full.lambda(), TinyPpo(mode).lambda_init) << mode;
  }
}

TEST(PpoTrainerTest, RunDirectoryLoadsAsAFrozenPolicy) {
  const std::string dir = TempDir("frozen");
  PpoTrainer t(TinyEnv(), Tiny(100), TinyPpo("naive"), dir);
  t.Run(false);
  FrozenPolicy policy(dir);
  EXPECT_TRUE(policy.actor()->tanh());
  const torch::Tensor p = policy.Probabilities(torch::zeros({2, env::HighwayEnv(TinyEnv()).obs_size()}));
  EXPECT_NEAR(p.sum(-1)[0].item<double>(), 1.0, 1e-5);
  EXPECT_THROW((void)LoadLearner(dir), InputError) << "Fine-tuning needs a SAC-family teacher";
  EXPECT_TRUE(std::isnan(t.rows().back().q_mean)) << "PPO has no Q critic";
}

TEST(PpoTrainerTest, NonFiniteNumbersStopTheRunBeforeItsFirstCommit) {
  const std::string dir = TempDir("diverged");
  PpoLagConfig p = TinyPpo("naive");
  p.lr = 1e30;  // the first update overflows the networks
  PpoTrainer t(TinyEnv(), Tiny(200), p, dir);
  try {
    t.Run(false);
    ADD_FAILURE() << "the run did not stop";
  } catch (const DivergedError& e) {
    EXPECT_NE(std::string(e.what()).find("training diverged in epoch 1: "), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint.pt"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/metrics.csv"));
}

}  // namespace
}  // namespace sratrl::rl
