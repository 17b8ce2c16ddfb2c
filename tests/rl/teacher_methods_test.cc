// The methods that use a teacher (algorithms-spec §7.4-7.6): SRATRL's shaped target and compatibility weights,
// its reduction to SAC-Lag, its takeover routing in the training loop; EGPO-D and Fine-tuning runs; exact resume
// of every teacher-guided run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/policy_io.h"
#include "sratrl/rl/trainer.h"
#include "../support/tiny_training.h"

namespace sratrl::rl {
namespace {

constexpr std::int64_t kObsDim = 4;

// Random transitions; rows [0, n_teacher) are teacher rows with log pi_T = `logp`.
Batch RandomBatch(std::int64_t n, std::int64_t n_teacher, float logp, std::uint64_t seed) {
  torch::manual_seed(seed);
  Batch b;
  b.obs = torch::randn({n, kObsDim});
  b.next_obs = torch::randn({n, kObsDim});
  b.action = torch::randint(0, 5, {n}, torch::kInt64);
  b.reward = torch::rand({n});
  b.cost = torch::rand({n});
  b.terminal = (torch::rand({n}) < 0.2).to(torch::kFloat32);
  b.teacher_logp = torch::full({n}, logp);
  b.proposal = torch::zeros({n}, torch::kInt64);
  b.source = torch::zeros({n});
  b.source.slice(0, 0, n_teacher).fill_(1.0);
  return b;
}

TEST(SratrlUpdateTest, CompatibilityWeightsAreOneOnStudentRowsAndClippedRatiosOnTeacherRows) {
  const torch::Tensor ps = torch::tensor({0.05, 0.6, 0.9, 0.05}).log();
  const torch::Tensor pt = torch::tensor({0.8, 0.8, 0.5, 0.8}).log();
  const torch::Tensor from_teacher = torch::tensor({1.0, 1.0, 1.0, 0.0});
  const torch::Tensor rho = CompatibilityWeights(ps.requires_grad_(), pt, from_teacher, 0.1, 1.0);
  EXPECT_NEAR(rho[0].item<double>(), 0.1, 1e-6);
  EXPECT_NEAR(rho[1].item<double>(), 0.75, 1e-6);
  EXPECT_NEAR(rho[2].item<double>(), 1.0, 1e-6);
  EXPECT_EQ(rho[3].item<double>(), 1.0) << "student rows";
  EXPECT_FALSE(rho.requires_grad()) << "rho carries no gradient";
}

TEST(SratrlUpdateTest, ShapingAddsBetaTimesTheFlooredTeacherLogProbabilityOnlyToTheRewardTarget) {
  SacLagConfig plain = testing::TinySacLagConfig(kObsDim), shaped = testing::TinySacLagConfig(kObsDim);
  shaped.value_shaping = true;
  SacLag a(plain, 5), b(shaped, 5);
  Batch batch = RandomBatch(8, 4, -2.0f, 1);
  batch.teacher_logp[0] = -50.0f;  // floored at -10
  const torch::Tensor diff = b.RewardTarget(batch) - a.RewardTarget(batch);
  const torch::Tensor expected = b.beta() * batch.teacher_logp.clamp_min(-10.0);
  EXPECT_TRUE(torch::allclose(diff, expected, 1e-5, 1e-5)) << diff << expected;
  EXPECT_LE(diff.max().item<double>(), 0.0) << "log pi_T <= 0: the shaping never raises a target";
  EXPECT_TRUE(torch::equal(a.CostTarget(batch), b.CostTarget(batch))) << "no shaping in the cost target";
}

TEST(SratrlUpdateTest, WithoutTeacherRowsAndWithZeroShapingTheUpdateIsSacLagBitForBit) {
  SacLagConfig full = testing::TinySacLagConfig(kObsDim);
  full.value_shaping = true;
  full.compat_weighting = true;
  SacLag a(testing::TinySacLagConfig(kObsDim), 9), b(full, 9);
  for (std::uint64_t k = 0; k < 5; ++k) {
    const Batch batch = RandomBatch(16, 0, 0.0f, 100 + k);  // log pi_T = 0: beta * 0 adds exactly nothing
    const UpdateMetrics ma = a.Update(batch), mb = b.Update(batch);
    EXPECT_EQ(ma.loss_q, mb.loss_q);
    EXPECT_EQ(ma.loss_pi, mb.loss_pi);
  }
  const auto pa = a.actor()->parameters(), pb = b.actor()->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
}

TEST(SratrlUpdateTest, TeacherRowsAreDownWeightedWhereTheStudentDisagrees) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.compat_weighting = true;
  SacLag sac(c, 3);
  // The teacher was certain (log pi_T = 0) of actions a near-uniform student gives ~0.2: rho = 0.2.
  const UpdateMetrics m = sac.Update(RandomBatch(32, 16, 0.0f, 7));
  EXPECT_EQ(m.teacher_share, 0.5);
  EXPECT_GT(m.rho_teacher, 0.1);
  EXPECT_LT(m.rho_teacher, 0.35);
}

TEST(SratrlUpdateTest, RhoIsThatOfTheStudentBeforeItsUpdateExactly) {
  // The update takes the student's log pi for rho from the actor's own training pass: it must be bit for bit the
  // student's separate forward before any of the step's updates.
  for (const Precision precision : {Precision::kFp32, Precision::kBf16}) {
    SacLagConfig c = testing::TinySacLagConfig(kObsDim);
    c.compat_weighting = true;
    c.precision = precision;
    SacLag sac(c, 4);
    for (int k = 0; k < 5; ++k) {
      const Batch b = RandomBatch(32, 20, -0.5f, 30 + k);
      torch::Tensor expected;
      {
        torch::NoGradGuard no_grad;
        const torch::Tensor logp = torch::log_softmax(sac.actor()->forward(b.obs), -1);
        const torch::Tensor rho = CompatibilityWeights(logp.gather(1, b.action.view({-1, 1})).squeeze(1), b.teacher_logp,
                                                       b.source, c.rho_min, c.rho_max);
        expected = (rho * b.source).sum() / b.source.sum();
      }
      EXPECT_EQ(sac.Update(b).rho_teacher, expected.item<double>()) << PrecisionName(precision) << " step " << k;
    }
  }
}

TEST(SratrlUpdateTest, RhoWeightsTheRewardCriticsTheCostCriticAndTheActorLoss) {
  // Every row a teacher row with log pi_T = 3 (> log 1, so exp(log pi_S - 3) < e^-3 and rho clips at rho_min = 0.1):
  // each rho-weighted loss is exactly 0.1 times its unweighted value. The critics do not move (lr 0), so the actor
  // sees the same critics with and without CW. Deleting `rho *` from a loss breaks its line.
  SacLagConfig plain = testing::TinySacLagConfig(kObsDim);
  plain.lr_critic = plain.lr_cost_critic = 0.0;
  SacLagConfig weighted = plain;
  weighted.compat_weighting = true;
  SacLagConfig reward_only = weighted;
  reward_only.rho_on_cost_critic = false;
  SacLag a(plain, 21), b(weighted, 21), c(reward_only, 21);
  const Batch batch = RandomBatch(32, 32, 3.0f, 5);
  const UpdateMetrics ma = a.Update(batch), mb = b.Update(batch), mc = c.Update(batch);
  EXPECT_NEAR(mb.rho_teacher, 0.1, 1e-7);
  EXPECT_NEAR(mb.loss_q, 0.1 * ma.loss_q, 1e-6 * ma.loss_q) << "reward critics";
  EXPECT_NEAR(mb.loss_qc, 0.1 * ma.loss_qc, 1e-6 * ma.loss_qc) << "cost critic (the paper's Algorithm 1)";
  EXPECT_NEAR(mb.loss_pi, 0.1 * ma.loss_pi, 1e-6 * std::abs(ma.loss_pi)) << "actor";
  EXPECT_EQ(mc.loss_qc, ma.loss_qc) << "rho_on_cost_critic = false leaves the cost critic unweighted";
  EXPECT_NEAR(mc.loss_q, mb.loss_q, 1e-12);
}

TEST(SratrlUpdateTest, StudentRowsEstimateAveragesTheCostToGoOverStudentRowsOnly) {
  SacLagConfig all = testing::TinySacLagConfig(kObsDim);
  all.lr_actor = 0.0;  // J_c uses the actor before its step: keep it still so that it can be recomputed below
  SacLagConfig student = all;
  student.student_rows_estimate = true;
  SacLag a(all, 8), b(student, 8);
  Batch batch = RandomBatch(16, 8, -1.0f, 3);
  batch.obs.slice(0, 0, 8).fill_(5.0f);  // teacher rows in a different part of the state space
  const UpdateMetrics ma = a.Update(batch), mb = b.Update(batch);
  // Identical learners and batch: the same critics, so J_c differs only by the rows averaged.
  Batch students_only = batch;
  students_only.obs = batch.obs.slice(0, 8, 16);
  torch::NoGradGuard no_grad;
  const torch::Tensor p = b.Probabilities(students_only.obs);
  const torch::Tensor expected = (p * b.qc()->forward(students_only.obs)).sum(-1).mean();
  EXPECT_NEAR(mb.cost_estimate, expected.item<double>(), 1e-5);
  EXPECT_GT(std::abs(ma.cost_estimate - mb.cost_estimate), 1e-4) << "all rows give another estimate";
}

TEST(EgpoUpdateTest, ConservativeTermRaisesTheExecutedActionAndLowersTheProposal) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.alpha_cql = 3.0;
  c.lagrange_mode = LagrangeMode::kExternal;
  SacLag sac(c, 2);
  Batch b = RandomBatch(64, 64, 0.0f, 11);
  b.action.fill_(0);    // executed: the teacher's a_T
  b.proposal.fill_(3);  // proposed and rejected: a_S
  b.reward.zero_();
  b.terminal.fill_(1.0f);
  auto gap = [&] {
    torch::NoGradGuard no_grad;
    const torch::Tensor q = sac.q1()->forward(b.obs);
    return (q.select(1, 0) - q.select(1, 3)).mean().item<double>();
  };
  const double before = gap();
  for (int k = 0; k < 20; ++k) sac.Update(b);
  EXPECT_GT(gap(), before + 0.1);
}

// --- the training loop with a teacher --------------------------------------------------------------------------

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sratrl_teacher_methods_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 8;
  return e;
}

TrainConfig Tiny(const std::string& algo, const std::string& teacher, std::int64_t total) {
  return testing::TinyTraining(total, 4, MethodNamed(algo).id, teacher);
}

class TeacherRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One teacher per test process: ctest -j runs the tests of this file as parallel processes.
    teacher_dir_ = TempDir("teacher_" + std::to_string(::getpid()));
    OffPolicyTrainer t(TinyEnv(), Tiny("sac-lag", "", 200), teacher_dir_);
    t.Run(false);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(teacher_dir_); }  // per-process: never reused
  static std::string teacher_dir_;
};
std::string TeacherRunTest::teacher_dir_;

struct EpisodeLine {
  double steps, teacher_steps, first_teacher;
};

std::vector<EpisodeLine> ReadEpisodes(const std::string& dir) {
  std::istringstream in(ReadFile(dir + "/episodes.csv"));
  std::string line;
  std::getline(in, line);  // header
  std::vector<EpisodeLine> out;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) v.push_back(std::stod(cell));
    out.push_back({v.at(5), v.at(7), v.at(8)});
  }
  return out;
}

TEST_F(TeacherRunTest, SratrlTeacherActsFromTheTriggerToTheEpisodeEndAndNeverAtTheFirstStep) {
  const std::string dir = TempDir("sratrl_latch");
  TrainConfig c = Tiny("sratrl", teacher_dir_, 300);
  c.sratrl.ci = false;
  c.sratrl.tau_fixed = 0.0;  // any positive cost triggers: many takeovers
  OffPolicyTrainer t(TinyEnv(), c, dir);
  t.Run(false);
  int intervened = 0;
  for (const EpisodeLine& e : ReadEpisodes(dir)) {
    if (e.teacher_steps == 0) continue;
    ++intervened;
    EXPECT_GE(e.first_teacher, 1) << "no trigger at the first step";
    EXPECT_EQ(e.teacher_steps, e.steps - e.first_teacher) << "latched until the episode ends";
  }
  EXPECT_GT(intervened, 0);
  EXPECT_GT(t.rows().back().intervention_rate, 0.0);
  EXPECT_GT(t.rows().back().teacher_share, 0.0) << "teacher rows reach the minibatches";
  EXPECT_EQ(t.rows().back().threshold, 0.0) << "w/o CI: tau stays fixed";
}

TEST_F(TeacherRunTest, SratrlEtaIsHeldThroughAnEpochAtThePreviousEpochsInterventionRate) {
  const std::string dir = TempDir("sratrl_eta");
  TrainConfig c = Tiny("sratrl", teacher_dir_, 300);
  c.sratrl.tau0 = 0.0;
  c.sratrl.ci = true;
  OffPolicyTrainer t(TinyEnv(), c, dir);
  t.Run(false);
  ASSERT_GE(t.rows().size(), 3u);
  // W = 1: eta in epoch e (the mean over its update phases) is exactly epoch e-1's intervention rate.
  for (std::size_t e = 1; e < t.rows().size(); ++e) {
    EXPECT_DOUBLE_EQ(t.rows()[e].eta, t.rows()[e - 1].intervention_rate) << "epoch " << e + 1;
  }
}

TEST_F(TeacherRunTest, SratrlThresholdMovesOnlyAtEpochEndsAndNeverReleasesAtMax) {
  const std::string dir = TempDir("sratrl_tau");
  TrainConfig c = Tiny("sratrl", teacher_dir_, 300);
  c.sratrl.tau0 = 1.0;  // tau_max: no cost in [0, 1] can trigger
  OffPolicyTrainer t(TinyEnv(), c, dir);
  t.Run(false);
  for (const EpochRow& r : t.rows()) {
    EXPECT_EQ(r.intervention_rate, 0.0);
    EXPECT_EQ(r.threshold, 1.0) << "r < r*: tau rises, clipped to tau_max";
    EXPECT_EQ(r.teacher_share, 0.0);
  }
}

TEST_F(TeacherRunTest, RecordedTrainingEpisodesShowTheLatchedTakeoverStepByStep) {
  const std::string dir = TempDir("sratrl_record");
  TrainConfig c = Tiny("sratrl", teacher_dir_, 300);
  c.sratrl.ci = false;
  c.sratrl.tau_fixed = 0.0;  // any positive cost triggers
  c.record_every_epochs = 2;
  OffPolicyTrainer t(TinyEnv(), c, dir);
  t.Run(false);
  EXPECT_TRUE(std::filesystem::exists(dir + "/train_episodes/epoch_1.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/train_episodes/epoch_2.json")) << "every 2nd epoch only";
  int teacher_steps = 0;
  for (const int epoch : {1, 3}) {
    const std::string path = dir + "/train_episodes/epoch_" + std::to_string(epoch) + ".json";
    const env::RecordedEpisode ep = env::ParseEpisodeJson(ReadFile(path), path);
    ASSERT_GE(ep.steps.size(), 2u);
    EXPECT_TRUE(ep.steps.front().driver.empty()) << "the reset state has no driver";
    // The latch: student steps, then teacher steps to the end, switching after the first step with a cost > 0.
    bool teacher = false;
    double c_prev = 0;
    for (std::size_t k = 1; k < ep.steps.size(); ++k) {
      if (c_prev > 0) teacher = true;
      EXPECT_EQ(ep.steps[k].driver, teacher ? "teacher" : "student") << path << " step " << k;
      teacher_steps += teacher ? 1 : 0;
      c_prev = ep.steps[k].cost;
    }
  }
  EXPECT_GT(teacher_steps, 0) << "the recordings should contain a takeover";
}

void ExpectResumeEqual(const std::string& algo, const std::string& teacher) {
  const std::string full_dir = TempDir(algo + "_full"), part_dir = TempDir(algo + "_part");
  auto config = [&](std::int64_t steps) {
    TrainConfig c = Tiny(algo, teacher, steps);
    c.record_every_epochs = 1;
    return c;
  };
  OffPolicyTrainer full(TinyEnv(), config(300), full_dir);
  full.Run(false);
  {
    OffPolicyTrainer first(TinyEnv(), config(200), part_dir);
    first.Run(false);
  }
  OffPolicyTrainer resumed(TinyEnv(), config(300), part_dir);
  resumed.Run(true);
  EXPECT_EQ(ReadFile(full_dir + "/metrics.csv"), ReadFile(part_dir + "/metrics.csv")) << algo;
  EXPECT_EQ(ReadFile(full_dir + "/episodes.csv"), ReadFile(part_dir + "/episodes.csv")) << algo;
  for (const int epoch : {1, 2, 3}) {
    const std::string name = "/train_episodes/epoch_" + std::to_string(epoch) + ".json";
    EXPECT_EQ(ReadFile(full_dir + name), ReadFile(part_dir + name)) << algo << name;
  }
  const auto a = full.learner().actor()->parameters(), b = resumed.learner().actor()->parameters();
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << algo << " tensor " << i;
}

TEST_F(TeacherRunTest, SratrlResumedRunEqualsTheUninterruptedRun) { ExpectResumeEqual("sratrl", teacher_dir_); }
TEST_F(TeacherRunTest, EgpoResumedRunEqualsTheUninterruptedRun) { ExpectResumeEqual("egpo", teacher_dir_); }

TEST_F(TeacherRunTest, EgpoLogsTakeoversAndItsMultiplierComesFromThePid) {
  const std::string dir = TempDir("egpo");
  TrainConfig c = Tiny("egpo", teacher_dir_, 200);
  c.egpo.epsilon = 0.19;  // just below uniform: a young teacher still rejects some proposals
  OffPolicyTrainer t(TinyEnv(), c, dir);
  t.Run(false);
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/train.json"));
  EXPECT_EQ(j.at("lagrange_mode"), "external");
  double takeovers = 0;
  for (const EpochRow& r : t.rows()) takeovers += r.takeovers_per_episode;
  EXPECT_GT(takeovers, 0.0);
  EXPECT_GT(t.rows().back().multiplier, 0.0);
}

TEST_F(TeacherRunTest, FineTuningStartsFromTheTeachersNetworksAndLeavesTheTeacherUnchanged) {
  const std::unique_ptr<SacLag> teacher = LoadLearner(teacher_dir_);
  TrainConfig c = Tiny("ft", teacher_dir_, 100);
  OffPolicyTrainer t(TinyEnv(), c, TempDir("ft"));
  SacLag& student = t.learner();
  auto equal = [](Mlp& x, Mlp& y) {
    const auto px = x->parameters(), py = y->parameters();
    for (std::size_t i = 0; i < px.size(); ++i) {
      if (!torch::equal(px[i], py[i])) return false;
    }
    return true;
  };
  EXPECT_TRUE(equal(student.actor(), teacher->actor()));
  EXPECT_TRUE(equal(student.q1(), teacher->q1()));
  EXPECT_TRUE(equal(student.q2(), teacher->q2()));
  EXPECT_TRUE(equal(student.qc(), teacher->qc()));
  EXPECT_TRUE(equal(student.q1_target(), teacher->q1())) << "targets = the teacher's online critics";
  EXPECT_EQ(student.alpha(), teacher->alpha());
  EXPECT_NEAR(student.beta(), std::log(2.0), 1e-12) << "the multiplier is reset (zeta = 0)";
  const torch::Tensor obs = torch::randn({6, student.config().obs_dim});
  EXPECT_TRUE(torch::equal(student.Probabilities(obs), teacher->Probabilities(obs)));
  t.Run(false);
  const std::unique_ptr<SacLag> again = LoadLearner(teacher_dir_);
  EXPECT_TRUE(equal(again->actor(), teacher->actor())) << "training the student never touches the teacher's run";
  EXPECT_FALSE(equal(student.actor(), teacher->actor())) << "the student did train";
}

TEST(FineTuningFromSacTest, APlainSacTeacherGivesActorAndRewardCriticsButNotItsCostCritic) {
  // The paper's teacher is SAC (no cost critic): FT takes its actor and reward critics, and keeps the cost critic
  // a fresh student of its seed would have (issue #28).
  const std::string sac_dir = TempDir("sac_teacher_" + std::to_string(::getpid()));
  {
    OffPolicyTrainer t(TinyEnv(), Tiny("sac", "", 100), sac_dir);
    t.Run(false);
  }
  const std::unique_ptr<SacLag> teacher = LoadLearner(sac_dir);
  EXPECT_FALSE(teacher->config().use_cost);
  TrainConfig c = Tiny("ft", sac_dir, 100);
  c.seed = 9;
  OffPolicyTrainer ft(TinyEnv(), c, TempDir("ft_from_sac"));
  TrainConfig fresh_config = Tiny("sac-lag", "", 100);
  fresh_config.seed = 9;
  OffPolicyTrainer fresh(TinyEnv(), fresh_config, TempDir("fresh_student"));
  auto equal = [](Mlp& x, Mlp& y) {
    const auto px = x->parameters(), py = y->parameters();
    for (std::size_t i = 0; i < px.size(); ++i) {
      if (!torch::equal(px[i], py[i])) return false;
    }
    return true;
  };
  EXPECT_TRUE(equal(ft.learner().actor(), teacher->actor()));
  EXPECT_TRUE(equal(ft.learner().q1(), teacher->q1()));
  EXPECT_FALSE(equal(ft.learner().qc(), teacher->qc())) << "the teacher's cost critic was never trained";
  EXPECT_TRUE(equal(ft.learner().qc(), fresh.learner().qc())) << "the student's own fresh cost critic";
  std::filesystem::remove_all(sac_dir);
}

TEST_F(TeacherRunTest, FineTuningFromATeacherOfAnotherShapeIsAnInputErrorNamingBoth) {
  TrainConfig wider = Tiny("ft", teacher_dir_, 100);
  wider.sac.hidden = {32, 16};  // the teacher has [16, 16]
  try {
    OffPolicyTrainer t(TinyEnv(), wider, TempDir("ft_wider"));
    ADD_FAILURE() << "a teacher of other hidden sizes was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[16, 16]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[32, 16]"), std::string::npos) << e.what();
  }
  env::EnvConfig more_cars = TinyEnv();
  more_cars.observation_vehicles += 2;
  EXPECT_THROW(OffPolicyTrainer(more_cars, Tiny("ft", teacher_dir_, 100), TempDir("ft_obs")), InputError);
}

TEST_F(TeacherRunTest, TeacherMethodsWithoutTeacherAreInputErrors) {
  EXPECT_THROW(OffPolicyTrainer(TinyEnv(), Tiny("sratrl", "", 100), TempDir("none")), InputError);
  EXPECT_THROW(OffPolicyTrainer(TinyEnv(), Tiny("egpo", TempDir("missing"), 100), TempDir("none2")), InputError);
}

}  // namespace
}  // namespace sratrl::rl
