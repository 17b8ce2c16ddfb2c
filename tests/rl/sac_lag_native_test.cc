// The native engine's gradient step (sac_lag_native.cc) against the LibTorch reference (SacLag::Update) from the
// same weights on the same batches: every loss and metric of the step and the clipped gradient of every network
// (actor, both reward critics, cost critic), step after step, for each configuration that switches a term on, so
// that a term the native step dropped or mis-signed fails its configuration.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "../support/checkpoint_copy.h"
#include "sratrl/core/check.h"
#include "sratrl/rl/sac_lag.h"

namespace sratrl::rl {
namespace {

constexpr std::int64_t kObs = 12, kActions = 5, kRows = 64;

// A batch in which every column matters: teacher rows (source) with their log pi_T, first-step rows (time 0),
// the last step before the time limit, terminals, costs, the student's proposals.
Batch RandomBatch(std::uint64_t seed) {
  torch::manual_seed(seed);
  Batch b;
  b.obs = torch::randn({kRows, kObs});
  b.next_obs = torch::randn({kRows, kObs});
  b.action = torch::randint(kActions, {kRows}, torch::kInt64);
  b.proposal = torch::randint(kActions, {kRows}, torch::kInt64);
  b.reward = torch::rand({kRows}) * 1.4 - 0.4;
  b.cost = (torch::rand({kRows}) < 0.3).to(torch::kFloat32) * torch::rand({kRows});
  b.terminal = (torch::rand({kRows}) < 0.1).to(torch::kFloat32);
  b.time = torch::randint(30, {kRows}).to(torch::kFloat32) / 30;
  b.source = (torch::rand({kRows}) < 0.4).to(torch::kFloat32);
  b.teacher_logp = -3 * torch::rand({kRows}) - (torch::rand({kRows}) < 0.05).to(torch::kFloat32) * 20;
  b.time.masked_fill_(b.source > 0.5, 0.3f);  // teacher rows never start an episode
  return b;
}

SacLagConfig BaseConfig() {
  SacLagConfig c;
  c.obs_dim = kObs;
  c.num_actions = kActions;
  c.hidden = {48, 40};
  c.lr_actor = c.lr_critic = c.lr_cost_critic = 1e-3;
  c.lr_alpha = 1e-2;
  c.cost_limit = 0.5;
  return c;
}

struct Variant {
  std::string name;
  std::function<void(SacLagConfig&)> set;
};

double RelativeError(const torch::Tensor& a, const torch::Tensor& reference) {
  const double scale = reference.abs().max().item<double>();
  return (a - reference).abs().max().item<double>() / std::max(scale, 1e-30);
}

void ExpectNear(double native, double reference, double tolerance, const char* what) {
  EXPECT_NEAR(native, reference, tolerance * std::max(1.0, std::abs(reference))) << what;
}

// Every metric of a step.
constexpr std::pair<const char*, double UpdateMetrics::*> kMetrics[] = {
    {"loss_q", &UpdateMetrics::loss_q},
    {"loss_qc", &UpdateMetrics::loss_qc},
    {"loss_pi", &UpdateMetrics::loss_pi},
    {"loss_alpha", &UpdateMetrics::loss_alpha},
    {"loss_zeta", &UpdateMetrics::loss_zeta},
    {"entropy", &UpdateMetrics::entropy},
    {"cost_estimate", &UpdateMetrics::cost_estimate},
    {"q_mean", &UpdateMetrics::q_mean},
    {"alpha", &UpdateMetrics::alpha},
    {"beta", &UpdateMetrics::beta},
    {"shaping", &UpdateMetrics::shaping},
    {"rho_teacher", &UpdateMetrics::rho_teacher},
    {"teacher_share", &UpdateMetrics::teacher_share}};

class NativeStepTest : public ::testing::TestWithParam<Variant> {};

// fp32: the two engines add the same terms in another order (oneDNN's products, loops over the batch against
// LibTorch's vectorised reductions): about 1e-7 per value. The bound, 1e-4 of a gradient buffer's scale and of a
// metric, leaves room for that through three steps of Adam and the critics' updates between.
TEST_P(NativeStepTest, LossesMetricsAndGradientsMatchTheReferenceStepAfterStep) {
  SacLagConfig c = BaseConfig();
  GetParam().set(c);
  SacLag reference(c, 5);
  c.engine = Engine::kNative;
  SacLag native(c, 5);
  const double tolerance = c.precision == Precision::kBf16 ? 3e-2 : 1e-4;
  for (int step = 0; step < 3; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    const Batch b = RandomBatch(100 + static_cast<std::uint64_t>(step));
    const UpdateMetrics r = reference.Update(b), n = native.Update(b);
    for (const auto& [name, field] : kMetrics) ExpectNear(n.*field, r.*field, tolerance, name);
    const std::vector<torch::Tensor> gr = reference.Gradients(), gn = native.Gradients();
    const char* names[] = {"actor", "q1", "q2", "qc"};
    for (std::size_t k = 0; k < gr.size(); ++k) {
      if (k == 3 && !c.use_cost) continue;
      EXPECT_GT(gr[k].abs().max().item<double>(), 0.0) << names[k] << ": no gradient to compare";
      EXPECT_LT(RelativeError(gn[k], gr[k]), tolerance) << names[k] << " gradient";
    }
  }
  EXPECT_LT(RelativeError(native.actor()->parameters()[0], reference.actor()->parameters()[0]), tolerance);
}

INSTANTIATE_TEST_SUITE_P(Terms, NativeStepTest,
                         ::testing::Values(Variant{"SacLagEpisodicCost", [](SacLagConfig&) {}},
                                           Variant{"PlainSac", [](SacLagConfig& c) { c.use_cost = false; }},
                                           Variant{"BootstrappedCostOnStudentRows",
                                                   [](SacLagConfig& c) {
                                                     c.episodic_cost = false;
                                                     c.student_rows_estimate = true;
                                                   }},
                                           Variant{"SratrlShapingAndRho",
                                                   [](SacLagConfig& c) {
                                                     c.value_shaping = c.compat_weighting = true;
                                                     c.rho_min = 0.05;
                                                   }},
                                           Variant{"SratrlRhoOnRewardCriticsOnly",
                                                   [](SacLagConfig& c) {
                                                     c.compat_weighting = true;
                                                     c.rho_on_cost_critic = false;
                                                   }},
                                           Variant{"EgpoConservativeTerm", [](SacLagConfig& c) { c.alpha_cql = 0.5; }},
                                           Variant{"ClippedTargetsNormalisedActor",
                                                   [](SacLagConfig& c) {
                                                     c.clip_targets = true;
                                                     c.reward_max =
                                                         0.2;  // the batch's rewards reach 1: some targets are clipped
                                                     c.cost_max = 0.1;
                                                     c.normalize_actor = true;
                                                     c.init_zeta = 1.0;
                                                   }},
                                           Variant{"NoLayerNormThreeLayers",
                                                   [](SacLagConfig& c) {
                                                     c.critic_layer_norm = false;
                                                     c.hidden = {32, 24, 16};
                                                   }},
                                           Variant{"Bf16HiddenProducts",
                                                   [](SacLagConfig& c) { c.precision = Precision::kBf16; }}),
                         [](const auto& p) { return p.param.name; });

// Same seed, same bits; and a step after Save/Load is the step the uninterrupted learner takes (the engine keeps no
// state of its own between steps: its plans hold the last pass's activations only). On one thread, as training
// runs (--torch-threads 1): with more, oneDNN's LayerNorm backward sums its parameters' gradients across threads in
// an order that varies run to run (seen: 1 ULP in ~4 % of them).
TEST(NativeStepTest, SameSeedSameBitsAndASavedLearnerStepsOnIdentically) {
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);
  SacLagConfig c = BaseConfig();
  c.value_shaping = c.compat_weighting = true;
  c.engine = Engine::kNative;
  SacLag a(c, 7), b(c, 7);
  for (int step = 0; step < 3; ++step) {
    const Batch batch = RandomBatch(200 + static_cast<std::uint64_t>(step));
    a.Update(batch);
    b.Update(batch);
  }
  const auto same = [](SacLag& x, SacLag& y) {
    for (const auto& pair : {std::pair<Mlp*, Mlp*>{&x.actor(), &y.actor()}, {&x.q1(), &y.q1()}, {&x.qc(), &y.qc()}}) {
      const auto px = (*pair.first)->parameters(), py = (*pair.second)->parameters();
      for (std::size_t k = 0; k < px.size(); ++k) {
        if (!torch::equal(px[k], py[k])) return false;
      }
    }
    return x.alpha() == y.alpha() && x.beta() == y.beta();
  };
  EXPECT_TRUE(same(a, b));
  SacLag resumed(c, 99);
  testing::CopyThroughCheckpoint(a, resumed);
  for (int step = 3; step < 5; ++step) {
    const Batch batch = RandomBatch(200 + static_cast<std::uint64_t>(step));
    a.Update(batch);
    resumed.Update(batch);
  }
  EXPECT_TRUE(same(a, resumed));
  torch::set_num_threads(threads);
}

TEST(EngineNameTest, NamesRoundTripAndAnUnknownOneIsAnInputError) {
  for (const Engine e : {Engine::kTorch, Engine::kNative}) EXPECT_EQ(ParseEngine(EngineName(e)), e);
  EXPECT_THROW((void)ParseEngine("eager"), InputError);
}

}  // namespace
}  // namespace sratrl::rl
