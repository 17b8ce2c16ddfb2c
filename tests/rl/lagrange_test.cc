// The one Lagrange-multiplier module (rl/lagrange.h): each rule moves the right way, by the right amount, is
// bounded in one step, and round-trips its state (algorithms-spec §7.2, §7.3, §7.4, and the budget of the
// scientific-validity issue).
#include "sratrl/rl/lagrange.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sratrl/core/check.h"
#include "sratrl/rl/ppo_lag.h"
#include "sratrl/rl/sac_lag.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {
namespace {

double Softplus(double x) { return std::log1p(std::exp(x)); }

TEST(QBudgetTest, BudgetIsTheInfiniteHorizonDiscountedCostOfDOverTPerStep) {
  SacLagConfig c;
  c.episodic_cost = false;  // the bootstrapped critic's budget
  c.cost_limit = 1.0;
  c.episode_steps = 30;
  c.gamma = 0.99;
  // (1 / 30) / 0.01 = 3.3333...: a policy paying d / T = 1/30 at every step has Q_c = sum_k 0.99^k / 30.
  EXPECT_NEAR(c.QBudget(), 10.0 / 3.0, 1e-12);
  c.cost_limit = 5.0;
  EXPECT_NEAR(c.QBudget(), 50.0 / 3.0, 1e-12);
  // The old conversion (d/T)(1 - gamma^T)/(1 - gamma) = 0.2603 d was 3.84 times smaller at T = 30.
  EXPECT_GT(c.QBudget() / ((5.0 / 30) * (1 - std::pow(0.99, 30)) / 0.01), 3.8);
  EXPECT_EQ(c.Multiplier().limit, c.QBudget()) << "mode A compares J_c with b";
  c.lagrange_mode = LagrangeMode::kEpisode;
  EXPECT_EQ(c.Multiplier().limit, 5.0) << "mode B compares episode costs with d";
}

TEST(SoftplusAdamTest, FirstStepMovesZetaByLrTowardTheConstraintAndBetaIsSoftplus) {
  LagrangeConfig c;  // kSoftplusAdam
  c.limit = 2.0;
  c.lr = 0.01;
  c.adam_eps = 1e-12;  // so that the first step is lr |g| / (|g| + eps) = lr to 1e-12
  auto m = MakeLagrangeMultiplier(c);
  EXPECT_NEAR(m->value(), std::log(2.0), 1e-15) << "beta_0 = softplus(0)";
  m->Update(5.0);  // J > b: Adam's first step is lr in the sign direction, zeta up
  EXPECT_NEAR(m->value(), Softplus(0.01), 1e-9);
  auto below = MakeLagrangeMultiplier(c);
  below->Update(0.0);
  EXPECT_NEAR(below->value(), Softplus(-0.01), 1e-9);
  below->Update(std::nan(""));
  EXPECT_NEAR(below->value(), Softplus(-0.01), 1e-9) << "NaN estimates are ignored";
}

TEST(SoftplusAdamTest, OneStepIsBoundedByMaxStepHoweverLargeTheViolation) {
  LagrangeConfig c;
  c.limit = 0.0;
  c.lr = 0.01;
  c.max_step = 0.01;
  auto m = MakeLagrangeMultiplier(c);
  auto zeta = [](const LagrangeMultiplier& x) { return x.State()[0]; };
  // A long run of tiny violations, then a huge one: Adam's m / sqrt(v) jumps to about (1 - b1) / sqrt(1 - b2)
  // = 3.16, the bound holds; beta moves by at most as much as zeta (softplus is 1-Lipschitz).
  for (int k = 0; k < 5000; ++k) m->Update(1e-6);
  double before = zeta(*m), beta_before = m->value();
  m->Update(1e6);
  EXPECT_LE(zeta(*m) - before, 0.01 + 1e-12);
  EXPECT_LE(m->value() - beta_before, 0.01 + 1e-12);
  // Without the bound the same sequence moves zeta about 3 lr in one step.
  c.max_step = std::numeric_limits<double>::infinity();
  auto free = MakeLagrangeMultiplier(c);
  for (int k = 0; k < 5000; ++k) free->Update(1e-6);
  before = zeta(*free);
  free->Update(1e6);
  EXPECT_GT(zeta(*free) - before, 0.025);
}

// The wind-up of docs/learning.md (d = 2, seed 0): after 15 epochs of slack zeta had drifted to -14 and, with the
// networks' Adam eps 1e-4 against a gradient sigma(zeta)(b - J) ~ 1e-7, rose by 0.05 per epoch while the
// constraint was violated. With mode A's defaults (floor beta >= beta_min, dual eps 1e-8) beta must re-engage
// within one epoch (4000 gradient steps) of a 5 % violation. Fails with the floor removed (beta_min = 0).
TEST(SoftplusAdamTest, ReengagesWithinAnEpochOfAViolationAfterALongSlackSpell) {
  SacLagConfig sac;  // episodic horizon: b = d = 1
  const LagrangeConfig c = sac.Multiplier();
  ASSERT_EQ(c.limit, 1.0);
  auto m = MakeLagrangeMultiplier(c);
  for (int k = 0; k < 15 * 4000; ++k) m->Update(0.5);  // 15 epochs of slack
  EXPECT_NEAR(m->value(), sac.beta_min, 1e-12) << "the slack spell ends on the floor";
  int steps = 0;
  while (m->value() < 1.0 && steps < 4000) {
    m->Update(1.05);
    ++steps;
  }
  EXPECT_GE(m->value(), 1.0) << "beta still " << m->value() << " after an epoch of violation";
  // From zeta = softplus^-1(1e-3) = -6.9 to softplus^-1(1) = 0.54 at <= lr_beta per step takes >= 1490 steps; Adam's
  // second moment still remembers the slack gradients (1000-step memory), so the first steps are shorter (2391).
  EXPECT_GE(steps, 1480);
}

// The measured wind-up itself, reproduced: no floor and the networks' eps 1e-4 (the old mode A) end 15 slack
// epochs at zeta = -13.9, and then a whole epoch of violation leaves beta below 1e-5.
TEST(SoftplusAdamTest, WithoutAFloorASlackSpellWindsZetaDownAsMeasuredAndBetaStaysDown) {
  SacLagConfig sac;
  sac.beta_min = 0;
  sac.dual_adam_eps = 1e-4;
  auto m = MakeLagrangeMultiplier(sac.Multiplier());
  for (int k = 0; k < 15 * 4000; ++k) m->Update(0.5);
  EXPECT_NEAR(std::log(std::expm1(m->value())), -13.94, 0.05);
  for (int k = 0; k < 4000; ++k) m->Update(1.05);
  EXPECT_LT(m->value(), 1e-5);
}

TEST(ProjectedAdamTest, RisesAboveTheLimitAndIsProjectedOntoZero) {
  LagrangeConfig c;
  c.rule = LagrangeRule::kProjectedAdam;
  c.limit = 1.0;
  c.init = 0.001;
  c.lr = 0.05;
  c.adam_eps = 1e-12;
  auto m = MakeLagrangeMultiplier(c);
  m->Update(5.0);
  EXPECT_NEAR(m->value(), 0.051, 1e-9);
  for (int k = 0; k < 50; ++k) m->Update(0.0);
  EXPECT_EQ(m->value(), 0.0);
  c.max_value = 0.02;
  auto capped = MakeLagrangeMultiplier(c);
  for (int k = 0; k < 10; ++k) capped->Update(100.0);
  EXPECT_EQ(capped->value(), 0.02);
}

TEST(PidTest, PureIntegralWithAntiWindupAtZero) {
  LagrangeConfig c;
  c.rule = LagrangeRule::kPid;
  c.ki = 0.01;
  c.init = 0.001;
  c.limit = 0;  // errors = the costs fed in
  auto m = MakeLagrangeMultiplier(c);
  m->Update(10);
  EXPECT_NEAR(m->value(), 0.101, 1e-12);
  m->Update(10);
  EXPECT_NEAR(m->value(), 0.201, 1e-12);
  m->Update(-30);
  EXPECT_EQ(m->value(), 0.0);
}

TEST(PidTest, DerivativeActsOnCostIncreasesOnlyAndFadesForConstantCost) {
  LagrangeConfig c;
  c.rule = LagrangeRule::kPid;
  c.kd = 1.0;
  c.d_delay = 1;
  c.limit = 0;
  auto m = MakeLagrangeMultiplier(c);
  m->Update(10);
  EXPECT_GT(m->value(), 0.0) << "a rising cost";
  for (int k = 0; k < 400; ++k) m->Update(10);
  EXPECT_LT(m->value(), 1e-6) << "constant cost: D -> 0";
  auto falling = MakeLagrangeMultiplier(c);
  for (int k = 0; k < 50; ++k) falling->Update(10);
  falling->Update(0);
  EXPECT_EQ(falling->value(), 0.0) << "a falling cost does not drive the derivative term";
  c.kp = 1000;
  c.max_value = 100;
  auto bounded = MakeLagrangeMultiplier(c);
  bounded->Update(1000);
  EXPECT_LE(bounded->value(), 100.0);
}

TEST(SoftplusPidTest, EgpoMultiplierFollowsThePidOnTheWindowMeanOfTakeovers) {
  // EGPO-D's defaults: kp 5, ki 0.01, kd 0.1, limit 2 takeovers, window 5, lambda_0 1e-8; the trainer feeds the
  // mean of the last 5 episodes (RecentMean).
  const EgpoConfig e;
  LagrangeConfig c;
  c.rule = LagrangeRule::kSoftplusPid;
  c.limit = e.takeover_limit;
  c.init = e.lambda0;
  c.kp = e.kp;
  c.ki = e.ki;
  c.kd = e.kd;
  auto m = MakeLagrangeMultiplier(c);
  RecentMean window(e.window_episodes);
  EXPECT_EQ(m->value(), 1e-8) << "before the first episode ends";
  window.Push(4.0);
  m->Update(window.Mean());  // e = 2, I = 2, de = 2: 10 + 0.02 + 0.2
  EXPECT_NEAR(m->value(), 10.220036, 1e-6);
  window.Push(0.0);
  m->Update(window.Mean());  // window mean 2: e = 0, I = 2, de = -2
  EXPECT_NEAR(m->value(), std::log1p(std::exp(-0.18)), 1e-12);
}

TEST(LagrangeStateTest, EveryRuleContinuesIdenticallyFromItsState) {
  for (const LagrangeRule rule :
       {LagrangeRule::kSoftplusAdam, LagrangeRule::kProjectedAdam, LagrangeRule::kPid, LagrangeRule::kSoftplusPid}) {
    LagrangeConfig c;
    c.rule = rule;
    c.limit = 1.0;
    c.kp = 0.5;
    c.ki = 0.1;
    c.kd = 0.2;
    auto a = MakeLagrangeMultiplier(c), b = MakeLagrangeMultiplier(c);
    for (const double j : {3.0, 0.5, 2.0}) a->Update(j);
    b->SetState(a->State());
    for (const double j : {0.1, 4.0, 1.5}) {
      a->Update(j);
      b->Update(j);
      EXPECT_EQ(a->value(), b->value()) << LagrangeRuleName(rule);
    }
    EXPECT_EQ(ParseLagrangeRule(LagrangeRuleName(rule)), rule);
  }
  LagrangeConfig c;
  EXPECT_THROW(MakeLagrangeMultiplier(c)->SetState({1.0}), InputError);
  EXPECT_THROW(static_cast<void>(ParseLagrangeRule("sgd")), InputError);
}

TEST(ScalarAdamTest, MatchesAdamsClosedFormForAConstantGradient) {
  ScalarAdam adam{0.1, 1e-8};
  // Constant g: m_t / (1 - b1^t) = g and v_t / (1 - b2^t) = g^2, so every step is -lr g / (|g| + eps).
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(adam.Step(2.0), -0.1 * 2.0 / (2.0 + 1e-8), 1e-12);
}

TEST(RecentMeanTest, MeanOfTheLastNAndNanWhileEmpty) {
  RecentMean w(2);
  EXPECT_TRUE(std::isnan(w.Mean()));
  w.Push(1);
  w.Push(3);
  w.Push(5);
  EXPECT_EQ(w.Mean(), 4.0);
  RecentMean copy(2);
  copy.SetState(w.State());
  EXPECT_EQ(copy.Mean(), 4.0);
  EXPECT_THROW(RecentMean(1).SetState(w.State()), InputError);
}

TEST(MethodMultipliersTest, EachMethodGetsItsRuleAndCadence) {
  SacLagConfig sac;
  EXPECT_EQ(sac.Multiplier().rule, LagrangeRule::kSoftplusAdam);
  EXPECT_EQ(sac.Multiplier().cadence, LagrangeCadence::kGradientStep);
  EXPECT_EQ(sac.Multiplier().max_step, sac.lr_beta) << "one step moves beta by at most lr_beta";
  sac.lagrange_mode = LagrangeMode::kEpisode;
  EXPECT_EQ(sac.Multiplier().rule, LagrangeRule::kProjectedAdam);
  EXPECT_EQ(sac.Multiplier().cadence, LagrangeCadence::kUpdatePhase);
  PpoLagConfig ppo;
  EXPECT_EQ(ppo.Multiplier().rule, LagrangeRule::kProjectedAdam);
  EXPECT_EQ(ppo.Multiplier().cadence, LagrangeCadence::kEpoch);
  ppo.lagrangian = PpoLagrangian::kPid;
  EXPECT_EQ(ppo.Multiplier().rule, LagrangeRule::kPid);
  EXPECT_EQ(ppo.Multiplier().max_value, ppo.penalty_max);
}

}  // namespace
}  // namespace sratrl::rl
