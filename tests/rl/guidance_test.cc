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

TEST(InterventionWindowTest, RateIsTeacherStepsOverTheFilledPartOfTheWindow) {
  InterventionWindow w(4);
  EXPECT_EQ(w.Rate(), 0.0) << "empty: no NaN";
  w.Push(true);
  w.Push(false);
  EXPECT_EQ(w.Rate(), 0.5) << "divided by the number pushed, not by W";
  w.Push(true);
  w.Push(true);
  w.Push(false);  // the first `true` leaves the window
  EXPECT_EQ(w.Rate(), 0.5);
  InterventionWindow copy(4);
  copy.SetState(w.State());
  EXPECT_EQ(copy.Rate(), w.Rate());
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

TEST(EgpoPidTest, MultiplierFollowsThePidOnTakeoverCostsPerEpisode) {
  const EgpoConfig c;  // kp 5, ki 0.01, kd 0.1, limit 2, window 5
  TakeoverPid pid(c);
  EXPECT_EQ(pid.lambda(), 1e-8) << "before the first episode ends";
  pid.EpisodeEnd(4.0);  // e = 2, I = 2, de = 2: 10 + 0.02 + 0.2
  EXPECT_NEAR(pid.lambda(), 10.220036, 1e-6);
  pid.EpisodeEnd(0.0);  // window mean 2: e = 0, I = 2, de = -2
  EXPECT_NEAR(pid.lambda(), std::log1p(std::exp(-0.18)), 1e-12);
  EXPECT_NEAR(pid.lambda(), 0.607192, 1e-6);
  TakeoverPid copy(c);
  copy.SetState(pid.State());
  copy.EpisodeEnd(3.0);
  pid.EpisodeEnd(3.0);
  EXPECT_EQ(copy.lambda(), pid.lambda()) << "the state round-trips";
}

}  // namespace
}  // namespace sratrl::rl
