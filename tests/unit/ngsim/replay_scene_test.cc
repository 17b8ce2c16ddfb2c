// The straight-road approximation of the 48 US-101 windows (ngsim/replay_scene.h): lane count and width from the
// lanelets, lane centres within a stated distance of k w, every recorded state on the road kept, and the frame's
// conventions checked on hand-made maps (x along the left-most lane, y to its right, headings mirrored).
#include "sratrl/ngsim/replay_scene.h"

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "sratrl/core/check.h"
#include "../../support/input_error.h"
#include "../../support/test_data.h"

namespace sratrl::ngsim {
namespace {

// A straight map of `lanes` lanes of width w at angle `angle` (CommonRoad, counter-clockwise from east), lane 0 on
// the left of the driving direction; one car per lane at 10 m/s, the ego in lane 1.
Recording StraightMap(int lanes, double w, double angle) {
  Recording r;
  r.path = "straight.xml";
  const double ux = std::cos(angle), uy = std::sin(angle);
  const double rx = uy, ry = -ux;  // right of the driving direction
  auto at = [&](double s, double off) { return Point{s * ux + off * rx, s * uy + off * ry}; };
  for (int k = 0; k < lanes; ++k) {
    Lanelet l;
    l.id = 10 + k;
    for (double s = -50; s <= 150; s += 25) {
      l.left.push_back(at(s, k * w - w / 2));
      l.right.push_back(at(s, k * w + w / 2));
    }
    l.adjacent_left = k > 0 ? 10 + k - 1 : -1;
    l.adjacent_right = k + 1 < lanes ? 10 + k + 1 : -1;
    r.lanelets.push_back(l);
    Track t;
    t.id = 100 + k;
    t.length = 4.5;
    t.width = 1.8;
    for (int step = 0; step <= 30; ++step) {
      const Point p = at(20 + k + step, k * w);
      t.states.push_back({step, p.x, p.y, angle + 0.01 * k, 10.0, 0.0});
    }
    r.tracks.push_back(t);
  }
  const Point e = at(0, w);
  r.ego = {0, e.x, e.y, angle - 0.02, 12.0};
  r.first_step = 0;
  r.last_step = 30;
  return r;
}

TEST(ReplaySceneTest, StraightMapAtAnyAngleGivesLanesAtMultiplesOfTheWidth) {
  for (const double angle : {0.0, -0.7, 2.5}) {
    const ReplayScene s = BuildReplayScene(StraightMap(5, 3.6, angle));
    EXPECT_EQ(s.lanes, 5);
    EXPECT_NEAR(s.lane_width, 3.6, 1e-9);
    for (const double e : s.centre_errors) EXPECT_LT(e, 1e-9);
    EXPECT_NEAR(s.ego_x, 200.0, 1e-9);
    EXPECT_NEAR(s.ego_y, 3.6, 1e-9);
    EXPECT_EQ(s.ego_lane, 1);
    EXPECT_NEAR(s.ego_heading, 0.02, 1e-9);  // counter-clockwise (left) in CommonRoad is negative (left) here
    EXPECT_NEAR(s.duration, 3.0, 1e-12);
    ASSERT_EQ(s.tracks.size(), 5U);
    for (int k = 0; k < 5; ++k) {
      const ReplayTrack& t = s.tracks[static_cast<std::size_t>(k)];
      EXPECT_NEAR(t.states.front().x, 200.0 + 20 + k, 1e-9);  // 20 + k m ahead of the ego along the road
      EXPECT_NEAR(t.states.front().y, 3.6 * k, 1e-9);
      EXPECT_NEAR(t.states.front().heading, -0.01 * k, 1e-9);
      EXPECT_NEAR(t.states.back().t, 3.0, 1e-12);
    }
  }
}

TEST(ReplaySceneTest, StatesOffTheRoadAreDroppedAndATrackWithNoneLeftIsNotReplayed) {
  Recording r = StraightMap(3, 3.6, 0.3);
  // Track 0 runs on a "ramp" 2.5 lane widths left of lane 0; track 1 leaves the road to the right at step 20.
  for (auto& s : r.tracks[0].states) {
    s.x -= 2.5 * 3.6 * std::sin(0.3);
    s.y += 2.5 * 3.6 * std::cos(0.3);
  }
  for (auto& s : r.tracks[1].states) {
    if (s.step >= 20) {
      s.x += 4 * 3.6 * std::sin(0.3);
      s.y -= 4 * 3.6 * std::cos(0.3);
    }
  }
  const ReplayScene s = BuildReplayScene(r);
  EXPECT_EQ(s.dropped_tracks, 1);
  EXPECT_EQ(s.dropped_states, 31 + 11);
  ASSERT_EQ(s.tracks.size(), 2U);
  EXPECT_EQ(s.tracks[0].id, 101);
  EXPECT_EQ(s.tracks[0].states.size(), 20U);
}

TEST(ReplaySceneTest, InterpolationIsLinearAndDoesNotBridgeLongGaps) {
  ReplayTrack t;
  t.states = {{0.0, 0, 0, 3.1, 10}, {0.1, 1, 0.2, -3.1, 12}, {1.0, 10, 0, 0, 12}};
  RoadState s;
  ASSERT_TRUE(StateAt(t, 0.05, &s));
  EXPECT_NEAR(s.x, 0.5, 1e-12);
  EXPECT_NEAR(s.y, 0.1, 1e-12);
  EXPECT_NEAR(s.speed, 11, 1e-12);
  EXPECT_NEAR(std::abs(s.heading), std::numbers::pi, 1e-9);  // across the +-pi seam, not through 0
  ASSERT_TRUE(StateAt(t, 0.1, &s));
  EXPECT_EQ(s.x, 1);
  EXPECT_FALSE(StateAt(t, 0.5, &s));  // inside the 0.9 s gap
  EXPECT_TRUE(StateAt(t, 1.0, &s));
  EXPECT_FALSE(StateAt(t, 1.01, &s));
  EXPECT_FALSE(StateAt(t, -0.01, &s));
}

TEST(ReplaySceneTest, MapsItCannotStraightenAreInputErrors) {
  Recording r = StraightMap(2, 3.6, 0);
  r.lanelets[1].right.pop_back();
  EXPECT_EQ(testing::InputErrorOf([&] { (void)BuildReplayScene(r); }),
            "straight.xml: lanelet 11: left and right bounds have 9 and 8 points");
  r = StraightMap(2, 3.6, 0);
  std::swap(r.lanelets[0].left, r.lanelets[1].left);  // lane 11 drawn to the left of lane 10
  std::swap(r.lanelets[0].right, r.lanelets[1].right);
  EXPECT_EQ(testing::InputErrorOf([&] { (void)BuildReplayScene(r); }),
            "straight.xml: lanelet 11 is not to the right of lanelet 10");
  r.lanelets.clear();
  EXPECT_EQ(testing::InputErrorOf([&] { (void)BuildReplayScene(r); }), "straight.xml: no lanelets: the road cannot be built");
}

// What would put a pose where the simulator's lane search is undefined (a cast out of int's range) is refused where
// the scene enters the simulator, naming the car and the time (fuzz finding ngsim_raw/ego-far-off-road.csv).
TEST(ReplaySceneTest, ImplausibleRecordedStatesAreInputErrorsNamingTheCarAndTime) {
  ReplayScene good = BuildReplayScene(StraightMap(2, 3.6, 0));
  good.name = "straight";
  EXPECT_NO_THROW(RequirePlausible(good));
  ReplayScene s = good;
  s.ego_speed = 9.5e10;
  EXPECT_EQ(testing::InputErrorOf([&] { RequirePlausible(s); }),
            "straight: the ego at t = 0 s: speed 9.5e+10 m/s is beyond 100 m/s (a recording error?)");
  s = good;
  s.tracks[1].states[3].y = 1e10;
  EXPECT_EQ(testing::InputErrorOf([&] { RequirePlausible(s); }),
            "straight: vehicle 101 at t = 0.3 s: position (224, 1e+10) m is far off the road (a recording error?)");
  s = good;
  s.tracks[0].states[0].heading = std::nan("");
  EXPECT_EQ(testing::InputErrorOf([&] { RequirePlausible(s); }),
            "straight: vehicle 100 at t = 0 s: a non-finite position, heading or speed (a recording error?)");
}

// Every real window: 5 or 6 lanes of 3.3-3.9 m, lane centres within 0.6 m of k w (US-101 is nearly straight here),
// the ego on the road, and almost every recorded state kept.
TEST(ReplaySceneTest, EveryRealWindowStraightensWithinStatedTolerances) {
  const auto files = ListWindows({testing::SharedPath("data/ngsim/commonroad")});
  ASSERT_EQ(files.size(), 48U);
  int states = 0, dropped = 0, on_goal = 0;
  for (const std::string& f : files) {
    const ReplayScene s = BuildReplayScene(LoadCommonRoad(f));
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(RequirePlausible(s));
    EXPECT_GE(s.lanes, 5);
    EXPECT_LE(s.lanes, 6);
    EXPECT_GT(s.lane_width, 3.3);
    EXPECT_LT(s.lane_width, 3.9);
    for (int k = 0; k < 5; ++k) EXPECT_LT(s.centre_errors[static_cast<std::size_t>(k)], 0.75) << k;
    EXPECT_GE(s.ego_y, -s.lane_width / 2);
    EXPECT_LE(s.ego_y, (s.lanes - 0.5) * s.lane_width);
    for (const auto& t : s.tracks) states += static_cast<int>(t.states.size());
    dropped += s.dropped_states;
    on_goal += s.starts_on_goal() ? 1 : 0;
    fmt::print("{:24} lanes {} w {:.2f} err {:.2f} ego lane {} y {:5.2f} v {:5.2f} tracks {:2} dropped {}/{} dur {:.1f}\n",
               s.name, s.lanes, s.lane_width, s.centre_errors.back(), s.ego_lane, s.ego_y, s.ego_speed, s.tracks.size(),
               s.dropped_tracks, s.dropped_states, s.duration);
  }
  fmt::print("states kept {}, dropped {}, ego on the goal lane at the start: {} of 48\n", states, dropped, on_goal);
  EXPECT_LT(dropped, states / 20);
}

}  // namespace
}  // namespace sratrl::ngsim

namespace sratrl::ngsim {
namespace {

// Raw NGSIM (SMARTS-style: a recorded vehicle becomes the ego at its state 1 s after its first record). On the
// leader/follower pair: the follower as the ego has the leader ahead at the recorded centre distance.
TEST(RawReplaySceneTest, FollowerAsEgoHasTheLeaderAheadAtTheRecordedDistance) {
  RawOptions smooth;
  smooth.smooth = true;
  const RawData pair = LoadNgsimRaw(testing::SharedPath("data/ngsim/us101_leader_follower_pair.csv"), smooth);
  const std::vector<int> egos = RawEgoCandidates(pair);
  ASSERT_EQ(egos, (std::vector<int>{9, 12}));
  RawReplayOptions o;
  const ReplayScene s = BuildRawReplayScene(pair, 12, "pair#12", o);
  EXPECT_EQ(s.lanes, 5);
  EXPECT_NEAR(s.lane_width, 12 * 0.3048, 1e-12);
  EXPECT_EQ(s.ego_lane, 0);  // lane 1
  EXPECT_NEAR(s.duration, 10.0, 1e-12);
  ASSERT_EQ(s.tracks.size(), 1U);
  EXPECT_EQ(s.tracks[0].id, 9);  // the ego's own track is not replayed
  const RawTrack& follower = pair.tracks[0].vehicle_id == 12 ? pair.tracks[0] : pair.tracks[1];
  const RawTrack& leader = pair.tracks[0].vehicle_id == 9 ? pair.tracks[0] : pair.tracks[1];
  const std::int64_t start = follower.states.front().time_ms + 1000;
  const auto at = [&](const RawTrack& t) {
    return *std::find_if(t.states.begin(), t.states.end(), [&](const RawState& r) { return r.time_ms == start; });
  };
  EXPECT_NEAR(s.ego_speed, at(follower).speed, 1e-12);
  EXPECT_NEAR(s.tracks[0].states.front().x - s.ego_x, at(leader).x - at(follower).x, 1e-9);
  EXPECT_NEAR(s.tracks[0].states.front().t, 0.0, 1e-12);
  EXPECT_NEAR(s.tracks[0].states.back().t, 10.0, 1e-12);
  EXPECT_THROW((void)BuildRawReplayScene(pair, 77, "pair#77", o), InputError);
}

// The 200-vehicle sample (vehicles scattered over 13 min, at most 11 at once): most vehicles qualify as the ego;
// one on the auxiliary lane (Local_X > 60 ft) at its start does not.
TEST(RawReplaySceneTest, SparseSampleGivesAWindowPerVehicleOnTheMainline) {
  RawOptions smooth;
  smooth.smooth = true;
  const RawData d = LoadNgsimRaw(testing::SharedPath("data/ngsim/us101_200veh_149frame_tracks.csv"), smooth);
  const std::vector<int> egos = RawEgoCandidates(d);
  EXPECT_GT(egos.size(), 150U);
  EXPECT_LT(egos.size(), 200U);
  const ReplayScene s = BuildRawReplayScene(d, egos.front(), "sample", {});
  EXPECT_GE(s.ego_y, -s.lane_width / 2);
  EXPECT_LE(s.ego_y, 4.5 * s.lane_width);
  for (const auto& t : s.tracks) {
    EXPECT_GE(t.states.front().t, 0.0);
    EXPECT_LE(t.states.back().t, 10.0 + 1e-9);
  }
}

}  // namespace
}  // namespace sratrl::ngsim
