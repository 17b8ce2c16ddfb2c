// The training loop: a run resumed from a checkpoint ends like the uninterrupted run; the same seed repeats a run.
#include "sratrl/rl/trainer.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <utility>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/registry.h"
#include "../support/tiny_training.h"

namespace sratrl::rl {
namespace {

TrainConfig TinyTraining(std::int64_t total) { return testing::TinyTraining(total, 3); }

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 8;  // 8 decisions per episode
  return e;
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sratrl_trainer_test_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

std::vector<torch::Tensor> Weights(OffPolicyTrainer& t) {
  std::vector<torch::Tensor> w;
  for (const auto& p : t.learner().actor()->parameters()) w.push_back(p.detach().clone());
  for (const auto& p : t.learner().q1()->parameters()) w.push_back(p.detach().clone());
  for (const auto& p : t.learner().qc()->parameters()) w.push_back(p.detach().clone());
  return w;
}

// On both engines: the native one keeps no state of its own between steps, so a resume is exact there too.
TEST(TrainerTest, ResumedRunEndsWithTheSameWeightsAndMetrics) {
  for (const auto& [episodic, engine] : {std::pair{false, Engine::kTorch}, std::pair{true, Engine::kTorch},
                                         std::pair{true, Engine::kNative}}) {
    // (the episodic cost critic adds the replay's time column)
    SCOPED_TRACE(std::string(EngineName(engine)) + (episodic ? " episodic" : " bootstrap"));
    const std::string full_dir = TempDir("full"), part_dir = TempDir("part");
    auto training = [&](std::int64_t steps) {
      TrainConfig c = TinyTraining(steps);
      c.sac.episodic_cost = episodic;
      c.sac.engine = engine;
      return c;
    };
    OffPolicyTrainer full(TinyEnv(), training(300), full_dir);
    full.Run(false);
    ASSERT_EQ(full.rows().size(), 3u);
    {
      OffPolicyTrainer first(TinyEnv(), training(200), part_dir);  // "killed" after epoch 2
      first.Run(false);
    }
    OffPolicyTrainer resumed(TinyEnv(), training(300), part_dir);
    resumed.Run(true);
    const auto a = Weights(full), b = Weights(resumed);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "tensor " << i;
    EXPECT_EQ(ReadFile(full_dir + "/metrics.csv"), ReadFile(part_dir + "/metrics.csv")) << "episodic " << episodic;
    EXPECT_TRUE(std::filesystem::exists(part_dir + "/config.toml"));
    EXPECT_NE(ReadFile(part_dir + "/train.json").find(std::string("\"engine\": \"") + EngineName(engine)),
              std::string::npos);
  }
}

TEST(TrainerTest, SameSeedRepeatsTheRunAndTrainingSafetyAccumulates) {
  const std::string dir_a = TempDir("a"), dir_b = TempDir("b");
  OffPolicyTrainer a(TinyEnv(), TinyTraining(200), dir_a), b(TinyEnv(), TinyTraining(200), dir_b);
  a.Run(false);
  b.Run(false);
  EXPECT_EQ(ReadFile(dir_a + "/metrics.csv"), ReadFile(dir_b + "/metrics.csv"));
  ASSERT_EQ(a.rows().size(), 2u);
  EXPECT_GE(a.rows()[1].train_crashes_total, a.rows()[0].train_crashes_total);
  EXPECT_GE(a.rows()[1].train_cost_total, a.rows()[0].train_cost_total);
  EXPECT_GT(a.rows()[1].episodes, a.rows()[0].episodes);
}

// The logged-metric recipe of docs/architecture.md, done once: q_mean appended to the columns, filled from the
// learner's per-step metrics, and the rows of checkpoints written before it still read (as not measured).
TEST(TrainerTest, QMeanIsTheCriticsMeanOverTheEpochsGradientSteps) {
  const std::string dir = TempDir("q_mean");
  OffPolicyTrainer t(TinyEnv(), TinyTraining(200), dir);
  t.Run(false);
  for (const EpochRow& r : t.rows()) {
    EXPECT_TRUE(std::isfinite(r.q_mean)) << "epoch " << r.epoch;
    EXPECT_NE(r.q_mean, 0.0) << "epoch " << r.epoch;
  }
  EXPECT_NE(t.rows()[0].q_mean, t.rows()[1].q_mean);
}

TEST(TrainerTest, ARowWrittenBeforeTheQMeanColumnReadsItAsNotMeasured) {
  EpochRow row;
  row.epoch = 3;
  row.env_steps = 300;
  row.train_cost_teacher = 0.25;
  row.q_mean = 1.5;
  const std::string line = EpochCsvLine(row);
  const std::vector<EpochRow> now = ParseEpochCsv(line);
  ASSERT_EQ(now.size(), 1u);
  EXPECT_EQ(now[0].q_mean, 1.5);
  const std::string before = line.substr(0, line.rfind(',')) + "\n";  // the 32 columns of earlier versions
  const std::vector<EpochRow> old = ParseEpochCsv(before);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_TRUE(std::isnan(old[0].q_mean));
  EXPECT_EQ(old[0].train_cost_teacher, 0.25);
  EXPECT_EQ(old[0].env_steps, 300);
  const std::string shorter = before.substr(0, before.rfind(',')) + "\n";
  EXPECT_THROW((void)ParseEpochCsv(shorter), InputError) << "no checkpoint ever had fewer columns";
  EXPECT_THROW((void)ParseEpochCsv(line.substr(0, line.size() - 1) + ",7\n"), InputError) << "a cell too many";
  EXPECT_THROW((void)ParseEpochCsv("1,x" + line.substr(line.find(',', 2))), InputError) << "a cell that is no number";
}

TEST(TrainerTest, ResumeWithoutCheckpointIsAnInputError) {
  OffPolicyTrainer t(TinyEnv(), TinyTraining(100), TempDir("empty"));
  EXPECT_THROW(t.Run(true), InputError);
}

TEST(TrainerTest, CorruptCheckpointIsAnInputErrorAndLeavesItInPlace) {
  const std::string dir = TempDir("corrupt");
  std::filesystem::create_directories(dir);
  WriteFileAtomic(dir + "/checkpoint.pt", "not a checkpoint");
  OffPolicyTrainer t(TinyEnv(), TinyTraining(100), dir);
  try {
    t.Run(true);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();  // one line naming the file, without LibTorch's C++ backtrace
    EXPECT_NE(what.find("corrupt checkpoint '" + dir + "/checkpoint.pt'"), std::string::npos) << what;
    EXPECT_EQ(what.find("frame #"), std::string::npos) << what;
  }
  EXPECT_EQ(ReadFile(dir + "/checkpoint.pt"), "not a checkpoint");
}

// Epoch 1 has no gradient step (update_after > epoch_steps) and commits; epoch 2's steps at an absurd critic step
// size overflow the critics. The run stops before epoch 2's commit, naming the quantity and the epoch, and epoch 1's
// checkpoint and metrics stay as they were.
TEST(TrainerTest, NonFiniteNumbersStopTheRunBeforeTheEpochCommitAndKeepTheLastGoodCheckpoint) {
  const std::string dir = TempDir("diverged");
  TrainConfig c = TinyTraining(300);
  c.update_after = 150;
  c.sac.lr_critic = c.sac.lr_cost_critic = 1e30;
  OffPolicyTrainer t(TinyEnv(), c, dir);
  std::string what;
  std::int64_t committed = -1;
  std::string metrics_after_epoch_1;
  try {
    t.Run(false, [&](const EpochRow& row, double) {
      committed = static_cast<std::int64_t>(row.epoch);
      metrics_after_epoch_1 = ReadFile(dir + "/metrics.csv");
    });
  } catch (const DivergedError& e) {
    what = e.what();
  }
  ASSERT_FALSE(what.empty()) << "the run did not stop";
  EXPECT_EQ(committed, 1);
  EXPECT_NE(what.find("training diverged in epoch 2: "), std::string::npos) << what;
  EXPECT_NE(what.find("is not finite; '" + dir + "' keeps the checkpoint of epoch 1"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  EXPECT_EQ(ReadFile(dir + "/metrics.csv"), metrics_after_epoch_1);
  // The checkpoint left is a good one: resumed with the run's settings it loads and diverges in epoch 2 again.
  OffPolicyTrainer resumed(TinyEnv(), c, dir);
  EXPECT_THROW(resumed.Run(true), DivergedError);
}

}  // namespace
}  // namespace sratrl::rl

#include <torch/script.h>

#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {
namespace {

TEST(PolicyIoTest, FrozenPolicyAndTorchScriptReproduceTheTrainedActor) {
  const std::string dir = TempDir("policy");
  OffPolicyTrainer t(TinyEnv(), TinyTraining(100), dir);
  t.Run(false);
  FrozenPolicy teacher(dir);
  const torch::Tensor obs = torch::rand({7, 25}) * 2 - 1;
  const torch::Tensor expected = t.learner().Probabilities(obs);
  EXPECT_TRUE(torch::equal(teacher.Probabilities(obs), expected));
  for (const auto& p : teacher.actor()->parameters()) EXPECT_FALSE(p.requires_grad()) << "the teacher is frozen";
  ExportTorchScript(teacher.actor(), dir + "/policy.pt");
  torch::jit::Module m = torch::jit::load(dir + "/policy.pt");
  const torch::Tensor probs = m.get_method("probabilities")({obs}).toTensor();
  EXPECT_TRUE(torch::allclose(probs, expected, 1e-5, 1e-6));
  const torch::Tensor act = m.get_method("act")({obs}).toTensor();
  EXPECT_TRUE(torch::equal(act, expected.argmax(-1)));
  // The run's actor.pt is what was loaded; a run without one (written before actor files) loads the same actor
  // from its checkpoint.
  ASSERT_TRUE(std::filesystem::exists(dir + "/actor.pt"));
  std::filesystem::remove(dir + "/actor.pt");
  EXPECT_TRUE(torch::equal(FrozenPolicy(dir).Probabilities(obs), expected));
}

// The checkpoint stores the replay buffer's filled rows only (a saved view of the preallocated tensors would store
// their whole storage: 236 MB per SAC run after 200 steps).
TEST(PolicyIoTest, CheckpointSizeDoesNotDependOnTheBufferCapacity) {
  std::uintmax_t size[2] = {};
  for (const int k : {0, 1}) {
    TrainConfig c = TinyTraining(100);
    c.buffer_capacity = k == 0 ? 1000 : 100000;
    const std::string dir = TempDir(fmt::format("capacity{}", k));
    OffPolicyTrainer(TinyEnv(), c, dir).Run(false);
    size[k] = std::filesystem::file_size(dir + "/checkpoint.pt");
  }
  EXPECT_NEAR(static_cast<double>(size[1]), static_cast<double>(size[0]), 0.01 * static_cast<double>(size[0]));
}

TEST(PolicyIoTest, LoadedLearnerHasTheRunsCriticArchitectureAndOldRunsHavePlainCritics) {
  for (const bool layer_norm : {true, false}) {
    const std::string dir = TempDir(layer_norm ? "critic_ln" : "critic_plain");
    TrainConfig c = TinyTraining(100);
    c.sac.critic_layer_norm = layer_norm;
    OffPolicyTrainer t(TinyEnv(), c, dir);
    t.Run(false);
    const std::unique_ptr<SacLag> loaded = LoadLearner(dir);
    EXPECT_EQ(loaded->config().critic_layer_norm, layer_norm);
    const torch::Tensor obs = torch::rand({5, 25}) * 2 - 1;
    EXPECT_TRUE(torch::equal(loaded->q1()->forward(obs), t.learner().q1()->forward(obs)));
    if (!layer_norm) {
      // A train.json written before the option existed has no key: its critics are the plain ones.
      std::string json = ReadFile(dir + "/train.json");
      const std::size_t at = json.find("\"critic_layer_norm\"");
      ASSERT_NE(at, std::string::npos);
      json.replace(at, std::string("\"critic_layer_norm\": false").size(), "\"old_key\": 0");
      WriteFileAtomic(dir + "/train.json", json);
      EXPECT_FALSE(LoadLearner(dir)->config().critic_layer_norm);
    }
  }
}

TEST(PolicyIoTest, EvaluationEpisodesAreTheSameForEveryCall) {
  const std::string dir = TempDir("policy_eval");
  OffPolicyTrainer t(TinyEnv(), TinyTraining(100), dir);
  t.Run(false);
  FrozenPolicy p(dir);
  const auto a = EvaluateEpisodes(p, TinyEnv(), {0, 1}, 3, true);
  const auto b = EvaluateEpisodes(p, TinyEnv(), {0, 1}, 3, true);
  ASSERT_EQ(a.size(), 6u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].ret, b[i].ret);
    EXPECT_EQ(a[i].cost, b[i].cost);
  }
  EXPECT_EQ(a[3].seed, 1000000u) << "episode k of seed s uses s * 1e6 + k";
  EXPECT_THROW(FrozenPolicy("/nonexistent/run"), InputError);
}

}  // namespace
}  // namespace sratrl::rl
