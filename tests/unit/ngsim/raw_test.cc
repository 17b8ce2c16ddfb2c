// The raw NGSIM reader on the two real US-101 samples of ../shared/data/ngsim/ (docs/ngsim.md §1-4): unit
// conversion and frame on hand-checked rows, lane mapping, the three file variants giving the same tracks,
// duplicates and unsorted rows, periods, smoothing, and errors that name the file and the line.
#include "sratrl/ngsim/raw.h"
#include "sratrl/ngsim/car_following.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "../../support/input_error.h"
#include "../../support/test_data.h"

namespace sratrl::ngsim {
namespace {

const std::string kPair = "data/ngsim/us101_leader_follower_pair.csv";
const std::string k200 = "data/ngsim/us101_200veh_149frame_tracks.csv";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) out.push_back(c);
  return out;
}

void ExpectSameTracks(const RawData& a, const RawData& b) {
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (std::size_t i = 0; i < a.tracks.size(); ++i) {
    ASSERT_EQ(a.tracks[i].vehicle_id, b.tracks[i].vehicle_id);
    ASSERT_EQ(a.tracks[i].states.size(), b.tracks[i].states.size());
    for (std::size_t k = 0; k < a.tracks[i].states.size(); ++k) {
      const RawState &s = a.tracks[i].states[k], &t = b.tracks[i].states[k];
      ASSERT_EQ(s.time_ms, t.time_ms);
      ASSERT_DOUBLE_EQ(s.x, t.x);
      ASSERT_DOUBLE_EQ(s.y, t.y);
      ASSERT_DOUBLE_EQ(s.speed, t.speed);
      ASSERT_EQ(s.lane_id, t.lane_id);
      ASSERT_EQ(s.preceding, t.preceding);
    }
  }
}

TEST(NgsimRawTest, LeaderFollowerPairConvertsFeetToMetresFrontToCentreAndKeepsTheLeaderAhead) {
  const RawData d = LoadNgsimRaw(testing::SharedPath(kPair));
  ASSERT_EQ(d.tracks.size(), 2u);
  EXPECT_EQ(d.rows, 1560);
  EXPECT_EQ(d.duplicates, 0);
  EXPECT_TRUE(d.centre_shifted);
  const RawTrack& leader = d.tracks[0];
  const RawTrack& follower = d.tracks[1];
  EXPECT_EQ(leader.vehicle_id, 9);
  EXPECT_EQ(follower.vehicle_id, 12);
  ASSERT_EQ(leader.states.size(), 780u);
  ASSERT_EQ(follower.states.size(), 780u);
  for (std::size_t k = 1; k < leader.states.size(); ++k) {
    EXPECT_EQ(leader.states[k].time_ms - leader.states[k - 1].time_ms, 100) << "contiguous 10 Hz";
  }
  // Row 1 of vehicle 9: local_x 4.801, local_y 123.182 ft, v_vel 5.07 ft/s, v_acc -1.88, v_length 13.0, lane 1,
  // next row local_x 4.798, local_y 123.662 (the heading at the first row is taken from that displacement).
  const RawState& s = leader.states[0];
  const double h = std::atan2((4.798 - 4.801) * 0.3048, (123.662 - 123.182) * 0.3048);
  EXPECT_NEAR(s.heading, h, 1e-12);
  EXPECT_NEAR(s.x, 123.182 * 0.3048 - 6.5 * 0.3048 * std::cos(h), 1e-9);
  EXPECT_NEAR(s.y, (4.801 - 6.0) * 0.3048 - 6.5 * 0.3048 * std::sin(h), 1e-9);
  EXPECT_NEAR(s.speed, 5.07 * 0.3048, 1e-12);
  EXPECT_NEAR(s.acceleration, -1.88 * 0.3048, 1e-12);
  EXPECT_NEAR(leader.length, 13.0 * 0.3048, 1e-12);
  EXPECT_NEAR(leader.width, 5.9 * 0.3048, 1e-12);
  EXPECT_EQ(s.lane_id, 1);
  EXPECT_EQ(MapLaneId(s.lane_id).index, 0);
  EXPECT_EQ(s.preceding, 5);
  for (std::size_t k = 0; k < follower.states.size(); ++k) {
    ASSERT_EQ(follower.states[k].time_ms, leader.states[k].time_ms);
    EXPECT_EQ(follower.states[k].preceding, 9);
    // Bumper gap: centre distance minus half of each length; positive on every frame of the recording.
    const double gap = leader.states[k].x - follower.states[k].x - (leader.length + follower.length) / 2;
    EXPECT_GT(gap, 0) << "frame " << k;
    EXPECT_LT(std::abs(leader.states[k].y), 12 * 0.3048 / 2) << "lane 1 is centred on y = 0";
  }
}

TEST(NgsimRawTest, TheOriginalTxtAndThePortalCsvGiveTheSameTracksAsTheSocrataExport) {
  const std::string socrata = ReadFile(testing::SharedPath(kPair));
  const RawData ref = ParseNgsimRaw(socrata, "socrata.csv");
  // Socrata header: vehicle_id,global_time,local_x,local_y,v_vel,v_acc,v_length,v_width,lane_id,preceding,
  // space_headway,time_headway,location. Frame_ID from an origin of this period, so the period split is one.
  const std::int64_t t0 = 1118847854800 - 100 * 5000;
  std::string txt, portal =
      "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_Length,v_Width,v_Class,"
      "v_Vel,v_Acc,Lane_ID,O_Zone,D_Zone,Int_ID,Section_ID,Direction,Movement,Preceeding,Following,Space_Headway,"
      "Time_Headway,Location\n";
  const auto lines = Lines(socrata);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto c = Cells(lines[i]);
    const std::int64_t frame = (std::stoll(c[1]) - t0) / 100;
    // The original .txt: 18 whitespace-separated columns in the data dictionary's order.
    txt += fmt::format("{} {} 780 {} {} {} 6451000.0 1872000.0 {} {} 2 {} {} {} {} 0 {} {}\n", c[0], frame, c[1], c[2],
                       c[3], c[6], c[7], c[4], c[5], c[8], c[9], c[10], c[11]);
    portal += fmt::format("{},{},780,{},{},{},6451000.0,1872000.0,{},{},2,{},{},{},,,,,,,{},0,{},{},us-101\n", c[0],
                          frame, c[1], c[2], c[3], c[6], c[7], c[4], c[5], c[8], c[9], c[10], c[11]);
  }
  const RawData a = ParseNgsimRaw(txt, "trajectories.txt"), b = ParseNgsimRaw(portal, "portal.csv");
  ExpectSameTracks(ref, a);
  ExpectSameTracks(ref, b);
  EXPECT_EQ(a.tracks[0].period_t0_ms, t0);
  EXPECT_EQ(a.tracks[0].v_class, 2);
}

TEST(NgsimRawTest, DuplicatedAndShuffledRowsGiveTheSameTracksAndSeparatePeriodsStayApart) {
  const std::string socrata = ReadFile(testing::SharedPath(kPair));
  auto lines = Lines(socrata);
  const std::string header = lines[0];
  std::vector<std::string> body(lines.begin() + 1, lines.end());
  std::mt19937 rng(7);
  const std::size_t n = body.size();
  for (std::size_t k = 0; k < n; k += 5) body.push_back(body[k]);  // 20 % exact duplicates
  std::shuffle(body.begin(), body.end(), rng);
  std::string text = header + "\n";
  for (const auto& l : body) text += l + "\n";
  const RawData d = ParseNgsimRaw(text, "shuffled.csv");
  EXPECT_EQ(d.duplicates, 312);
  ExpectSameTracks(ParseNgsimRaw(socrata, "socrata.csv"), d);
  // Two periods: Vehicle_ID 9 in each, told apart by t0 = Global_Time - 100 Frame_ID although the times overlap.
  const std::string two = "Vehicle_ID,Frame_ID,Global_Time,Local_X,Local_Y\n"
                          "9,10,1000,6,100\n9,11,1100,6,104\n"
                          "9,2,1100,18,50\n9,3,1200,18,54\n";
  const RawData p = ParseNgsimRaw(two, "periods.csv");
  ASSERT_EQ(p.tracks.size(), 2u);
  EXPECT_EQ(p.tracks[0].period_t0_ms, 0);
  EXPECT_EQ(p.tracks[1].period_t0_ms, 900);
  EXPECT_FALSE(p.centre_shifted);
  EXPECT_NEAR(p.tracks[0].states[0].x, 100 * 0.3048, 1e-12) << "no v_Length: the front centre stays";
  EXPECT_NEAR(p.tracks[1].states[0].y, 12 * 0.3048, 1e-12) << "Local_X 18 ft: lane 2's centre";
  EXPECT_NEAR(p.tracks[0].states[0].speed, 4 * 0.3048 / 0.1, 1e-9) << "no v_Vel: speed from the positions";
}

TEST(NgsimRawTest, LaneIdsMapToTheStraightRoadOfTheHighwayEnvReplays) {
  for (int id = 1; id <= 5; ++id) EXPECT_EQ(MapLaneId(id).index, id - 1);
  EXPECT_EQ(MapLaneId(1).kind, LaneKind::kMainline);
  EXPECT_EQ(MapLaneId(6).kind, LaneKind::kAuxiliary);
  EXPECT_EQ(MapLaneId(6).index, 5);
  EXPECT_EQ(MapLaneId(7).kind, LaneKind::kOnRamp);
  EXPECT_EQ(MapLaneId(8).kind, LaneKind::kOffRamp);
  EXPECT_EQ(MapLaneId(7).index, -1);
  EXPECT_EQ(MapLaneId(0).kind, LaneKind::kUnknown);
  EXPECT_EQ(MapLaneId(9).kind, LaneKind::kUnknown);
}

TEST(NgsimRawTest, SavitzkyGolayKeepsCubicsExactlyAndSmoothingCutsTheImplausibleAccelerations) {
  std::vector<double> cubic;
  for (int k = 0; k < 40; ++k) cubic.push_back(0.01 * k * k * k - 0.3 * k * k + 2 * k - 5);
  const auto s = SavitzkyGolay(cubic, 21, 3);
  for (std::size_t k = 0; k < cubic.size(); ++k) EXPECT_NEAR(s[k], cubic[k], 1e-6) << k << " (edges included)";
  EXPECT_EQ(SavitzkyGolay({1.0, 2.0, 4.0}, 21, 3).size(), 3u) << "a track shorter than the window";
  EXPECT_NEAR(SavitzkyGolay({1.0, 2.0, 4.0}, 21, 3)[2], 4.0, 1e-9);
  // The 200-vehicle file: share of states with |a| > 3 m/s^2, from the raw positions vs Savitzky-Golay (21, 3).
  auto share = [](const RawData& d) {
    double n = 0, high = 0;
    for (const RawTrack& t : d.tracks) {
      for (const RawState& st : t.states) {
        ++n;
        high += std::abs(st.acceleration) > 3 ? 1 : 0;
      }
    }
    return high / n;
  };
  const std::string text = ReadFile(testing::SharedPath(k200));
  RawOptions raw;
  raw.smooth = false;
  const RawData d = ParseNgsimRaw(text, "200veh.csv", raw);
  ASSERT_EQ(d.tracks.size(), 200u);
  for (const RawTrack& t : d.tracks) EXPECT_EQ(t.states.size(), 149u);
  // Without v_Acc the unsmoothed acceleration is NaN; derive it from the positions for the comparison.
  RawOptions smooth;
  smooth.smooth = true;
  const RawData sm = ParseNgsimRaw(text, "200veh.csv", smooth);
  RawOptions nearly_raw;  // window 1 = no smoothing, same derivative path
  nearly_raw.smooth = true;
  nearly_raw.window = 1;
  nearly_raw.order = 0;
  const double before = share(ParseNgsimRaw(text, "200veh.csv", nearly_raw)), after = share(sm);
  std::printf("share of |a| > 3 m/s^2: raw positions %.3f, Savitzky-Golay(21,3) %.3f\n", before, after);
  EXPECT_GT(before, 0.15) << "docs/ngsim.md: 21.5 % from raw finite differences";
  EXPECT_LT(after, before / 3);
}

// docs/ngsim.md §7: the follower (12) behind the replayed leader (9) under the simulator's IDM, against the
// recording: 77.9 s with a real stop-and-go. Measured (docs/ngsim-replay.md): with highway-env's IDM (T = 1.5 s,
// d0 = 10 m centre to centre) the follower tracks the speeds (RMSE ~1 m/s) and never collides, but keeps about
// 1.7 times the recorded gap (these drivers follow at ~0.8 s); with T = 0.8 s the gap error falls by ~40 %.
// SRATRL_FOLLOWING_CSV=FILE writes the default trace.
TEST(NgsimRawTest, IdmBehindTheReplayedLeaderIsCollisionFreeTracksTheSpeedAndKeepsALongerGap) {
  const RawData d = LoadNgsimRaw(testing::SharedPath(kPair));
  const FollowingTrace t = FollowRecordedLeader(d.tracks[0], d.tracks[1]);
  ASSERT_EQ(t.samples.size(), 780u);
  EXPECT_FALSE(t.collided);
  EXPECT_GT(t.min_simulated_gap, 1.0);
  EXPECT_GT(t.min_recorded_gap, 0.0);
  double min_recorded_speed = 1e9, sim_gap = 0, rec_gap = 0;
  for (const auto& s : t.samples) {
    min_recorded_speed = std::min(min_recorded_speed, s.recorded_speed);
    sim_gap += s.simulated_gap;
    rec_gap += s.recorded_gap;
  }
  EXPECT_LT(min_recorded_speed, 0.1) << "the follower comes to a full stop in the recording";
  EXPECT_LT(t.speed_rmse, 1.5);
  EXPECT_GT(sim_gap / rec_gap, 1.3) << "IDM's T = 1.5 s is a longer headway than these drivers keep";
  sim::IdmParams close;
  close.time_wanted = 0.8;
  const FollowingTrace c = FollowRecordedLeader(d.tracks[0], d.tracks[1], close);
  EXPECT_FALSE(c.collided);
  EXPECT_LT(c.gap_rmse, 0.7 * t.gap_rmse);
  std::printf("IDM follower, T = 1.5 s: gap RMSE %.2f m, speed RMSE %.2f m/s, min gap %.2f m (recorded %.2f m), mean "
              "gap %.2f m (recorded %.2f m)\n", t.gap_rmse, t.speed_rmse, t.min_simulated_gap, t.min_recorded_gap,
              sim_gap / 780, rec_gap / 780);
  std::printf("IDM follower, T = 0.8 s: gap RMSE %.2f m, speed RMSE %.2f m/s, min gap %.2f m\n", c.gap_rmse,
              c.speed_rmse, c.min_simulated_gap);
  if (const char* out = std::getenv("SRATRL_FOLLOWING_CSV")) {
    std::string csv = "time,recorded_gap,simulated_gap,recorded_speed,simulated_speed\n";
    for (const auto& s : t.samples) {
      csv += fmt::format("{},{},{},{},{}\n", s.time, s.recorded_gap, s.simulated_gap, s.recorded_speed, s.simulated_speed);
    }
    WriteFileAtomic(out, csv);
  }
  EXPECT_THROW((void)FollowRecordedLeader(d.tracks[0], RawTrack{}), InputError);
}

std::string ErrorOf(const std::string& text) {
  return testing::InputErrorOf([&] { (void)ParseNgsimRaw(text, "bad.csv"); });
}

TEST(NgsimRawTest, MalformedFilesNameTheFileTheLineAndTheProblem) {
  const std::string h = "vehicle_id,global_time,local_x,local_y\n";
  EXPECT_EQ(ErrorOf(""), "bad.csv: no data rows");
  EXPECT_EQ(ErrorOf("\f\n\v \t\r\n"), "bad.csv: no data rows");  // blank by isspace (a fuzz finding)
  EXPECT_EQ(ErrorOf("vehicle_id,local_x,local_y\n1,2,3\n"),
            "bad.csv: line 1: no 'global_time' column (names are matched case-insensitively)");
  EXPECT_EQ(ErrorOf(h + "1,1000,6,x\n"), "bad.csv: line 2: column 'local_y': 'x' is not a number");
  EXPECT_EQ(ErrorOf(h + "1,1000,6\n"), "bad.csv: line 2: 3 fields, expected 4");
  // Non-finite values: a position has no default (NaN or empty was read through an empty optional), infinity is
  // not a number.
  EXPECT_EQ(ErrorOf(h + "1,1000,nan,7\n"), "bad.csv: line 2: column 'local_x' is empty or NaN");
  EXPECT_EQ(ErrorOf(h + "1,1000,6,\n"), "bad.csv: line 2: column 'local_y' is empty or NaN");
  EXPECT_EQ(ErrorOf(h + "1,1000,inf,7\n"), "bad.csv: line 2: column 'local_x': 'inf' is not a number");
  EXPECT_EQ(ErrorOf(h + "1,1000,6,-inf\n"), "bad.csv: line 2: column 'local_y': '-inf' is not a number");
  EXPECT_EQ(ErrorOf(h + "1.5,1000,6,7\n"), "bad.csv: line 2: column 'vehicle_id': 1.5 is not an integer");
  EXPECT_EQ(ErrorOf(h + "1,1050,6,7\n"), "bad.csv: line 2: Global_Time 1050 is not on NGSIM's 100 ms grid");
  EXPECT_EQ(ErrorOf("1 2 3\n"), "bad.csv: line 1: no header and 3 fields (the original .txt has 18)");
  EXPECT_EQ(ErrorOf("Local_X,local_x,vehicle_id\n"), "bad.csv: line 1: column 'local_x' twice");
  const RawData other = ParseNgsimRaw(h.substr(0, h.size() - 1) + ",location\n1,1000,6,7,i-80\n1,1100,6,8,us-101\n", "x.csv");
  EXPECT_EQ(other.other_locations, 1);
  EXPECT_EQ(other.tracks.at(0).states.size(), 1u);
  EXPECT_THROW((void)LoadNgsimRaw("/nonexistent.csv"), InputError);
}

}  // namespace
}  // namespace sratrl::ngsim
