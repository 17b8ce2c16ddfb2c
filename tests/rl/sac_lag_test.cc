// Discrete SAC / SAC-Lag properties (algorithms-spec §7.1-7.2) on tiny problems.
#include "sratrl/rl/sac_lag.h"

#include <gtest/gtest.h>

#include <cmath>

#include "../support/checkpoint_copy.h"
#include "../support/tiny_training.h"

namespace sratrl::rl {
namespace {

constexpr std::int64_t kObsDim = 4;

// One-step bandit: a constant observation, reward 1 for action 2 only, every step terminal.
ReplayBuffer BanditBuffer(double cost_value, bool terminal = true) {
  ReplayBuffer buffer(1000, kObsDim);
  const float obs[kObsDim] = {0.5f, -0.25f, 1.0f, 0.0f};
  Pcg64 rng(5);
  for (int k = 0; k < 1000; ++k) {
    const auto a = rng.Integers(5);
    buffer.Add({.obs = obs, .action = a, .reward = a == 2 ? 1.0 : 0.0, .cost = cost_value, .next_obs = obs, .terminal = terminal});
  }
  return buffer;
}

torch::Tensor BanditObs() { return torch::tensor({0.5f, -0.25f, 1.0f, 0.0f}).view({1, kObsDim}); }

void ExpectBanditLearned(Precision precision) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.precision = precision;
  c.use_cost = false;
  c.target_entropy_scale = 0.3;  // the temperature settles where the entropy is 0.3 ln 5 = 0.48 nats
  c.lr_alpha = 1e-2;             // ... quickly: at alpha = 1 the soft optimum is p(2) = e / (e + 4) = 0.40 only
  SacLag sac(c, 1);
  const ReplayBuffer buffer = BanditBuffer(0.0);
  Pcg64 rng(2);
  for (int k = 0; k < 600; ++k) sac.Update(buffer.Sample(64, rng));
  const torch::Tensor p = sac.Probabilities(BanditObs())[0];
  EXPECT_LT(sac.alpha(), 0.5);
  // 0.48 nats with the rest spread evenly means p(2) of about 0.87; a uniform policy has 0.2.
  EXPECT_GT(p[2].item<double>(), 0.6) << p;
  EXPECT_EQ(p.argmax().item<std::int64_t>(), 2);
  const float obs[kObsDim] = {0.5f, -0.25f, 1.0f, 0.0f};
  EXPECT_EQ(sac.Act(obs, /*greedy=*/true), 2);
}

TEST(DiscreteSacTest, BanditRaisesTheProbabilityOfTheRewardedAction) { ExpectBanditLearned(Precision::kFp32); }

TEST(DiscreteSacTest, BanditIsLearnedWithBf16HiddenProducts) { ExpectBanditLearned(Precision::kBf16); }

TEST(DiscreteSacTest, TemperatureFallsAboveTargetEntropyAndRisesBelow) {
  const ReplayBuffer buffer = BanditBuffer(0.0);
  Pcg64 rng(3);
  const Batch batch = buffer.Sample(64, rng);
  {
    SacLagConfig c = testing::TinySacLagConfig(kObsDim);
    c.target_entropy_scale = 0.5;  // a fresh, near-uniform policy is far above 0.5 ln 5
    SacLag sac(c, 1);
    const UpdateMetrics m = sac.Update(batch);
    EXPECT_GT(m.entropy, c.target_entropy_scale * std::log(5.0));
    EXPECT_LT(sac.alpha(), 1.0);
  }
  {
    SacLagConfig c = testing::TinySacLagConfig(kObsDim);
    c.target_entropy_scale = 1.0;  // ln 5: the maximum, any policy is at or below it
    SacLag sac(c, 1);
    sac.Update(batch);
    EXPECT_GT(sac.alpha(), 1.0);
  }
}

TEST(SacLagTest, MultiplierRisesAboveTheBudgetFallsBelowAndStaysPositive) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.cost_limit = 0.1;  // b = (0.1 / 30) / (1 - 0.99) = 0.33
  SacLag sac(c, 4);
  Pcg64 rng(6);
  // Every step costs 1 and ends the episode: Q_c -> 1 > b, so beta must grow.
  const ReplayBuffer costly = BanditBuffer(1.0);
  for (int k = 0; k < 150; ++k) sac.Update(costly.Sample(64, rng));
  const double high = sac.beta();
  EXPECT_GT(high, std::log(2.0)) << "beta_0 = softplus(0) = ln 2";
  const UpdateMetrics m = sac.Update(costly.Sample(64, rng));
  EXPECT_GT(m.cost_estimate, c.QBudget());
  // No cost any more: Q_c -> 0 < b, beta must fall, and it never reaches 0.
  const ReplayBuffer free_road = BanditBuffer(0.0);
  for (int k = 0; k < 300; ++k) sac.Update(free_road.Sample(64, rng));
  EXPECT_LT(sac.beta(), high);
  EXPECT_GT(sac.beta(), 0.0);
}

TEST(SacLagTest, EachOptimiserMovesOnlyItsOwnNetwork) {
  // Only the cost critic learns: the reward critics, their targets and the actor must not change by a bit (the
  // networks live in separate flat buffers; an overlap would leak one network's steps into another).
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.lr_actor = c.lr_critic = 0.0;
  c.lr_cost_critic = 1e-2;
  SacLag sac(c, 4);
  auto snapshot = [](Mlp& m) {
    std::vector<torch::Tensor> v;
    for (const auto& p : m->parameters()) v.push_back(p.detach().clone());
    return v;
  };
  const auto q1 = snapshot(sac.q1()), q1t = snapshot(sac.q1_target()), actor = snapshot(sac.actor()),
             qc = snapshot(sac.qc());
  const ReplayBuffer buffer = BanditBuffer(1.0, false);
  Pcg64 rng(3);
  for (int k = 0; k < 20; ++k) sac.Update(buffer.Sample(32, rng));
  auto same = [](const std::vector<torch::Tensor>& a, Mlp& m) {
    const auto b = m->parameters();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!torch::equal(a[i], b[i])) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(q1, sac.q1()));
  EXPECT_TRUE(same(actor, sac.actor()));
  EXPECT_FALSE(same(qc, sac.qc())) << "the cost critic did learn";
  // Targets move toward unchanged online critics: polyak of equal tensors is the identity up to rounding.
  const auto t = sac.q1_target()->parameters();
  for (std::size_t i = 0; i < q1t.size(); ++i) EXPECT_TRUE(torch::allclose(q1t[i], t[i], 1e-6, 1e-7)) << i;
}

TEST(SacLagTest, LayerNormCriticsAreInvariantToTheScaleOfTheirFirstLayerAndTheActorIsNot) {
  // LayerNorm after each hidden Linear: scaling the first layer's weights and bias by 7 leaves the critic's output
  // unchanged (LN(7 z) = LN(z) up to its epsilon); without it (or in the actor, which has none) the output moves.
  auto scaled_output_gap = [](Mlp& net) {
    const torch::Tensor x = torch::randn({8, kObsDim});
    const torch::Tensor before = net->forward(x).detach();
    {
      torch::NoGradGuard no_grad;
      const auto p = net->parameters();  // weight and bias of the first Linear come first
      p[0].mul_(7.0);
      p[1].mul_(7.0);
    }
    return (net->forward(x) - before).abs().max().item<double>();
  };
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  ASSERT_TRUE(c.critic_layer_norm) << "the default";
  SacLag with(c, 5);
  EXPECT_LT(scaled_output_gap(with.q1()), 1e-4);
  EXPECT_LT(scaled_output_gap(with.qc()), 1e-4);
  EXPECT_GT(scaled_output_gap(with.actor()), 1e-2);
  c.critic_layer_norm = false;
  SacLag without(c, 5);
  EXPECT_GT(scaled_output_gap(without.q1()), 1e-2);
  EXPECT_EQ(without.q1()->parameters().size(), with.q1()->parameters().size() - 4) << "two LNs: weight and bias";
}

// The episodic cost critic (--cost-horizon episode): Q_c(s, t/T, a) of the rest of the episode, undiscounted.
SacLagConfig EpisodicConfig(std::int64_t horizon) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.episodic_cost = true;
  c.episode_steps = horizon;
  return c;
}

TEST(EpisodicCostTest, TargetIsTheCostPlusTheNextValueWithoutDiscountAndStopsAtTheTimeLimitAndAtTerminals) {
  SacLagConfig c = EpisodicConfig(30);
  c.cost_limit = 2.5;
  SacLag sac(c, 8);
  EXPECT_DOUBLE_EQ(sac.config().QBudget(), 2.5) << "b = d: Q_c at t = 0 is an episode cost";
  Batch b;
  b.obs = torch::randn({4, kObsDim});
  b.next_obs = torch::randn({4, kObsDim});
  b.action = torch::zeros({4}, torch::kInt64);
  b.reward = torch::zeros({4});
  b.cost = torch::tensor({0.25f, 0.5f, 1.0f, 0.75f});
  b.terminal = torch::tensor({0.0f, 0.0f, 0.0f, 1.0f});
  b.time = torch::tensor({0.0f, 28.0f / 30, 29.0f / 30, 3.0f / 30});  // row 2 is the last step before the limit
  b.teacher_logp = b.source = torch::zeros({4});
  b.proposal = torch::zeros({4}, torch::kInt64);
  const torch::Tensor next_time = b.time + 1.0 / 30;
  const torch::Tensor v_next =
      (sac.Probabilities(b.next_obs) * sac.qc()->forward(torch::cat({b.next_obs, next_time.unsqueeze(1)}, 1))).sum(-1);
  const torch::Tensor yc = sac.CostTarget(b);  // the target critic equals the online one before any update
  EXPECT_NEAR(yc[0].item<double>(), 0.25 + v_next[0].item<double>(), 1e-6) << "no discount";
  EXPECT_NEAR(yc[1].item<double>(), 0.5 + v_next[1].item<double>(), 1e-6);
  EXPECT_DOUBLE_EQ(yc[2].item<double>(), 1.0) << "no bootstrap from the last step before the time limit";
  EXPECT_DOUBLE_EQ(yc[3].item<double>(), 0.75) << "no bootstrap after a terminal step";
}

TEST(EpisodicCostTest, EstimateIsTheMeanOverFirstStepRowsAndABatchWithoutThemHoldsTheMultiplier) {
  SacLagConfig c = EpisodicConfig(30);
  c.lr_actor = c.lr_critic = c.lr_cost_critic = c.lr_alpha = 0.0;  // the networks stay as they are
  SacLag sac(c, 9);
  Batch b;
  b.obs = torch::randn({5, kObsDim});
  b.next_obs = torch::randn({5, kObsDim});
  b.action = torch::zeros({5}, torch::kInt64);
  b.reward = b.cost = b.terminal = b.teacher_logp = b.source = torch::zeros({5});
  b.proposal = torch::zeros({5}, torch::kInt64);
  b.time = torch::tensor({0.0f, 5.0f / 30, 0.0f, 12.0f / 30, 20.0f / 30});
  const torch::Tensor v =
      (sac.Probabilities(b.obs) * sac.qc()->forward(torch::cat({b.obs, b.time.unsqueeze(1)}, 1))).sum(-1);
  const double expected = (v[0].item<double>() + v[2].item<double>()) / 2;  // rows 0 and 2 start their episodes
  const UpdateMetrics m = sac.Update(b);
  EXPECT_NEAR(m.cost_estimate, expected, 1e-6);
  const double beta = sac.beta();
  Batch later = b;
  later.time = torch::tensor({1.0f, 5.0f, 2.0f, 12.0f, 20.0f}) / 30;
  const UpdateMetrics held = sac.Update(later);
  EXPECT_EQ(sac.beta(), beta) << "no first-step rows: the multiplier holds";
  EXPECT_EQ(held.cost_estimate, m.cost_estimate) << "... and the last estimate is reported";
}

TEST(EpisodicCostTest, CostCriticLearnsTheRemainingEpisodeCostOfAThreeStepEpisode) {
  // Constant observation, T = 3, costs 1, 0, 1 at t = 0, 1, 2 whatever the action: Q_c(s, t/T) must reach 2, 1, 1.
  // Without the time input the three would be one value; without the stop at the limit t = 2 would bootstrap.
  SacLagConfig c = EpisodicConfig(3);
  c.lr_cost_critic = 3e-3;
  c.polyak = 0.05;
  SacLag sac(c, 10);
  ReplayBuffer buffer(300, kObsDim);
  const float obs[kObsDim] = {0.5f, -0.25f, 1.0f, 0.0f};
  Pcg64 rng(11);
  for (int k = 0; k < 300; ++k) {
    const int t = k % 3;
    buffer.Add({.obs = obs,
                .action = rng.Integers(5),
                .cost = t == 1 ? 0.0 : 1.0,
                .next_obs = obs,
                .time = static_cast<double>(t) / 3.0});
  }
  for (int k = 0; k < 800; ++k) sac.Update(buffer.Sample(64, rng));
  const float expected[3] = {2.0f, 1.0f, 1.0f};
  for (int t = 0; t < 3; ++t) {
    const torch::Tensor in = torch::cat({BanditObs(), torch::full({1, 1}, static_cast<double>(t) / 3.0)}, 1);
    const torch::Tensor q = sac.qc()->forward(in).detach()[0];
    for (int a = 0; a < 5; ++a) EXPECT_NEAR(q[a].item<double>(), expected[t], 0.15) << "t " << t << " action " << a;
  }
}

TEST(SacLagTest, ClippedTargetsStayInsideTheRangeOfTheTrueValues) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.clip_targets = true;
  c.reward_min = -1.0;
  c.reward_max = 1.0;
  SacLag sac(c, 3);
  // A batch whose rewards alone are far outside [r_min, r_max] / (1 - gamma) = [-100, 100 + alpha ln 5 * 100].
  ReplayBuffer buffer = BanditBuffer(5.0, false);
  Pcg64 rng(2);
  Batch b = buffer.Sample(32, rng);
  b.reward.fill_(1e4);
  b.cost.fill_(-50.0);
  const double hi = (1.0 + sac.alpha() * std::log(5.0)) * 100;
  EXPECT_NEAR(sac.RewardTarget(b).max().item<double>(), hi, 1e-3 * hi);
  EXPECT_EQ(sac.CostTarget(b).min().item<double>(), 0.0) << "a cost-to-go is never negative";
  b.reward.fill_(-1e4);
  b.cost.fill_(1e4);
  EXPECT_NEAR(sac.RewardTarget(b).min().item<double>(), -100.0, 1e-3);
  EXPECT_NEAR(sac.CostTarget(b).max().item<double>(), 100.0, 1e-3) << "c_max / (1 - gamma)";
  c.clip_targets = false;  // the option is off by default: the same batch passes through
  SacLag plain(c, 3);
  EXPECT_GT(plain.CostTarget(b).max().item<double>(), 1e3);
}

TEST(SacLagTest, TargetNetworksMoveByExactlyThePolyakRate) {
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  SacLag sac(c, 7);
  std::vector<torch::Tensor> target_before;
  for (const auto& p : sac.q1_target()->parameters()) target_before.push_back(p.detach().clone());
  Pcg64 rng(1);
  sac.Update(BanditBuffer(0.5).Sample(32, rng));
  const auto online = sac.q1()->parameters();
  const auto target = sac.q1_target()->parameters();
  for (std::size_t i = 0; i < target.size(); ++i) {
    const torch::Tensor expected = target_before[i] * (1 - c.polyak) + online[i].detach() * c.polyak;
    EXPECT_TRUE(torch::allclose(target[i], expected, 1e-6, 1e-7)) << "parameter " << i;
  }
}

TEST(SacLagTest, SameSeedSameBatchesGiveIdenticalLearners) {
  const SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  SacLag a(c, 11), b(c, 11), other(c, 12);
  const ReplayBuffer buffer = BanditBuffer(0.3, false);
  Pcg64 ra(9), rb(9);
  for (int k = 0; k < 20; ++k) {
    a.Update(buffer.Sample(32, ra));
    b.Update(buffer.Sample(32, rb));
  }
  const auto pa = a.actor()->parameters(), pb = b.actor()->parameters(), po = other.actor()->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
  EXPECT_FALSE(torch::equal(pa[0], po[0])) << "a different seed initialises differently";
}

TEST(SacLagTest, ParallelCriticsAreBitIdenticalToTheSerialOrder) {
  torch::set_num_threads(1);  // as `train` runs (a fixed thread count)
  SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  c.hidden = {64, 64};
  SacLagConfig parallel = c;
  parallel.parallel_critics = true;
  SacLag serial_learner(c, 13), parallel_learner(parallel, 13);
  const ReplayBuffer buffer = BanditBuffer(0.3, false);
  Pcg64 ra(10), rb(10);
  for (int k = 0; k < 30; ++k) {
    const UpdateMetrics ma = serial_learner.Update(buffer.Sample(32, ra));
    const UpdateMetrics mb = parallel_learner.Update(buffer.Sample(32, rb));
    ASSERT_EQ(ma.loss_q, mb.loss_q) << "step " << k;
    ASSERT_EQ(ma.loss_qc, mb.loss_qc) << "step " << k;
    ASSERT_EQ(ma.beta, mb.beta) << "step " << k;
  }
  for (auto [a, b] : {std::pair{serial_learner.q1(), parallel_learner.q1()},
                      {serial_learner.qc(), parallel_learner.qc()},
                      {serial_learner.actor(), parallel_learner.actor()}}) {
    const auto pa = a->parameters(), pb = b->parameters();
    for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
  }
}

// The hand-written backward (the default) against autograd through the whole networks, every loss term switched on:
// rho-weighted critics (also on the cost critic), value shaping, EGPO-D's conservative term, the episodic cost
// critic with its time input, the normalised actor loss; both precisions; 25 steps of batches with teacher rows.
TEST(SacLagTest, HandBackwardIsBitIdenticalToAutogradThroughTheNetworks) {
  torch::set_num_threads(1);
  for (const Precision precision : {Precision::kFp32, Precision::kBf16}) {
    SCOPED_TRACE(PrecisionName(precision));
    SacLagConfig c = testing::TinySacLagConfig(kObsDim);
    c.hidden = {48, 40};
    c.precision = precision;
    c.compat_weighting = c.value_shaping = c.rho_on_cost_critic = c.normalize_actor = true;
    c.alpha_cql = 0.5;
    c.episodic_cost = true;
    SacLagConfig reference = c;
    reference.hand_backward = false;
    SacLag hand(c, 17), autograd(reference, 17);
    for (int k = 0; k < 25; ++k) {
      torch::manual_seed(100 + k);
      Batch b;
      b.obs = torch::randn({32, kObsDim});
      b.next_obs = torch::randn({32, kObsDim});
      b.action = torch::randint(0, 5, {32}, torch::kInt64);
      b.reward = torch::rand({32});
      b.cost = torch::rand({32});
      b.terminal = (torch::rand({32}) < 0.2).to(torch::kFloat32);
      b.time = torch::randint(0, 4, {32}).to(torch::kFloat32) / 4;
      b.source = (torch::rand({32}) < 0.4).to(torch::kFloat32);
      // Both methods' columns at once: log pi_T of the executed action (shaping, rho), the proposal (EGPO-D).
      b.proposal = torch::randint(0, 5, {32}, torch::kInt64);
      b.teacher_logp = -b.proposal.to(torch::kFloat32);
      const UpdateMetrics mh = hand.Update(b), ma = autograd.Update(b);
      ASSERT_EQ(mh.loss_q, ma.loss_q) << "step " << k;
      ASSERT_EQ(mh.loss_qc, ma.loss_qc) << "step " << k;
      ASSERT_EQ(mh.loss_pi, ma.loss_pi) << "step " << k;
      ASSERT_EQ(mh.alpha, ma.alpha) << "step " << k;
      ASSERT_EQ(mh.beta, ma.beta) << "step " << k;
    }
    for (auto [a, b] : {std::pair{hand.q1(), autograd.q1()},
                        {hand.q2(), autograd.q2()},
                        {hand.qc(), autograd.qc()},
                        {hand.actor(), autograd.actor()}}) {
      const auto pa = a->parameters(), pb = b->parameters();
      for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
    }
  }
}

TEST(SacLagTest, CheckpointRoundTripContinuesIdentically) {
  const SacLagConfig c = testing::TinySacLagConfig(kObsDim);
  SacLag a(c, 21);
  const ReplayBuffer buffer = BanditBuffer(0.3, false);
  Pcg64 rng(4);
  for (int k = 0; k < 5; ++k) a.Update(buffer.Sample(32, rng));
  SacLag b(c, 999);
  testing::CopyThroughCheckpoint(a, b);
  Pcg64 ra(8), rb(8);
  const UpdateMetrics ma = a.Update(buffer.Sample(32, ra));
  const UpdateMetrics mb = b.Update(buffer.Sample(32, rb));
  EXPECT_EQ(ma.loss_q, mb.loss_q);
  EXPECT_EQ(ma.beta, mb.beta);
  const auto pa = a.actor()->parameters(), pb = b.actor()->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
  const float obs[kObsDim] = {0, 0, 0, 0};
  EXPECT_EQ(a.Act(obs, false), b.Act(obs, false)) << "the sampling generator is restored too";
}

TEST(ReplayBufferTest, WrapsAroundAndMixesTwoSources) {
  ReplayBuffer first(4, 1), second(8, 1);
  for (int k = 0; k < 6; ++k) {
    const float o = static_cast<float>(k);
    first.Add({.obs = &o, .reward = static_cast<double>(k), .next_obs = &o});
  }
  EXPECT_EQ(first.size(), 4);
  EXPECT_EQ(first.next(), 2);
  Pcg64 rng(1);
  const Batch only_first = ReplayBuffer::SampleMixed(first, second, 0.5, 16, rng);
  EXPECT_EQ(only_first.source.sum().item<double>(), 0.0) << "an empty second buffer contributes nothing";
  EXPECT_GE(only_first.reward.min().item<double>(), 2.0) << "the two oldest were overwritten";
  const float o = 9.0f;
  second.Add({.obs = &o, .action = 1, .reward = 9, .next_obs = &o, .terminal = true, .by_teacher = true});  // a teacher row
  const Batch mixed = ReplayBuffer::SampleMixed(first, second, 0.25, 16, rng);
  EXPECT_EQ(mixed.source.sum().item<double>(), 4.0);
  EXPECT_EQ(mixed.obs.size(0), 16);
  EXPECT_EQ(mixed.action.dtype(), torch::kInt64);
}

}  // namespace
}  // namespace sratrl::rl
