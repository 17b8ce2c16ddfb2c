// The network simulator's roads and graph against the real highway-env (shared/reference/family): every lane of
// each env's network, bit for bit and in graph order; the closest lane of every recorded vehicle at every step
// (what on_state_update computes); the route every recorded vehicle was planned at reset.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "../support/test_data.h"
#include "sratrl/env/family/roads.h"

namespace sratrl::env::family {
namespace {

namespace fs = std::filesystem;
using sim::net::LaneIndex;
using sim::net::LaneShape;
using sim::net::RoadNetwork;

std::vector<std::string> FamilyFiles() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(testing::SharedPath("reference/family"))) {
    if (e.path().extension() == ".json") files.push_back(e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

RoadNetwork RoadOf(const std::string& env_id) {
  if (env_id == "merge-v0") return MergeRoad();
  if (env_id == "roundabout-v0") return RoundaboutRoad();
  EXPECT_EQ(env_id, "intersection-v0");
  return IntersectionRoad();
}

LaneIndex IndexOf(const RoadNetwork& net, const nlohmann::json& j) {
  return {net.FindNode(j[0].get<std::string>()), net.FindNode(j[1].get<std::string>()),
          j[2].is_null() ? LaneIndex::kNoId : j[2].get<int>()};
}

class FamilyRoad : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    doc_ = testing::LoadSharedJson("reference/family/" + GetParam());
    net_ = RoadOf(doc_["env_id"].get<std::string>());
  }
  nlohmann::json doc_;
  RoadNetwork net_;
};

TEST_P(FamilyRoad, EveryLaneIsBitIdenticalInGraphOrder) {
  std::vector<std::pair<LaneIndex, const sim::net::Lane*>> ours;
  for (const auto& e : net_.Edges()) {
    for (std::size_t k = 0; k < e.lanes.size(); ++k) ours.push_back({{e.from, e.to, static_cast<int>(k)}, &e.lanes[k]});
  }
  const auto& lanes = doc_["road"]["lanes"];
  ASSERT_EQ(ours.size(), lanes.size());
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const auto& j = lanes[i];
    const sim::net::Lane& l = *ours[i].second;
    const std::string where = GetParam() + " lane " + net_.Describe(ours[i].first);
    ASSERT_EQ(ours[i].first, IndexOf(net_, j["index"])) << where;
    EXPECT_EQ(l.width, j["width"].get<double>()) << where;
    EXPECT_EQ(l.speed_limit, j["speed_limit"].get<double>()) << where;
    EXPECT_EQ(l.forbidden, j["forbidden"].get<bool>()) << where;
    EXPECT_EQ(l.priority, j["priority"].get<int>()) << where;
    EXPECT_EQ(l.length, j["length"].get<double>()) << where;
    EXPECT_EQ(std::to_string(static_cast<int>(l.line_types[0])), j["line_types"][0].get<std::string>()) << where;
    EXPECT_EQ(std::to_string(static_cast<int>(l.line_types[1])), j["line_types"][1].get<std::string>()) << where;
    const std::string cls = j["class"];
    if (cls == "CircularLane") {
      ASSERT_EQ(l.shape, LaneShape::kCircular) << where;
      EXPECT_EQ(l.center.x, j["center"][0].get<double>()) << where;
      EXPECT_EQ(l.center.y, j["center"][1].get<double>()) << where;
      EXPECT_EQ(l.radius, j["radius"].get<double>()) << where;
      EXPECT_EQ(l.start_phase, j["start_phase"].get<double>()) << where;
      EXPECT_EQ(l.end_phase, j["end_phase"].get<double>()) << where;
      // The recorder writes clockwise = (direction < 0), the opposite of the constructor argument of that name
      // (highway-env's y axis points down: its "clockwise" turns counter-clockwise on screen).
      EXPECT_EQ(l.dir < 0, j["clockwise"].get<bool>()) << where;
    } else {
      ASSERT_EQ(l.shape, cls == "SineLane" ? LaneShape::kSine : LaneShape::kStraight) << where;
      EXPECT_EQ(l.start.x, j["start"][0].get<double>()) << where;
      EXPECT_EQ(l.start.y, j["start"][1].get<double>()) << where;
      EXPECT_EQ(l.end.x, j["end"][0].get<double>()) << where;
      EXPECT_EQ(l.end.y, j["end"][1].get<double>()) << where;
      if (cls == "SineLane") {
        EXPECT_EQ(l.amplitude, j["amplitude"].get<double>()) << where;
        EXPECT_EQ(l.pulsation, j["pulsation"].get<double>()) << where;
        EXPECT_EQ(l.phase, j["phase"].get<double>()) << where;
      }
    }
  }
}

TEST_P(FamilyRoad, TheClosestLaneOfEveryRecordedVehicleIsItsRecordedLane) {
  int checked = 0;
  const auto check = [&](const nlohmann::json& v, const std::string& where) {
    const LaneIndex got = net_.ClosestLaneIndex({v["x"].get<double>(), v["y"].get<double>()}, v["heading"].get<double>());
    EXPECT_EQ(net_.Describe(got), net_.Describe(IndexOf(net_, v["lane_index"]))) << where << " uid " << v["uid"];
    ++checked;
  };
  for (const auto& v : doc_["initial"]["vehicles"]) check(v, "initial");
  for (const auto& step : doc_["steps"]) {
    for (const auto& v : step["vehicles"]) check(v, "step " + step["t"].dump());
  }
  EXPECT_GT(checked, 10);
}

TEST_P(FamilyRoad, EveryInitialRouteIsTheBreadthFirstRouteToItsLastNode) {
  // plan_route_to(destination) = [lane] + the BFS path's edges; the destination is the route's last node.
  for (const auto& v : doc_["initial"]["vehicles"]) {
    if (!v.contains("route") || v["route"].is_null() || v["route"].size() < 2) continue;
    const auto& route = v["route"];
    const LaneIndex lane = IndexOf(net_, v["lane_index"]);
    const std::vector<int> path = net_.ShortestPath(lane.to, net_.FindNode(route.back()[1].get<std::string>()));
    ASSERT_EQ(path.size(), route.size()) << "uid " << v["uid"];  // nodes lane.to ... destination
    for (std::size_t k = 1; k < route.size(); ++k) {
      EXPECT_EQ(net_.NodeName(path[k - 1]), route[k][0].get<std::string>()) << "uid " << v["uid"] << " edge " << k;
      EXPECT_EQ(net_.NodeName(path[k]), route[k][1].get<std::string>()) << "uid " << v["uid"] << " edge " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Files, FamilyRoad, ::testing::ValuesIn(FamilyFiles()), [](const auto& param_info) {
  std::string name = param_info.param.substr(0, param_info.param.size() - 5);
  for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
});

}  // namespace
}  // namespace sratrl::env::family
