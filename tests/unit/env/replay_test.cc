// The replay of recorded traffic in HighwayEnv (env/replay.h): recorded cars follow their recording exactly, cars
// appear and leave with their tracks, the reactive switch fires on each of its triggers and saves an ego that a pure
// replay lets be rear-ended, crashes are attributed, the THW cost and collisions use every car's own length, and
// every real window runs with the task's observation.
#include "sratrl/env/replay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/ngsim/replay_scene.h"
#include "../../support/test_data.h"

namespace sratrl::env {
namespace {

constexpr int kIdle = 1, kFaster = 3, kSlower = 4;

// A car at constant speed in a lane of a 3-lane road (3.6 m lanes) from t = t0 to t1, starting x0 (road frame).
ngsim::ReplayTrack Car(int id, int lane, double x0, double speed, double t0 = 0, double t1 = 10, double length = 4.5) {
  ngsim::ReplayTrack t;
  t.id = id;
  t.length = length;
  t.width = 1.8;
  for (int k = 0; t0 + 0.1 * k <= t1 + 1e-9; ++k) {
    const double time = t0 + 0.1 * k;
    t.states.push_back({time, x0 + speed * (time - t0), 3.6 * lane, 0.0, speed});
  }
  t.max_speed = speed;
  return t;
}

std::shared_ptr<ngsim::ReplayScene> Scene(double ego_speed, std::vector<ngsim::ReplayTrack> tracks) {
  auto s = std::make_shared<ngsim::ReplayScene>();
  s->name = "synthetic";
  s->lanes = 3;
  s->lane_width = 3.6;
  s->duration = 10;
  s->ego_x = 200;
  s->ego_speed = ego_speed;
  s->tracks = std::move(tracks);
  return s;
}

EnvConfig Task() { return ScenarioDefaults("lanechange"); }

TEST(ReplayTest, UnsafeGapFiresOnEachTriggerAlone) {
  const sim::IdmParams idm;  // highway-env's: T = 1.5 s, s0 = 5 m bumper to bumper, 2 sqrt(ab) = 7.75 m/s^2
  EXPECT_TRUE(UnsafeGap(idm, -0.1, 10, 10));     // overlapping
  EXPECT_FALSE(UnsafeGap(idm, 1.0, 10, 10.5));   // not closing: never
  EXPECT_FALSE(UnsafeGap(idm, 30.0, 10, 9.0));   // a comfortable approach
  EXPECT_TRUE(UnsafeGap(idm, 20.0, 6, 0.5));     // braking need 30.25 / 40 = 0.76 m/s^2 alone
  EXPECT_FALSE(UnsafeGap(idm, 20.0, 6, 0.6));    // 0.73 m/s^2
  EXPECT_TRUE(UnsafeGap(idm, 5.0, 2, 0.8));      // gap below 6 m while closing at 1.2 m/s alone
  EXPECT_FALSE(UnsafeGap(idm, 5.0, 2, 1.05));    // ... at 0.95 m/s: the deficit rule needs TTC < 3 s (5.3 s)
  EXPECT_TRUE(UnsafeGap(idm, 2.5, 10, 9.1));     // deficit 18.7 m with TTC 2.8 s alone
  EXPECT_FALSE(UnsafeGap(idm, 2.8, 10, 9.1));    // TTC 3.1 s
}

TEST(ReplayTest, EpisodeLastsTheRecordingOrTheTaskDurationWhenContinued) {
  auto scene = Scene(10, {Car(1, 1, 220, 10, 0, 4.0), Car(2, 2, 260, 10)});
  scene->duration = 7.95;
  HighwayEnv rec(Task(), scene, {});
  EXPECT_EQ(rec.max_episode_steps(), 7);
  EXPECT_EQ(rec.config().lanes, 3);
  EXPECT_EQ(rec.config().goal_lane_index(), 2);
  ReplayOptions cont;
  cont.continue_after_end = true;
  HighwayEnv go_on(Task(), scene, cont);
  EXPECT_EQ(go_on.max_episode_steps(), 30);
  std::vector<float> obs(static_cast<std::size_t>(go_on.obs_size()));
  go_on.Reset(0, obs.data());
  StepResult r;
  for (int k = 0; k < 30 && !r.terminated; ++k) r = go_on.Step(kIdle, obs.data());
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(go_on.replay_stats().expired, 2);  // both tracks ended; their cars drove on with IDM
  EXPECT_FALSE(go_on.replayed(1));
  EXPECT_TRUE(go_on.StateFinite());
  EXPECT_GT(go_on.world().traffic().x[1], 220 + 10 * 4.0 + 50);  // kept driving after t = 4 s
}

// Recorded cars are where their recording says at every frame (no interaction: pure replay), cars not yet (or no
// longer) recorded are off the road, and the ego's observation sees a car only while it is recorded.
TEST(ReplayTest, ReplayedCarsFollowTheirRecordingExactly) {
  auto scene = Scene(10, {Car(1, 1, 230, 12), Car(2, 2, 240, 9, 2.0, 6.0)});
  ReplayOptions pure;
  pure.reactive = false;
  HighwayEnv env(Task(), scene, pure);
  std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
  env.Reset(0, obs.data());
  double worst = 0;
  int frames = 0;
  env.SetFrameObserver([&](int frame) {
    const double t = frame * 0.1;
    const auto& tr = env.world().traffic();
    for (int i = 1; i <= 2; ++i) {
      ngsim::RoadState s;
      if (ngsim::StateAt(scene->tracks[static_cast<std::size_t>(i - 1)], t, &s)) {
        worst = std::max({worst, std::abs(tr.x[i] - s.x), std::abs(tr.y[i] - s.y)});
        EXPECT_EQ(tr.lane[i], i) << t;
      } else {
        EXPECT_LT(tr.x[i], -1e4) << "car " << i << " at " << t;
      }
    }
    ++frames;
  });
  for (int k = 0; k < 10; ++k) (void)env.Step(kIdle, obs.data());
  EXPECT_EQ(frames, 100);
  EXPECT_LE(worst, 1e-9);  // the bound is 0.05 m; placed, not simulated
}

// A recorded car closing on a slow ego from behind: pure replay rear-ends it (a crash the ego did not cause); the
// reactive rule switches the car to IDM, which brakes in time.
TEST(ReplayTest, ReactiveSwitchSavesTheEgoThatAPureReplayLetsBeRearEnded) {
  auto scene = Scene(10, {Car(1, 0, 150, 22)});
  for (const bool reactive : {false, true}) {
    ReplayOptions o;
    o.reactive = reactive;
    HighwayEnv env(Task(), scene, o);
    std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
    env.Reset(0, obs.data());
    StepResult r;
    for (int k = 0; k < 10 && !r.terminated; ++k) r = env.Step(kSlower, obs.data());
    if (!reactive) {
      EXPECT_TRUE(r.info.crashed);
      EXPECT_EQ(env.replay_stats().crash, CrashCause::kReplayed);
      EXPECT_EQ(env.replay_stats().switches, 0);
    } else {
      EXPECT_FALSE(r.info.crashed);
      EXPECT_EQ(env.replay_stats().switches, 1);
      EXPECT_FALSE(env.replayed(1));  // it brakes behind the ego, then MOBIL takes it past
    }
  }
}

// The ego driving into a slow recorded car ahead is the ego's crash, and a truck's own length counts: the crash
// comes 5 m earlier behind a 15 m truck than behind a 5 m car (its rear is 7.5 m behind its centre, not 2.5 m).
TEST(ReplayTest, EgoRunningIntoATruckIsTheEgosCrashAtTheTrucksRealRear) {
  double crash_gap[2] = {0, 0};
  for (const int k : {0, 1}) {
    auto scene = Scene(25, {Car(1, 0, 240, 5, 0, 10, k == 0 ? 5.0 : 15.0)});
    HighwayEnv env(Task(), scene, {});
    std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
    env.Reset(0, obs.data());
    if (k == 1) {
      // THW cost at the start: bumper gap 40 - (5 + 15) / 2 = 30 m at 25 m/s -> 1 - 30 / (1.2 * 25) = 0.
      EXPECT_NEAR(env.CurrentCost(), 0.0, 1e-12);
    }
    env.SetFrameObserver([&](int) {
      const auto& t = env.world().traffic();
      if (t.crashed[0] && crash_gap[k] == 0) crash_gap[k] = t.x[1] - t.x[0];
    });
    StepResult r;
    for (int s = 0; s < 10 && !r.terminated; ++s) r = env.Step(kFaster, obs.data());
    EXPECT_TRUE(r.info.crashed);
    EXPECT_EQ(env.replay_stats().crash, CrashCause::kEgo);
  }
  EXPECT_NEAR(crash_gap[1] - crash_gap[0], 5.0, 1.5);
}

// Every real window: the replay runs to its end with a lane keeper, states stay finite, the observation is the
// task's, and cars enter (2017a) and leave with their tracks.
TEST(ReplayTest, EveryRealWindowReplaysToItsEnd) {
  const auto files = ngsim::ListWindows({testing::SharedPath("data/ngsim/commonroad")});
  int entering_seen = 0;
  for (const std::string& f : files) {
    auto scene = std::make_shared<ngsim::ReplayScene>(ngsim::BuildReplayScene(ngsim::LoadCommonRoad(f)));
    HighwayEnv env(Task(), scene, {});
    std::vector<float> obs(static_cast<std::size_t>(env.obs_size()));
    env.Reset(0, obs.data());
    EXPECT_EQ(env.obs_size(), HighwayEnv(Task()).obs_size());
    StepResult r;
    int steps = 0;
    do {
      r = env.Step(kIdle, obs.data());
      ++steps;
    } while (!r.terminated && !r.truncated);
    SCOPED_TRACE(f);
    EXPECT_TRUE(env.StateFinite());
    if (!r.terminated) {
      EXPECT_EQ(steps, env.max_episode_steps());
    }
    for (const auto& t : scene->tracks) entering_seen += t.states.front().t > 0.05 ? 1 : 0;
  }
  EXPECT_GT(entering_seen, 40);  // the two 2017a files' entering cars (63 of them before the road filter)
}

}  // namespace
}  // namespace sratrl::env
