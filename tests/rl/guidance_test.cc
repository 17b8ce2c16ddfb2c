// Teacher guidance of the behaviour policy (algorithms-spec §7.4 and §7.6): SRATRL's threshold, latch and window,
// EGPO-D's takeover rule and PID multiplier. Pure logic, no networks.
#include "sratrl/rl/guidance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sratrl::rl {
namespace {

TEST(SratrlThresholdTest, RisesBelowTheReferenceRateFallsAboveAndIsClipped) {
  const SratrlConfig c;  // kappa 0.5, r* 0.05, tau_max 1
  EXPECT_NEAR(UpdateThreshold(0.30, 0.15, c), 0.25, 1e-12);
  EXPECT_NEAR(UpdateThreshold(0.30, 0.01, c), 0.32, 1e-12) << "rises when the teacher is rarely needed";
  EXPECT_EQ(UpdateThreshold(0.99, 0.0, c), 1.0) << "clipped to tau_max";
  EXPECT_EQ(UpdateThreshold(0.10, 0.90, c), 0.0) << "clipped at 0";
}

TEST(SratrlLatchTest, StrictTriggerOnThePreviousCostLatchedUntilTheEpisodeEnds) {
  TakeoverLatch latch;
  EXPECT_FALSE(latch.TeacherActs(0.0)) << "no trigger at the first step of an episode";
  latch.Observe(0.3);
  EXPECT_FALSE(latch.TeacherActs(0.3)) << "c_prev = tau does not trigger (strict >)";
  latch.Observe(0.31);
  EXPECT_TRUE(latch.TeacherActs(0.3));
  latch.Observe(0.0);
  EXPECT_TRUE(latch.TeacherActs(0.3)) << "latched whatever the later costs";
  EXPECT_TRUE(latch.TeacherActs(1.0)) << "a threshold change in mid-episode does not release control";
  latch.EpisodeEnd();
  EXPECT_FALSE(latch.TeacherActs(0.0)) << "the student acts again in the next episode";
}

TEST(SratrlLatchTest, ThresholdAtItsMaximumNeverTriggersForCostsInTheUnitInterval) {
  TakeoverLatch latch;
  for (int k = 0; k < 50; ++k) {
    EXPECT_FALSE(latch.TeacherActs(1.0));
    latch.Observe(1.0);
  }
}

TEST(InterventionWindowTest, RateIsTheMeanOfTheLastWEpochsAndTheRunningRateBeforeTheFirst) {
  InterventionWindow w(2);
  EXPECT_EQ(w.Rate(), 0.0) << "nothing pushed: no NaN";
  w.Push(true);
  w.Push(false);
  EXPECT_EQ(w.Rate(), 0.5) << "before the first epoch ends: the running rate of the first epoch";
  w.EndEpoch();  // epoch 1: 0.5
  for (int k = 0; k < 4; ++k) w.Push(k == 0);
  EXPECT_EQ(w.Rate(), 0.5) << "only closed epochs count once one has closed";
  EXPECT_EQ(w.CurrentEpochRate(), 0.25);
  w.EndEpoch();  // epoch 2: 0.25
  EXPECT_EQ(w.Rate(), 0.375);
  w.Push(false);
  w.EndEpoch();  // epoch 3: 0; epoch 1 leaves the window of W = 2
  EXPECT_EQ(w.Rate(), 0.125);
  w.Push(true);
  InterventionWindow copy(2);
  copy.SetState(w.State());
  EXPECT_EQ(copy.Rate(), w.Rate());
  EXPECT_EQ(copy.CurrentEpochRate(), 1.0);
  EXPECT_THROW(InterventionWindow(1).SetState(w.State()), std::invalid_argument) << "more epochs than W";
}

TEST(LatchInterventionRateTest, TeacherStepsFollowTheFirstCostAboveTauUntilTheEpisodeEnds) {
  const std::vector<std::vector<double>> episodes = {{0.0, 0.3, 0.0, 0.0},  // 0.3 > 0.2 at step 1: steps 2, 3
                                                     {0.1, 0.1},            // never above 0.2
                                                     {0.5, 0.0, 0.0, 0.0}};  // steps 1, 2, 3
  EXPECT_DOUBLE_EQ(LatchInterventionRate(episodes, 0.2), 5.0 / 10.0);
  EXPECT_DOUBLE_EQ(LatchInterventionRate(episodes, 0.0), (2 + 1 + 3) / 10.0) << "any positive cost triggers at 0";
  EXPECT_DOUBLE_EQ(LatchInterventionRate(episodes, 0.5), 0.0) << "strict >";
  EXPECT_EQ(LatchInterventionRate({}, 0.0), 0.0);
}

TEST(SampleActionTest, FollowsTheProbabilities) {
  Pcg64 rng(1);
  const ActionProbs p = {0.1, 0.0, 0.6, 0.3, 0.0};
  std::array<int, kActions> counts{};
  for (int k = 0; k < 20000; ++k) ++counts[static_cast<std::size_t>(SampleAction(p, rng))];
  EXPECT_EQ(counts[1], 0);
  EXPECT_EQ(counts[4], 0);
  EXPECT_NEAR(counts[2] / 20000.0, 0.6, 0.02);
  EXPECT_EQ(Argmax(p), 2);
}

TEST(EgpoTakeoverTest, TakesOverExactlyWhenTheTeacherGivesTheProposalLessThanEpsilon) {
  const EgpoConfig c;  // epsilon 0.05
  const ActionProbs teacher = {0.90, 0.04, 0.02, 0.02, 0.02};
  Pcg64 rng(3);
  bool flagged = false;
  const EgpoDecision take = EgpoDecide(1, teacher, flagged, c, rng);
  EXPECT_TRUE(take.takeover);
  EXPECT_EQ(take.action, 0) << "the only action with p_T >= epsilon";
  flagged = false;
  const EgpoDecision keep = EgpoDecide(0, teacher, flagged, c, rng);
  EXPECT_FALSE(keep.takeover);
  EXPECT_EQ(keep.action, 0);
}

TEST(EgpoTakeoverTest, ChargesOneCostPerTakeoverStart) {
  const EgpoConfig c;
  const ActionProbs teacher = {0.90, 0.04, 0.02, 0.02, 0.02};
  Pcg64 rng(3);
  bool flagged = false;
  const int proposals[] = {0, 1, 1, 0, 1};  // flags 0,1,1,0,1
  const double expected[] = {0, 1, 0, 0, 1};
  double episode_cost = 0;
  for (int k = 0; k < 5; ++k) {
    const EgpoDecision d = EgpoDecide(proposals[k], teacher, flagged, c, rng);
    EXPECT_EQ(d.takeover_start ? 1.0 : 0.0, expected[k]) << "step " << k;
    episode_cost += d.takeover_start ? 1 : 0;
  }
  EXPECT_EQ(episode_cost, 2.0);
}

TEST(EgpoTakeoverTest, OneStepDelayExecutesTheProposalAtTheFirstFlaggedStep) {
  EgpoConfig c;
  c.one_step_delay = true;
  const ActionProbs teacher = {0.90, 0.04, 0.02, 0.02, 0.02};
  Pcg64 rng(3);
  bool flagged = false;
  const EgpoDecision first = EgpoDecide(1, teacher, flagged, c, rng);
  EXPECT_FALSE(first.takeover);
  EXPECT_TRUE(first.takeover_start);
  EXPECT_EQ(first.action, 1);
  const EgpoDecision second = EgpoDecide(1, teacher, flagged, c, rng);
  EXPECT_TRUE(second.takeover);
  EXPECT_EQ(second.action, 0);
}

}  // namespace
}  // namespace sratrl::rl
