// The CommonRoad loader on the 48 real US-101 windows of ../shared/data/ngsim/commonroad/: every file loads (three
// format versions) with the statistics of its PROVENANCE.md table (computed there by summarize.py, a separate
// Python reader), and malformed input is an InputError naming the file and the element or line.
#include "sratrl/ngsim/commonroad.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "../../support/input_error.h"
#include "../../support/test_data.h"

namespace sratrl::ngsim {
namespace {

const std::string kDir = "data/ngsim/commonroad";

struct ProvenanceRow {
  std::string format;
  double dt, duration, max_dvdt;
  int steps, tracks, max_present, at_end, entering, lanelets;
  double median_present;
};

// The statistics table of PROVENANCE.md: "| benchmark ID | fmt | dt s | steps | dur s | dyn obst | max at once |
// median at once | at end | entering | max dv/dt m/s2 | lanelets | PPs | bytes | traffic fp |".
std::map<std::string, ProvenanceRow> ProvenanceTable() {
  std::istringstream in(ReadFile(testing::SharedPath(kDir + "/PROVENANCE.md")));
  std::map<std::string, ProvenanceRow> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string c; std::getline(cs, c, '|');) {
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      cells.push_back(c);
    }
    if (cells.size() < 16 || (cells[2] != "2017a" && cells[2] != "2018b" && cells[2] != "2020a")) continue;
    ProvenanceRow r;
    r.format = cells[2];
    r.dt = std::stod(cells[3]);
    r.steps = std::stoi(cells[4]);
    r.duration = std::stod(cells[5]);
    r.tracks = std::stoi(cells[6]);
    r.max_present = std::stoi(cells[7]);
    r.median_present = std::stod(cells[8]);
    r.at_end = std::stoi(cells[9]);
    r.entering = std::stoi(cells[10]);
    r.max_dvdt = std::stod(cells[11]);
    r.lanelets = std::stoi(cells[12]);
    rows[cells[1]] = r;
  }
  return rows;
}

TEST(CommonRoadTest, EveryWindowLoadsWithTheStatisticsOfItsProvenanceTable) {
  const auto table = ProvenanceTable();
  ASSERT_EQ(table.size(), 48u) << "PROVENANCE.md lists 48 files";
  int files = 0, tracks = 0;
  std::map<std::string, int> formats;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SharedPath(kDir))) {
    if (entry.path().extension() != ".xml") continue;
    ++files;
    const Recording r = LoadCommonRoad(entry.path().string());
    const std::string id = entry.path().stem().string();
    ASSERT_TRUE(table.count(id)) << id;
    const ProvenanceRow& p = table.at(id);
    SCOPED_TRACE(id);
    EXPECT_EQ(r.benchmark_id, id);
    EXPECT_EQ(r.format, p.format);
    EXPECT_DOUBLE_EQ(r.dt, p.dt);
    EXPECT_EQ(r.last_step - r.first_step + 1, p.steps);
    EXPECT_NEAR(r.Duration(), p.duration, 0.051);  // the table rounds to 0.1 s
    EXPECT_EQ(static_cast<int>(r.tracks.size()), p.tracks);
    EXPECT_EQ(static_cast<int>(r.lanelets.size()), p.lanelets);
    EXPECT_EQ(r.PresentAt(r.last_step), p.at_end);
    EXPECT_EQ(r.Entering(), p.entering);
    std::vector<int> present;
    double max_dvdt = 0;
    for (int k = r.first_step; k <= r.last_step; ++k) present.push_back(r.PresentAt(k));
    for (const Track& t : r.tracks) {
      for (std::size_t k = 1; k < t.states.size(); ++k) {
        if (t.states[k].step == t.states[k - 1].step + 1) {
          max_dvdt = std::max(max_dvdt, std::abs(t.states[k].speed - t.states[k - 1].speed) / r.dt);
        }
      }
      EXPECT_GT(t.length, 0);
      EXPECT_GT(t.width, 0);
    }
    EXPECT_EQ(*std::max_element(present.begin(), present.end()), p.max_present);
    std::sort(present.begin(), present.end());
    const std::size_t n = present.size();
    const double median = n % 2 ? present[n / 2] : 0.5 * (present[n / 2 - 1] + present[n / 2]);
    EXPECT_DOUBLE_EQ(median, p.median_present);
    EXPECT_NEAR(max_dvdt, p.max_dvdt, 0.051) << "the noise indicator: largest speed change between steps / dt";
    EXPECT_EQ(r.ego.step, r.first_step) << "the planning problem starts with the recording";
    tracks += static_cast<int>(r.tracks.size());
    ++formats[r.format];
  }
  EXPECT_EQ(files, 48);
  EXPECT_EQ(tracks, 1386) << "PROVENANCE.md: total dynamic obstacles";
  EXPECT_EQ(formats["2017a"], 2);
  EXPECT_EQ(formats["2018b"], 19);
  EXPECT_EQ(formats["2020a"], 27);
}

// Hand-read from the files: the first obstacle of the 2017a file (times in seconds) and of a 2020a file.
TEST(CommonRoadTest, StatesAreReadInStepsWhateverTheFormatsTimeUnit) {
  const Recording a = LoadCommonRoad(testing::SharedPath(kDir + "/NGSIM_US101_1.xml"));
  const Track& t = a.tracks.front();
  EXPECT_EQ(t.id, 724);
  EXPECT_EQ(t.type, "car");
  EXPECT_DOUBLE_EQ(t.length, 5.4864);
  EXPECT_DOUBLE_EQ(t.width, 1.6459);
  ASSERT_GE(t.states.size(), 2u);
  EXPECT_EQ(t.states[0].step, 0);
  EXPECT_EQ(t.states[1].step, 1) << "<time> 0.1 s is step 1";
  EXPECT_DOUBLE_EQ(t.states[1].x, 209.3163);
  EXPECT_DOUBLE_EQ(t.states[1].y, -2.2799);
  EXPECT_DOUBLE_EQ(t.states[1].heading, 0.028555);
  EXPECT_DOUBLE_EQ(t.states[1].speed, 19.9431);
  EXPECT_DOUBLE_EQ(t.states[1].acceleration, 0.0);
  EXPECT_EQ(a.lanelets.front().id, 200);
  EXPECT_EQ(a.lanelets.front().adjacent_right, 202);
  EXPECT_TRUE(a.lanelets.front().adjacent_right_same_direction);
  EXPECT_DOUBLE_EQ(a.ego.speed, 16.7853);
  const Recording b = LoadCommonRoad(testing::SharedPath(kDir + "/USA_US101-3_1_T-1.xml"));
  const Track& u = b.tracks.front();
  EXPECT_EQ(u.id, 298);
  EXPECT_EQ(u.states[0].step, 0) << "the initialState";
  EXPECT_DOUBLE_EQ(u.states[1].x, 93.5825);
  EXPECT_DOUBLE_EQ(b.ego.heading, -0.72348);
  EXPECT_DOUBLE_EQ(b.ego.speed, 9.653);
  EXPECT_EQ(b.lanelets.front().type, "urban");
}

std::string Minimal(const std::string& obstacle_state) {
  return R"(<?xml version="1.0"?>
<commonRoad benchmarkID="T" commonRoadVersion="2020a" timeStepSize="0.1">
  <lanelet id="1"><leftBound><point><x>0</x><y>2</y></point><point><x>100</x><y>2</y></point></leftBound>
    <rightBound><point><x>0</x><y>-2</y></point><point><x>100</x><y>-2</y></point></rightBound></lanelet>
  <dynamicObstacle id="7"><type>car</type><shape><rectangle><length>4</length><width>2</width></rectangle></shape>
    <initialState>)" + obstacle_state + R"(</initialState></dynamicObstacle>
  <planningProblem id="9"><initialState><position><point><x>0</x><y>0</y></point></position>
    <orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>20</exact></velocity>
  </initialState></planningProblem>
</commonRoad>)";
}

std::string MessageOf(const std::string& xml) {
  return testing::InputErrorOf([&] { (void)ParseCommonRoad(xml, "bad.xml"); });
}

TEST(CommonRoadTest, MalformedInputNamesTheFileTheElementOrLineAndTheProblem) {
  const std::string ok = "<position><point><x>1</x><y>0</y></point></position><orientation><exact>0</exact>"
                         "</orientation><time><exact>0</exact></time><velocity><exact>20</exact></velocity>";
  EXPECT_EQ(ParseCommonRoad(Minimal(ok), "ok.xml").tracks.size(), 1u);
  EXPECT_TRUE(std::isnan(ParseCommonRoad(Minimal(ok), "ok.xml").tracks[0].states[0].acceleration));
  EXPECT_EQ(MessageOf(Minimal(ok.substr(0, ok.find("<velocity>")))),
            "bad.xml: dynamicObstacle 7, state 0: no <velocity>");
  std::string bad_x = ok;
  bad_x.replace(bad_x.find("<x>1</x>"), 8, "<x>1m</x>");
  EXPECT_EQ(MessageOf(Minimal(bad_x)), "bad.xml: dynamicObstacle 7, state 0: <x> is not a number ('1m')");
  for (const char* non_finite : {"nan", "inf", "-inf", "1e999"}) {  // none is a position
    std::string x = ok;
    x.replace(x.find("<x>1</x>"), 8, std::string("<x>") + non_finite + "</x>");
    EXPECT_EQ(MessageOf(Minimal(x)),
              std::string("bad.xml: dynamicObstacle 7, state 0: <x> is not a number ('") + non_finite + "')");
  }
  std::string interval = ok;
  interval.replace(interval.find("<exact>20</exact>"), 17, "<intervalStart>1</intervalStart>");
  EXPECT_NE(MessageOf(Minimal(interval)).find("<velocity> is an interval"), std::string::npos);
  EXPECT_EQ(MessageOf("<commonRoad>\n<lanelet id=\"1\">\n</commonRoad>"),
            "bad.xml: line 3: XML error: Start-end tags mismatch");
  EXPECT_NE(MessageOf("<root/>").find("not a CommonRoad file"), std::string::npos);
  std::string no_problem = Minimal(ok);
  no_problem.erase(no_problem.find("<planningProblem"), no_problem.find("</commonRoad>") - no_problem.find("<planningProblem"));
  EXPECT_NE(MessageOf(no_problem).find("no <planningProblem>"), std::string::npos);
  std::string bad_id = Minimal(ok);
  bad_id.replace(bad_id.find("id=\"7\""), 6, "id=\"x\"");
  EXPECT_NE(MessageOf(bad_id).find("'id' is not an integer ('x')"), std::string::npos);
  EXPECT_THROW((void)LoadCommonRoad("/nonexistent/window.xml"), InputError);
  // Every truncation of a real file is an InputError or a valid prefix, never a crash.
  const std::string real = ReadFile(testing::SharedPath(kDir + "/USA_US101-4_2_T-1.xml"));
  for (std::size_t cut = 0; cut < real.size(); cut += real.size() / 97) {
    try {
      (void)ParseCommonRoad(real.substr(0, cut), "cut.xml");
    } catch (const InputError&) {
    }
  }
}

}  // namespace
}  // namespace sratrl::ngsim
