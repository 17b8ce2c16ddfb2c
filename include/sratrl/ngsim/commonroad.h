// Recorded traffic from CommonRoad scenario XML (the US-101 windows of ../shared/data/ngsim/commonroad/): the
// lanelet map, every dynamic obstacle's track and the planning problem's initial state, where the replayed ego
// starts. Three format versions (docs/ngsim.md, the data's PROVENANCE.md):
//   2017a  <obstacle><role>dynamic</role>, states only in <trajectory>, <time> in seconds;
//   2018b  <obstacle><role>dynamic</role>, <initialState> + <trajectory>, <time> in integer steps;
//   2020a  <dynamicObstacle>, <initialState> + <trajectory>, integer steps.
// As the data's summarize.py does, a file whose version is 2017a/2018a or that holds a fractional time is read in
// seconds (step = round(t / dt)). Parsed with pugixml; no LibTorch, no simulator.
#pragma once

#include <string>
#include <vector>

namespace sratrl::ngsim {

struct Point {
  double x = 0, y = 0;
};

struct Lanelet {
  int id = 0;
  std::vector<Point> left, right;  // bounds, in driving direction
  std::vector<int> predecessors, successors;
  int adjacent_left = -1, adjacent_right = -1;  // lanelet ids, -1: none
  bool adjacent_left_same_direction = true, adjacent_right_same_direction = true;
  std::string type;  // <laneletType> where given ("urban", ...), else empty
};

/// One recorded state: vehicle centre (m), heading (rad), speed (m/s), acceleration (m/s^2, NaN where absent).
struct TrackState {
  int step = 0;
  double x = 0, y = 0, heading = 0, speed = 0, acceleration = 0;
};

struct Track {
  int id = 0;
  std::string type;  // "car", ...
  double length = 0, width = 0;
  std::vector<TrackState> states;  // ascending steps, no step twice
};

struct EgoStart {
  int step = 0;
  double x = 0, y = 0, heading = 0, speed = 0;
};

struct Recording {
  std::string path, benchmark_id, format;
  double dt = 0.1;
  std::vector<std::string> tags;
  std::vector<Lanelet> lanelets;
  std::vector<Track> tracks;  // dynamic obstacles; static ones are counted, not kept
  int static_obstacles = 0;
  EgoStart ego;
  int first_step = 0, last_step = 0;  // over every track's states

  /// Tracks with a state at `step`.
  [[nodiscard]] int PresentAt(int step) const;
  /// Tracks whose first state is after first_step.
  [[nodiscard]] int Entering() const;
  [[nodiscard]] double Duration() const { return (last_step - first_step) * dt; }
};

/// Loads a CommonRoad file. A malformed file is an InputError naming the file, the line (XML syntax) or the element
/// (e.g. "dynamicObstacle 298, state 4: no <velocity>") and the problem; never a crash.
[[nodiscard]] Recording LoadCommonRoad(const std::string& path);
/// The same from XML text; `name` stands for the file in messages.
[[nodiscard]] Recording ParseCommonRoad(const std::string& xml, const std::string& name);

}  // namespace sratrl::ngsim
