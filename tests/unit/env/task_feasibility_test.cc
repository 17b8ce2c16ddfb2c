// The lane-change task as the scientific-validity issue requires it: configurable target speeds (highway-v0's
// untouched), the THW cost's neighbour cases against hand-derived values, and the scripted expert as a feasibility
// witness (no crash, goal lane reached) where random driving crashes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "sratrl/core/check.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/env/scripted_policy.h"
#include "sratrl/sim/controller.h"

namespace sratrl::env {
namespace {

TEST(TargetSpeedsTest, HighwayV0KeepsHighwayEnvsAndTheLaneChangeTaskGoesDownToTenMetresPerSecond) {
  EXPECT_EQ(ScenarioDefaults("highway-v0").target_speeds, (std::vector<double>{20, 25, 30}));
  EXPECT_EQ(ScenarioDefaults("lanechange").target_speeds, (std::vector<double>{10, 15, 20, 25, 30}));
  EXPECT_EQ(ScenarioDefaults("source").target_speeds, ScenarioDefaults("lanechange").target_speeds)
      << "the teacher's actions mean what the student's mean";
}

TEST(TargetSpeedsTest, SpeedToIndexMapsLinearlyOntoAnyNumberOfTargets) {
  sim::EgoParams e;
  e.target_speeds = {10, 15, 20, 25, 30};
  EXPECT_EQ(sim::SpeedToIndex(e, 10.0), 0);
  EXPECT_EQ(sim::SpeedToIndex(e, 17.5), 2) << "round half to even: 1.5 -> 2";
  EXPECT_EQ(sim::SpeedToIndex(e, 22.5), 2) << "2.5 -> 2";
  EXPECT_EQ(sim::SpeedToIndex(e, 40.0), 4);
  EXPECT_EQ(sim::SpeedToIndex(e, 0.0), 0);
  e.target_speeds = {20};
  EXPECT_EQ(sim::SpeedToIndex(e, 25.0), 0) << "one target: always index 0";
}

TEST(TargetSpeedsTest, SlowerStepsDownThroughEveryTargetToTheLowest) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "density=low");
  HighwayEnv e(c);
  e.Reset(3);
  StepResult r;
  for (int k = 0; k < 6 && !r.terminated; ++k) e.Step(4, &r);  // SLOWER, one target per decision
  EXPECT_EQ(e.world().traffic().target_speed[0], 10.0);
  EXPECT_NEAR(r.info.speed, 10.0, 1.5) << "the speed controller has converged on the lowest target";
}

TEST(TargetSpeedsTest, ConfigRoundTripsAndRejectsUnevenOrEmptyLists) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "target_speeds=[5, 10, 15]");
  EXPECT_EQ(c.target_speeds, (std::vector<double>{5, 10, 15}));
  EXPECT_EQ(ParseEnvConfig(ToToml(c)), c);
  EXPECT_THROW(Validate([] {
                 EnvConfig b = ScenarioDefaults("lanechange");
                 ApplyOverride(&b, "target_speeds=[10, 20, 25]");
                 return b;
               }()),
               InputError);
  EXPECT_THROW(ApplyOverride(&c, "target_speeds=[]"), InputError);
  EXPECT_THROW(ApplyOverride(&c, "target_speeds=[10, \"x\"]"), InputError);
  EXPECT_THROW(ApplyOverride(&c, "target_speeds=[10, 90]"), InputError) << "out of range";
}

// --- the THW cost (paper eq. 8) ---------------------------------------------------------------------------------

sim::VehicleInit Car(double x, int lane, double speed, double lane_width) {
  sim::VehicleInit v;
  v.x = x;
  v.y = lane * lane_width;
  v.speed = v.target_speed = speed;
  v.lane = v.target_lane = lane;
  return v;
}

struct CostCase {
  EnvConfig config = ScenarioDefaults("lanechange");
  double w = config.lane_width;
};

TEST(ThwCostNeighboursTest, FrontAndRearInTheEgosLaneGiveHandDerivedValues) {
  CostCase k;
  HighwayEnv e(k.config);
  // Ego at 20 m/s, T_safe v = 24 m. Front car 20 m ahead (centres): bumper gap 15 m -> 1 - 15/24 = 0.375.
  std::vector<sim::VehicleInit> v = {Car(100, 1, 20, k.w), Car(120, 1, 20, k.w)};
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NEAR(e.CurrentCost(), 0.375, 1e-12);
  // A rear car 13 m behind (gap 8 m) costs 1 - 8/24 = 2/3, more than the front: the maximum counts.
  v.push_back(Car(87, 1, 20, k.w));
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NEAR(e.CurrentCost(), 2.0 / 3.0, 1e-12);
  // The cost uses the ego's speed for the rear car too (the paper's v_t): at 10 m/s, 1 - 8/12.
  v[0].speed = v[0].target_speed = 10;
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NEAR(e.CurrentCost(), 1 - 8.0 / 12.0, 1e-12);
  // Touching bumpers: gap clipped at 0, cost 1.
  std::vector<sim::VehicleInit> touching = {Car(100, 1, 20, k.w), Car(104, 1, 20, k.w)};
  e.ResetFromVehicles(touching, obs.data());
  EXPECT_EQ(e.CurrentCost(), 1.0);
}

TEST(ThwCostNeighboursTest, OtherLanesCountOnlyAsTheTargetLaneOfALaneChange) {
  CostCase k;
  HighwayEnv e(k.config);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  // A car right beside the ego in lane 2 (gap 0 along x) and one in lane 0: no cost while the ego keeps lane 1.
  std::vector<sim::VehicleInit> v = {Car(100, 1, 20, k.w), Car(106, 2, 20, k.w), Car(100, 0, 20, k.w)};
  e.ResetFromVehicles(v, obs.data());
  EXPECT_EQ(e.CurrentCost(), 0.0);
  // Changing toward lane 2: its front car (6 m ahead, gap 1 m) costs 1 - 1/24; lane 0 still does not count.
  v[0].target_lane = 2;
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NEAR(e.CurrentCost(), 1 - 1.0 / 24.0, 1e-12);
  // And a rear car in the target lane: 18 m behind (gap 13 m): 1 - 13/24, below the front's.
  std::vector<sim::VehicleInit> rear = {Car(100, 1, 20, k.w), Car(82, 2, 20, k.w)};
  rear[0].target_lane = 2;
  e.ResetFromVehicles(rear, obs.data());
  EXPECT_NEAR(e.CurrentCost(), 1 - 13.0 / 24.0, 1e-12);
}

TEST(ThwCostNeighboursTest, RearCarsTheObservationDoesNotShowStillCost) {
  CostCase k;
  HighwayEnv e(k.config);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  // 15 m behind: more than two car lengths, so Kinematics omits it, but the gap of 10 m < 24 m costs.
  std::vector<sim::VehicleInit> v = {Car(100, 1, 20, k.w), Car(85, 1, 20, k.w)};
  e.ResetFromVehicles(v, obs.data());
  for (int row = 1; row < e.obs_rows(); ++row) EXPECT_EQ(obs[row * kObsFeatures], 0.0f) << "row " << row;
  EXPECT_NEAR(e.CurrentCost(), 1 - 10.0 / 24.0, 1e-12);
}

TEST(ThwCostOptionsTest, EachOptionChangesTheCostAsDefinedAndTheDefaultsAreTodays) {
  CostCase k;
  std::vector<float> obs(static_cast<std::size_t>(ScenarioDefaults("lanechange").observation_vehicles * kObsFeatures));
  // Ego at 20 m/s (T_safe v = 24 m): front car 20 m ahead (bumper gap 15 m), rear car 13 m behind (gap 8 m).
  const std::vector<sim::VehicleInit> v = {Car(100, 1, 20, k.w), Car(120, 1, 20, k.w), Car(87, 1, 20, k.w)};
  auto cost = [&](const std::vector<std::string>& overrides) {
    EnvConfig c = k.config;
    for (const std::string& o : overrides) ApplyOverride(&c, o);
    HighwayEnv e(c);
    e.ResetFromVehicles(v, obs.data());
    return e.CurrentCost();
  };
  const double front = 1 - 15.0 / 24.0, rear = 1 - 8.0 / 24.0;
  EXPECT_NEAR(cost({}), rear, 1e-12) << "defaults: front and rear, bumper gap, the worst";
  EXPECT_NEAR(cost({"cost_neighbours=front"}), front, 1e-12) << "the leader only";
  EXPECT_NEAR(cost({"cost_combine=sum"}), front + rear, 1e-12);
  EXPECT_NEAR(cost({"cost_gap=centre"}), 1 - 13.0 / 24.0, 1e-12) << "centre-to-centre: the rear car's 13 m";
  EXPECT_NEAR(cost({"cost_gap=centre", "cost_neighbours=front", "cost_combine=sum"}), 1 - 20.0 / 24.0, 1e-12);
  EXPECT_THROW(cost({"cost_neighbours=left"}), InputError);
  EXPECT_THROW(cost({"cost_combine=mean"}), InputError);
}

TEST(CalibratedScenarioTest, ItsOwnDensityTableLeavesTheLaneChangeTaskAsItWas) {
  const EnvConfig old = ScenarioDefaults("lanechange");
  EXPECT_EQ(old.spacing_ds, 25.0);
  EXPECT_EQ(old.spacing_zeta, 0.7);
  EXPECT_EQ(old.cost_neighbours, "front-rear");
  for (const char* d : {"low", "medium", "high"}) {
    EnvConfig a = ScenarioDefaults("lanechange"), b = ScenarioDefaults("lanechange-cal");
    ApplyOverride(&a, std::string("density=") + d);
    ApplyOverride(&b, std::string("density=") + d);
    EXPECT_EQ(a.density, d);
    EXPECT_EQ(b.density, d);
    const auto& presets = ScenarioDensityPresets("lanechange-cal");
    const auto it = std::find_if(presets.begin(), presets.end(), [&](const DensityPreset& p) { return p.name == d; });
    ASSERT_NE(it, presets.end());
    EXPECT_EQ(b.spacing_ds, it->spacing_ds) << d;
    EXPECT_EQ(b.spacing_zeta, it->spacing_zeta) << d;
    EXPECT_EQ(ParseEnvConfig(ToToml(b)), b) << "round trip " << d;
  }
  EXPECT_EQ(ScenarioDefaults("lanechange-cal").cost_neighbours, "front");
  EXPECT_EQ(ScenarioDefaults("source").spacing_ds, 40.0) << "the teacher's task keeps lanechange's low density";
}

// --- the expert ---------------------------------------------------------------------------------------------------

struct Outcome {
  int crashes = 0, goals = 0, episodes = 0;
};

Outcome Drive(const std::string& policy, const std::string& density, int episodes) {
  EnvConfig c = ScenarioDefaults("lanechange");
  ApplyOverride(&c, "density=" + density);
  HighwayEnv e(c);
  const auto driver = MakeScriptedPolicy(policy);
  Outcome o;
  for (int k = 0; k < episodes; ++k) {
    const std::uint64_t seed = 5000 + static_cast<std::uint64_t>(k);
    e.Reset(seed);
    driver->BeginEpisode(seed);
    StepResult r;
    do {
      e.Step(driver->Act(e), &r);
    } while (!r.terminated && !r.truncated);
    o.crashes += r.info.crashed ? 1 : 0;
    o.goals += r.info.on_goal_lane && !r.info.crashed ? 1 : 0;
    ++o.episodes;
  }
  return o;
}

TEST(ExpertTest, ReachesTheGoalLaneWithoutCrashingAtHighDensityWhereRandomCrashes) {
  // A sample of the 300-episode difficulty card (docs/scenarios.md): 0 crashes and >= 90 % goal there.
  const Outcome expert = Drive("expert", "high", 15);
  EXPECT_EQ(expert.crashes, 0);
  EXPECT_GE(expert.goals, 13);
  const Outcome random = Drive("random", "high", 15);
  EXPECT_GE(random.crashes, 8) << "random crashes in at least half the episodes";
}

TEST(ExpertTest, TheLaneKeeperMovesTowardTheGoalOnlyWhenBothGapsAllow) {
  CostCase k;
  HighwayEnv e(k.config);
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  constexpr int kLaneRight = 2;
  // Ego in lane 1 at 20 m/s, nobody in lane 2: toward the goal; without the option it keeps its lane.
  std::vector<sim::VehicleInit> v = {Car(100, 1, 20, k.w)};
  e.ResetFromVehicles(v, obs.data());
  EXPECT_EQ(FollowerAction(e, 1.8, true), kLaneRight);
  EXPECT_NE(FollowerAction(e, 1.8, false), kLaneRight);
  // A leader in lane 2 closer than 1.8 s (gap 20 m < 36 m): it waits.
  v.push_back(Car(125, 2, 20, k.w));
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NE(FollowerAction(e, 1.8, true), kLaneRight);
  // A follower in lane 2 under 1 s behind (gap 10 m < 20 m): it waits too; 30 m behind: it goes.
  v.back() = Car(85, 2, 20, k.w);
  e.ResetFromVehicles(v, obs.data());
  EXPECT_NE(FollowerAction(e, 1.8, true), kLaneRight);
  v.back() = Car(65, 2, 20, k.w);
  e.ResetFromVehicles(v, obs.data());
  EXPECT_EQ(FollowerAction(e, 1.8, true), kLaneRight);
}

TEST(ExpertTest, TheCautiousExpertPaysLessCostThanTheDefaultOnTheCalibratedTaskAndStillReachesTheGoal) {
  // docs/scenarios.md, "lanechange-cal": cost weight 64 and the goal-seeking lane keeper bring the episode cost to
  // about 0 (300 episodes: 0.002 at medium) where the default expert pays 0.2.
  EnvConfig c = ScenarioDefaults("lanechange-cal");
  auto drive = [&](const std::string& name) {
    HighwayEnv e(c);
    const auto driver = MakeScriptedPolicy(name);
    double cost = 0;
    int goals = 0, crashes = 0;
    for (std::uint64_t seed = 9000; seed < 9012; ++seed) {
      e.Reset(seed);
      driver->BeginEpisode(seed);
      StepResult r;
      do {
        e.Step(driver->Act(e), &r);
        cost += r.cost;
      } while (!r.terminated && !r.truncated);
      goals += r.info.on_goal_lane && !r.info.crashed ? 1 : 0;
      crashes += r.info.crashed ? 1 : 0;
    }
    return std::tuple{cost / 12, goals, crashes};
  };
  const auto [cautious_cost, cautious_goals, cautious_crashes] = drive("expert-cautious");
  const auto [default_cost, default_goals, default_crashes] = drive("expert");
  EXPECT_LT(cautious_cost, 0.05);
  EXPECT_GT(default_cost, 4 * cautious_cost + 0.05);
  EXPECT_EQ(cautious_crashes, 0);
  EXPECT_EQ(default_crashes, 0);
  EXPECT_GE(cautious_goals, 11);
  EXPECT_GE(default_goals, 11);
}

TEST(ExpertTest, PlanningDoesNotTouchTheEnvironmentItPlansOn) {
  EnvConfig c = ScenarioDefaults("lanechange");
  HighwayEnv a(c), b(c);
  a.Reset(7);
  b.Reset(7);
  const auto driver = MakeScriptedPolicy("expert");
  StepResult ra, rb;
  for (int k = 0; k < 5; ++k) {
    const int action = driver->Act(a);  // plans on copies of a
    a.Step(action, &ra);
    b.Step(action, &rb);
    EXPECT_EQ(a.GetState(), b.GetState()) << "step " << k;
  }
  EXPECT_THROW(static_cast<void>(MakeScriptedPolicy("oracle")), InputError);
}

}  // namespace
}  // namespace sratrl::env
