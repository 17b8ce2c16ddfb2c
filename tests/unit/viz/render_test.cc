#include "sratrl/viz/render.h"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>

#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"

namespace sratrl::viz {
namespace {

using Px = std::array<int, 3>;

Px At(const Image& img, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

// Four 5 m lanes, the ego at x = 100 in lane 1 at 20 m/s, one other car 30 m ahead in lane 2; no HUD.
Scene TwoCars() {
  Scene s;
  s.lanes = 4;
  s.lane_width = 5;
  s.goal_lane = 3;
  s.vehicles = {{100, 5, 0, 5, 2, false}, {130, 10, 0, 5, 2, false}};
  s.ego_speed = 20;
  s.ego_lane = s.ego_target_lane = 1;
  s.t_safe = 1.2;
  return s;
}

const RenderOptions kNoHud{600, 150, 5.0, 0.3, false};

// Screen position of world (x, y) for TwoCars() under kNoHud: ego at x = 180, road centre (y = 7.5) at row 75.
int Sx(double x) { return static_cast<int>(180 + (x - 100) * 5.0); }
int Sy(double y) { return static_cast<int>(75 + (y - 7.5) * 5.0); }

TEST(RenderTest, CarsAreDrawnAtTheirPositionsInTheirColours) {
  const Image img = Render(TwoCars(), kNoHud);
  ASSERT_EQ(img.rgb.size(), 600u * 150u * 3u);
  EXPECT_EQ(At(img, Sx(100), Sy(5)), (Px{50, 200, 0}));     // ego
  EXPECT_EQ(At(img, Sx(130), Sy(10)), (Px{100, 200, 255}));  // other
  Scene crashed = TwoCars();
  crashed.vehicles[1].crashed = true;
  EXPECT_EQ(At(Render(crashed, kNoHud), Sx(131), Sy(10)), (Px{255, 100, 100}));
}

TEST(RenderTest, TheGoalLaneIsTintedAndTheThwZoneReachesTSafeTimesSpeed) {
  const Image img = Render(TwoCars(), kNoHud);
  const Px road = At(img, Sx(60), Sy(10));  // lane 2, behind the ego
  EXPECT_EQ(road, (Px{100, 100, 100}));
  EXPECT_NE(At(img, Sx(60), Sy(15)), road);  // goal lane 3
  // The zone runs from the ego's front bumper (x = 102.5) for 1.2 s * 20 m/s = 24 m.
  EXPECT_NE(At(img, Sx(102.5 + 23), Sy(5)), At(img, Sx(60), Sy(5)));
  EXPECT_EQ(At(img, Sx(102.5 + 25), Sy(5)), At(img, Sx(60), Sy(5)));
  Scene no_zone = TwoCars();
  no_zone.t_safe = 0;
  EXPECT_EQ(At(Render(no_zone, kNoHud), Sx(102.5 + 23), Sy(5)), At(img, Sx(60), Sy(5)));
}

TEST(RenderTest, DrawingIsDeterministicAndTheHudChangesOnlyItsStrip) {
  Scene s = TwoCars();
  const Image a = Render(s, kNoHud), b = Render(s, kNoHud);
  EXPECT_EQ(a.rgb, b.rgb);
  RenderOptions hud = kNoHud;
  hud.hud = true;
  s.step = 3;
  const Image h3 = Render(s, hud);
  s.step = 4;
  const Image h4 = Render(s, hud);
  EXPECT_NE(h3.rgb, h4.rgb);
  const std::size_t strip = 18u * 600u * 3u;
  EXPECT_TRUE(std::equal(h3.rgb.begin() + strip, h3.rgb.end(), h4.rgb.begin() + strip));
}

TEST(RenderTest, BadSizesAreInputErrorsAndPngsAreWrittenWhole) {
  EXPECT_THROW((void)Render(TwoCars(), {0, 150, 5.0, 0.3, false}), InputError);
  EXPECT_THROW((void)Render(TwoCars(), {600, 150, -1.0, 0.3, false}), InputError);
  const auto path = std::filesystem::temp_directory_path() / "sratrl_render_test.png";
  WritePng(Render(TwoCars(), kNoHud), path.string());
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  // A path below a regular file cannot be written.
  EXPECT_THROW(WritePng(Render(TwoCars(), kNoHud), path.string() + "/x.png"), InputError);
  std::filesystem::remove(path);
}

// Two 3-step episodes from x = 0: one covers 40 m, the other 60 m; the first changes lane at step 2.
env::RecordedEpisode Straight(double distance, bool change) {
  env::RecordedEpisode ep;
  ep.config.lanes = 4;
  ep.config.lane_width = 5;
  ep.config.reward = "lanechange";
  for (int k = 0; k < 3; ++k) {
    env::RecordedStep s;
    s.t = k;
    const int lane = change && k >= 2 ? 2 : 1;
    s.vehicles = {{distance * k / 2, 5.0 * lane, 0, 20, lane, lane, false}};
    ep.steps.push_back(s);
  }
  return ep;
}

// The reference 50 m ahead is out of the initial panel's view (240 px at 5 px/m, the ego at 72 px): an arrow at
// the right edge, with its distance, stands for it.
TEST(SnapshotTest, AReferenceOutOfViewIsAnArrowAtThePanelsEdge) {
  const RenderOptions panel{240, 110, 5.0, 0.3, false};
  const Image img = SnapshotStrip({{"a", Straight(50, false)}}, panel);
  const Px yellow{255, 217, 25};
  int edge = 0, elsewhere = 0;
  for (int y = 0; y < 110; ++y) {
    for (int x = 0; x < 240; ++x) {
      if (At(img, x, y) == yellow) ++(x >= 226 ? edge : elsewhere);
    }
  }
  EXPECT_GT(edge, 10) << "the arrow";
  EXPECT_GT(elsewhere, 10) << "its label, left of the arrow";
}

TEST(SnapshotTest, ThreePanelsPerEpisodeAndTheReferenceLineComparesProgress) {
  const RenderOptions panel{400, 110, 4.0, 0.3, false};
  const Image img = SnapshotStrip({{"a", Straight(40, true)}, {"b", Straight(60, false)}, {"c", Straight(50, false)}},
                                  panel);
  ASSERT_EQ(img.width, 1200);
  ASSERT_EQ(img.height, 330 + 24) << "three rows and the colour key";
  EXPECT_EQ(At(img, 17, 330 + 12), (Px{50, 200, 0})) << "the key's first swatch: the ego's colour";
  // Median progress 50 m: the line is 10 m ahead of a's ego in its final panel, at c's ego, 10 m behind b's.
  const int ego_x = 2 * 400 + 120, road_top_row = 17;  // in lane 0 of each row
  const Px yellow{255, 217, 25};  // (1, 0.85, 0.1)
  EXPECT_EQ(At(img, ego_x + 40, road_top_row), yellow);          // row a
  EXPECT_EQ(At(img, ego_x - 40, 110 + road_top_row), yellow);    // row b
  EXPECT_EQ(At(img, ego_x, 220 + road_top_row), yellow);         // row c
  EXPECT_NE(At(img, ego_x + 40, 110 + road_top_row), yellow);
  EXPECT_THROW((void)SnapshotStrip({}), InputError);
}

}  // namespace
}  // namespace sratrl::viz
