#include "sratrl/ngsim/commonroad.h"

#include <fmt/format.h>

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"

namespace sratrl::ngsim {
namespace {

// Where a value is read, for messages: "dynamicObstacle 298, state 4".
struct Context {
  const std::string& file;
  std::string where;
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(fmt::format("{}: {}: {}", file, where, problem));
  }
};

std::string Trim(const char* s) {
  std::string t = s;
  const auto a = t.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return t.substr(a, t.find_last_not_of(" \t\r\n") - a + 1);
}

double Number(const pugi::xml_node& node, const Context& c, const char* what) {
  const std::string text = Trim(node.child_value());
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    c.Fail(fmt::format("<{}> is not a number ('{}')", what, text));
  }
  return v;
}

/// <name><exact>v</exact></name> (or a bare number); an interval is refused: recorded states are exact.
double Exact(const pugi::xml_node& parent, const char* name, const Context& c) {
  const pugi::xml_node n = parent.child(name);
  if (!n) c.Fail(fmt::format("no <{}>", name));
  if (const pugi::xml_node e = n.child("exact")) return Number(e, c, name);
  if (n.child("intervalStart")) c.Fail(fmt::format("<{}> is an interval, not an exact value", name));
  return Number(n, c, name);
}

int Id(const pugi::xml_node& node, const char* attr, const Context& c) {
  const pugi::xml_attribute a = node.attribute(attr);
  if (!a) c.Fail(fmt::format("no '{}' attribute", attr));
  const std::string text = Trim(a.value());
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    c.Fail(fmt::format("'{}' is not an integer ('{}')", attr, text));
  }
  return v;
}

Point ReadPoint(const pugi::xml_node& p, const Context& c) {
  return {Exact(p, "x", c), Exact(p, "y", c)};
}

std::vector<Point> Bound(const pugi::xml_node& lanelet, const char* name, const Context& c) {
  const pugi::xml_node b = lanelet.child(name);
  if (!b) c.Fail(fmt::format("no <{}>", name));
  std::vector<Point> pts;
  for (const pugi::xml_node p : b.children("point")) pts.push_back(ReadPoint(p, c));
  if (pts.size() < 2) c.Fail(fmt::format("<{}> has {} points (at least 2)", name, pts.size()));
  return pts;
}

Lanelet ReadLanelet(const pugi::xml_node& n, const std::string& file) {
  Context c{file, "lanelet"};
  Lanelet l;
  l.id = Id(n, "id", c);
  c.where = fmt::format("lanelet {}", l.id);
  l.left = Bound(n, "leftBound", c);
  l.right = Bound(n, "rightBound", c);
  for (const pugi::xml_node p : n.children("predecessor")) l.predecessors.push_back(Id(p, "ref", c));
  for (const pugi::xml_node s : n.children("successor")) l.successors.push_back(Id(s, "ref", c));
  auto adjacent = [&](const char* name, int& id, bool& same) {
    if (const pugi::xml_node a = n.child(name)) {
      id = Id(a, "ref", c);
      const std::string dir = a.attribute("drivingDir").value();
      if (dir != "same" && dir != "opposite") c.Fail(fmt::format("<{}> drivingDir '{}' (same or opposite)", name, dir));
      same = dir == "same";
    }
  };
  adjacent("adjacentLeft", l.adjacent_left, l.adjacent_left_same_direction);
  adjacent("adjacentRight", l.adjacent_right, l.adjacent_right_same_direction);
  l.type = Trim(n.child("laneletType").child_value());
  return l;
}

int StepOf(const pugi::xml_node& state, double dt, bool seconds, const Context& c) {
  const double t = Exact(state, "time", c);
  const double k = seconds ? t / dt : t;
  if (std::abs(k - std::round(k)) > 1e-6) c.Fail(fmt::format("time {} is not on the {} s grid", t, dt));
  if (std::abs(k) > 1e8) c.Fail(fmt::format("time {} is out of range", t));
  return static_cast<int>(std::lround(k));
}

TrackState ReadState(const pugi::xml_node& s, double dt, bool seconds, const Context& c) {
  TrackState st;
  st.step = StepOf(s, dt, seconds, c);
  const pugi::xml_node point = s.child("position").child("point");
  if (!point) c.Fail("no <position><point>");
  const Point p = ReadPoint(point, c);
  st.x = p.x;
  st.y = p.y;
  st.heading = Exact(s, "orientation", c);
  st.speed = Exact(s, "velocity", c);
  st.acceleration = s.child("acceleration") ? Exact(s, "acceleration", c) : std::nan("");
  return st;
}

Track ReadTrack(const pugi::xml_node& n, double dt, bool seconds, const std::string& file) {
  Context c{file, n.name()};
  Track t;
  t.id = Id(n, "id", c);
  c.where = fmt::format("{} {}", n.name(), t.id);
  t.type = Trim(n.child("type").child_value());
  const pugi::xml_node rect = n.child("shape").child("rectangle");
  if (!rect) c.Fail("no <shape><rectangle>");
  t.length = Number(rect.child("length"), c, "length");
  t.width = Number(rect.child("width"), c, "width");
  if (t.length <= 0 || t.width <= 0) c.Fail(fmt::format("non-positive size {} x {}", t.length, t.width));
  std::vector<pugi::xml_node> states;
  if (const pugi::xml_node ini = n.child("initialState")) states.push_back(ini);
  for (const pugi::xml_node s : n.child("trajectory").children("state")) states.push_back(s);
  if (states.empty()) c.Fail("no states");
  const std::string base = c.where;
  for (std::size_t k = 0; k < states.size(); ++k) {
    c.where = fmt::format("{}, state {}", base, k);
    t.states.push_back(ReadState(states[k], dt, seconds, c));
  }
  c.where = base;
  std::stable_sort(t.states.begin(), t.states.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
  for (std::size_t k = 1; k < t.states.size(); ++k) {
    if (t.states[k].step == t.states[k - 1].step) c.Fail(fmt::format("two states at step {}", t.states[k].step));
  }
  return t;
}

bool HasFractionalTime(const pugi::xml_node& root) {
  for (const pugi::xpath_node t : root.select_nodes("//time/*")) {
    const std::string text = Trim(t.node().child_value());
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec == std::errc() && v != std::floor(v)) return true;
  }
  return false;
}

}  // namespace

int Recording::PresentAt(int step) const {
  int n = 0;
  for (const Track& t : tracks) {
    n += std::binary_search(t.states.begin(), t.states.end(), TrackState{step},
                            [](const TrackState& a, const TrackState& b) { return a.step < b.step; })
             ? 1
             : 0;
  }
  return n;
}

int Recording::Entering() const {
  return static_cast<int>(
      std::count_if(tracks.begin(), tracks.end(), [&](const Track& t) { return t.states.front().step > first_step; }));
}

Recording ParseCommonRoad(const std::string& xml, const std::string& name) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_buffer(xml.data(), xml.size());
  if (!ok) {
    const auto offset = static_cast<std::size_t>(std::max<std::ptrdiff_t>(ok.offset, 0));
    const auto line = 1 + std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(std::min(offset, xml.size())), '\n');
    throw InputError(fmt::format("{}: line {}: XML error: {}", name, line, ok.description()));
  }
  const pugi::xml_node root = doc.child("commonRoad");
  const Context c{name, "<commonRoad>"};
  if (!root) c.Fail("not a CommonRoad file (no <commonRoad> root element)");
  Recording r;
  r.path = name;
  r.benchmark_id = root.attribute("benchmarkID").value();
  r.format = root.attribute("commonRoadVersion").value();
  if (r.format.empty()) c.Fail("no commonRoadVersion attribute");
  r.dt = root.attribute("timeStepSize").as_double(0.1);
  if (!(r.dt > 0 && r.dt < 10)) c.Fail(fmt::format("timeStepSize {} out of range", root.attribute("timeStepSize").value()));
  std::istringstream tags(root.attribute("tags").value());
  for (std::string t; tags >> t;) r.tags.push_back(t);
  for (const pugi::xml_node t : root.child("scenarioTags").children()) r.tags.emplace_back(t.name());
  const bool seconds = r.format == "2017a" || r.format == "2018a" || HasFractionalTime(root);

  for (const pugi::xml_node l : root.children("lanelet")) r.lanelets.push_back(ReadLanelet(l, name));
  if (r.lanelets.empty()) c.Fail("no lanelets");
  for (const pugi::xml_node o : root.children()) {
    const std::string tag = o.name();
    if (tag == "dynamicObstacle") {
      r.tracks.push_back(ReadTrack(o, r.dt, seconds, name));
    } else if (tag == "staticObstacle") {
      ++r.static_obstacles;
    } else if (tag == "obstacle") {
      const std::string role = Trim(o.child("role").child_value());
      if (role == "dynamic") {
        r.tracks.push_back(ReadTrack(o, r.dt, seconds, name));
      } else if (role == "static") {
        ++r.static_obstacles;
      } else {
        Context{name, fmt::format("obstacle {}", o.attribute("id").value())}.Fail(
            fmt::format("<role> '{}' (dynamic or static)", role));
      }
    }
  }
  if (r.tracks.empty()) c.Fail("no dynamic obstacles");
  r.first_step = r.tracks.front().states.front().step;
  r.last_step = r.tracks.front().states.back().step;
  for (const Track& t : r.tracks) {
    r.first_step = std::min(r.first_step, t.states.front().step);
    r.last_step = std::max(r.last_step, t.states.back().step);
  }
  const pugi::xml_node problem = root.child("planningProblem");
  if (!problem) c.Fail("no <planningProblem> (the ego's initial state)");
  const Context pc{name, fmt::format("planningProblem {}", problem.attribute("id").value())};
  const pugi::xml_node ini = problem.child("initialState");
  if (!ini) pc.Fail("no <initialState>");
  const pugi::xml_node point = ini.child("position").child("point");
  if (!point) pc.Fail("no <position><point>");
  const Point p = ReadPoint(point, pc);
  r.ego = {StepOf(ini, r.dt, seconds, pc), p.x, p.y, Exact(ini, "orientation", pc), Exact(ini, "velocity", pc)};
  return r;
}

Recording LoadCommonRoad(const std::string& path) { return ParseCommonRoad(ReadFile(path), path); }

}  // namespace sratrl::ngsim
