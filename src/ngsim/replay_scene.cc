#include "sratrl/ngsim/replay_scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>

#include "sratrl/core/check.h"

namespace sratrl::ngsim {
namespace {

constexpr double kMaxGap = 0.5;  // [s] longer gaps in a track are not bridged

double Wrap(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

struct Polyline {
  std::vector<Point> p;
  std::vector<double> s;  // arc length at each point
};

struct Projection {
  double s = 0, r = 0, heading = 0;  // along, to the right (m), and the local direction (CommonRoad angle, rad)
};

// Nearest point of the polyline (its first and last segments extended): arc length, signed lateral offset.
Projection Project(const Polyline& l, Point q) {
  Projection best;
  double best_d = std::numeric_limits<double>::infinity();
  const std::size_t segments = l.p.size() - 1;
  for (std::size_t k = 0; k < segments; ++k) {
    const Point a = l.p[k], b = l.p[k + 1];
    const double len = l.s[k + 1] - l.s[k];
    const double ux = (b.x - a.x) / len, uy = (b.y - a.y) / len;
    const double t = (q.x - a.x) * ux + (q.y - a.y) * uy;
    const double lo = k == 0 ? -std::numeric_limits<double>::infinity() : 0.0;
    const double hi = k + 1 == segments ? std::numeric_limits<double>::infinity() : len;
    const double tc = std::clamp(t, lo, hi);
    const double fx = a.x + ux * tc, fy = a.y + uy * tc;
    const double d = std::hypot(q.x - fx, q.y - fy);
    if (d < best_d) {
      best_d = d;
      // Right of the direction u is (u_y, -u_x).
      best = {l.s[k] + tc, (q.x - fx) * uy - (q.y - fy) * ux, std::atan2(uy, ux)};
    }
  }
  return best;
}

Polyline MakePolyline(std::vector<Point> pts) {
  Polyline l;
  for (const Point& q : pts) {
    if (!l.p.empty() && std::hypot(q.x - l.p.back().x, q.y - l.p.back().y) < 1e-9) continue;  // joins repeat a point
    l.s.push_back(l.p.empty() ? 0.0 : l.s.back() + std::hypot(q.x - l.p.back().x, q.y - l.p.back().y));
    l.p.push_back(q);
  }
  return l;
}

}  // namespace

namespace {

/// The problems of one recording, as one-line InputErrors naming its file.
struct SceneError {
  std::string file;
  [[noreturn]] void operator()(const std::string& problem) const {
    throw InputError(fmt::format("{}: {}", file, problem));
  }
};

using Chains = std::vector<std::vector<const Lanelet*>>;

/// Lane chains: from each start lanelet (no predecessor) along the successors.
Chains LaneChains(const Recording& rec, const SceneError& fail) {
  std::map<int, const Lanelet*> by_id;
  for (const Lanelet& l : rec.lanelets) {
    if (l.left.size() != l.right.size()) {
      fail(fmt::format("lanelet {}: left and right bounds have {} and {} points", l.id, l.left.size(), l.right.size()));
    }
    by_id[l.id] = &l;
  }
  auto find = [&](int id) -> const Lanelet* {
    const auto it = by_id.find(id);
    return it == by_id.end() ? nullptr : it->second;
  };
  // Lane chains: from each start lanelet (no predecessor) along the successors.
  std::vector<std::vector<const Lanelet*>> chains;
  for (const Lanelet& l : rec.lanelets) {
    if (!l.predecessors.empty()) continue;
    std::vector<const Lanelet*> chain;
    for (const Lanelet* c = &l; c != nullptr;) {
      if (std::find(chain.begin(), chain.end(), c) != chain.end()) fail(fmt::format("lanelet {}: its chain loops", c->id));
      chain.push_back(c);
      c = c->successors.empty() ? nullptr : find(c->successors.front());
    }
    chains.push_back(std::move(chain));
  }
  return chains;
}

/// The road: the longest walk to the right from a chain with no left neighbour (indices into `chains`, left to
/// right).
std::vector<std::size_t> RoadGroup(const Chains& chains, const SceneError& fail) {
  auto chain_of = [&](int lanelet) {
    for (std::size_t k = 0; k < chains.size(); ++k) {
      for (const Lanelet* l : chains[k]) {
        if (l->id == lanelet) return static_cast<int>(k);
      }
    }
    return -1;
  };
  // Side by side: chain b is right of chain a when any lanelet of a has one of b as its same-direction right
  // neighbour (a ramp or auxiliary lane joins the group where it runs beside the right-most lane).
  auto right_of = [&](std::size_t a) {
    for (const Lanelet* l : chains[a]) {
      if (l->adjacent_right >= 0 && l->adjacent_right_same_direction) {
        const int b = chain_of(l->adjacent_right);
        if (b >= 0 && static_cast<std::size_t>(b) != a) return b;
      }
    }
    return -1;
  };
  auto has_left = [&](std::size_t a) {
    for (const Lanelet* l : chains[a]) {
      if (l->adjacent_left >= 0 && l->adjacent_left_same_direction && chain_of(l->adjacent_left) >= 0) return true;
    }
    return false;
  };
  // The road: the longest walk to the right from a chain with no left neighbour.
  std::vector<std::size_t> group;
  for (std::size_t a = 0; a < chains.size(); ++a) {
    if (has_left(a)) continue;
    std::vector<std::size_t> g{a};
    for (int b = right_of(a); b >= 0 && std::find(g.begin(), g.end(), static_cast<std::size_t>(b)) == g.end();
         b = right_of(static_cast<std::size_t>(g.back()))) {
      g.push_back(static_cast<std::size_t>(b));
    }
    if (g.size() > group.size()) group = g;
  }
  if (group.empty()) fail("no left-most lane (every lane chain has a left neighbour)");
  return group;
}

/// Each lane's centreline and mean bound-to-bound width, the straight road's lane width and each centre's largest
/// error against it; returns the centrelines (the left-most is the road frame's reference).
std::vector<Polyline> LaneGeometry(const Chains& chains, const std::vector<std::size_t>& group, ReplayScene& sc,
                                   const SceneError& fail) {
  std::vector<Polyline> centre;
  for (const std::size_t c : group) {
    std::vector<Point> pts;
    double width_sum = 0;
    int width_n = 0;
    for (const Lanelet* l : chains[c]) {
      for (std::size_t i = 0; i < l->left.size(); ++i) {
        pts.push_back({(l->left[i].x + l->right[i].x) / 2, (l->left[i].y + l->right[i].y) / 2});
        width_sum += std::hypot(l->left[i].x - l->right[i].x, l->left[i].y - l->right[i].y);
        ++width_n;
      }
    }
    centre.push_back(MakePolyline(std::move(pts)));
    if (centre.back().p.size() < 2) fail(fmt::format("lanelet {}: its chain has no length", chains[c].front()->id));
    sc.lane_widths.push_back(width_sum / width_n);
  }
  // Lane centres: offsets of each chain from the left-most centreline, which is the reference (x along it).
  const Polyline& ref = centre.front();
  std::vector<double> offset(group.size(), 0.0);
  for (std::size_t k = 1; k < group.size(); ++k) {
    double sum = 0;
    for (const Point& q : centre[k].p) sum += Project(ref, q).r;
    offset[k] = sum / static_cast<double>(centre[k].p.size());
    if (offset[k] <= offset[k - 1]) {
      fail(fmt::format("lanelet {} is not to the right of lanelet {}", chains[group[k]].front()->id,
                       chains[group[k - 1]].front()->id));
    }
  }
  // The straight road's width: the median spacing of neighbouring centres (a ramp that bends away from the road
  // near the map's end has a larger mean offset and must not widen every lane).
  if (sc.lanes > 1) {
    std::vector<double> spacing;
    for (std::size_t k = 1; k < offset.size(); ++k) spacing.push_back(offset[k] - offset[k - 1]);
    std::sort(spacing.begin(), spacing.end());
    const std::size_t m = spacing.size();
    sc.lane_width = m % 2 == 1 ? spacing[m / 2] : (spacing[m / 2 - 1] + spacing[m / 2]) / 2;
  } else {
    sc.lane_width = sc.lane_widths.front();
  }
  for (std::size_t k = 0; k < group.size(); ++k) {
    double e = 0;
    for (const Point& q : centre[k].p) e = std::max(e, std::abs(Project(ref, q).r - sc.lane_width * static_cast<double>(k)));
    sc.centre_errors.push_back(e);
  }
  return centre;
}

/// The ego, then every track, in the road frame of `ref` (states off the road or before the ego starts dropped).
void PlaceTracks(const Recording& rec, const Polyline& ref, const ReplaySceneOptions& options, ReplayScene& sc) {
  const Projection pe = Project(ref, {rec.ego.x, rec.ego.y});
  const double shift = options.ego_x - pe.s;
  sc.ego_x = options.ego_x;
  sc.ego_y = pe.r;
  sc.ego_heading = -Wrap(rec.ego.heading - pe.heading);
  sc.ego_speed = rec.ego.speed;
  sc.ego_lane = std::clamp(static_cast<int>(std::lround(pe.r / sc.lane_width)), 0, sc.lanes - 1);
  sc.duration = (rec.last_step - rec.ego.step) * rec.dt;
  const double y_lo = -sc.lane_width / 2, y_hi = (sc.lanes - 0.5) * sc.lane_width;
  for (const Track& tr : rec.tracks) {
    ReplayTrack out;
    out.id = tr.id;
    out.length = tr.length;
    out.width = tr.width;
    for (const TrackState& s : tr.states) {
      const double t = (s.step - rec.ego.step) * rec.dt;
      if (t < -1e-9) continue;  // before the ego starts
      const Projection p = Project(ref, {s.x, s.y});
      if (p.r < y_lo || p.r > y_hi) {
        ++sc.dropped_states;
        continue;
      }
      out.states.push_back({t, p.s + shift, p.r, -Wrap(s.heading - p.heading), s.speed});
      out.max_speed = std::max(out.max_speed, s.speed);
    }
    if (out.states.empty()) {
      ++sc.dropped_tracks;
      continue;
    }
    sc.tracks.push_back(std::move(out));
  }
}

}  // namespace

ReplayScene BuildReplayScene(const Recording& rec, const ReplaySceneOptions& options) {
  const SceneError fail{rec.path.empty() ? rec.benchmark_id : rec.path};
  if (rec.lanelets.empty()) fail("no lanelets: the road cannot be built");
  const Chains chains = LaneChains(rec, fail);
  const std::vector<std::size_t> group = RoadGroup(chains, fail);
  ReplayScene sc;
  sc.name = rec.benchmark_id;
  sc.path = rec.path;
  sc.tags = rec.tags;
  sc.lanes = static_cast<int>(group.size());
  const std::vector<Polyline> centre = LaneGeometry(chains, group, sc, fail);
  PlaceTracks(rec, centre.front(), options, sc);
  return sc;
}

namespace {

constexpr double kRawLaneWidth = kLaneWidthFeet * kFeet;

// The window's start for `ego`: the given one, or 1 s after the ego's first record (past NGSIM's entry rows).
std::int64_t RawStart(const RawTrack& ego, const RawReplayOptions& o) {
  return o.start_ms >= 0 ? o.start_ms : ego.states.front().time_ms + 1000;
}

bool OnRawRoad(double y, int lanes) { return y >= -kRawLaneWidth / 2 && y <= (lanes - 0.5) * kRawLaneWidth; }

// The track's state at exactly `time_ms`, or null.
const RawState* RawStateAt(const RawTrack& t, std::int64_t time_ms) {
  const auto it = std::lower_bound(t.states.begin(), t.states.end(), time_ms,
                                   [](const RawState& s, std::int64_t v) { return s.time_ms < v; });
  return it != t.states.end() && it->time_ms == time_ms ? &*it : nullptr;
}

}  // namespace

std::vector<int> RawEgoCandidates(const RawData& data, const RawReplayOptions& o) {
  std::vector<int> out;
  if (data.tracks.empty()) return out;
  for (const RawTrack& t : data.tracks) {
    if (t.period_t0_ms != data.tracks.front().period_t0_ms || t.states.empty()) continue;
    const std::int64_t start = RawStart(t, o);
    const RawState* s = RawStateAt(t, start);
    if (s == nullptr || !OnRawRoad(s->y, o.lanes)) continue;
    if (t.states.back().time_ms < start + static_cast<std::int64_t>(std::llround(o.duration * 1000))) continue;
    out.push_back(t.vehicle_id);
  }
  std::sort(out.begin(), out.end());
  return out;
}

ReplayScene BuildRawReplayScene(const RawData& data, int ego_vehicle, const std::string& name,
                                const RawReplayOptions& o) {
  const std::vector<int> candidates = RawEgoCandidates(data, o);
  if (std::find(candidates.begin(), candidates.end(), ego_vehicle) == candidates.end()) {
    throw InputError(fmt::format("{}: vehicle {} is not on the road throughout the window (candidates: {})", name,
                                 ego_vehicle, candidates.size()));
  }
  const std::int64_t period = data.tracks.front().period_t0_ms;
  const RawTrack* ego = nullptr;
  for (const RawTrack& t : data.tracks) {
    if (t.period_t0_ms == period && t.vehicle_id == ego_vehicle) ego = &t;
  }
  const std::int64_t start = RawStart(*ego, o);
  const auto end = start + static_cast<std::int64_t>(std::llround(o.duration * 1000));
  ReplayScene sc;
  sc.name = name;
  sc.path = name;
  sc.lanes = o.lanes;
  sc.lane_width = kRawLaneWidth;
  sc.lane_widths.assign(static_cast<std::size_t>(o.lanes), kRawLaneWidth);
  sc.centre_errors.assign(static_cast<std::size_t>(o.lanes), 0.0);  // the raw frame's lanes are exactly 12 ft
  sc.duration = static_cast<double>(end - start) / 1000;
  const RawState& e = *RawStateAt(*ego, start);
  const double shift = o.ego_x - e.x;
  sc.ego_x = o.ego_x;
  sc.ego_y = e.y;
  sc.ego_heading = e.heading;  // the raw frame's headings already point along x with y to the right
  sc.ego_speed = e.speed;
  sc.ego_lane = std::clamp(static_cast<int>(std::lround(e.y / kRawLaneWidth)), 0, o.lanes - 1);
  for (const RawTrack& t : data.tracks) {
    if (t.period_t0_ms != period || &t == ego) continue;
    ReplayTrack out;
    out.id = t.vehicle_id;
    out.length = std::isfinite(t.length) ? t.length : 0.0;  // 0: the simulator's body
    out.width = std::isfinite(t.width) ? t.width : 0.0;
    for (const RawState& s : t.states) {
      if (s.time_ms < start || s.time_ms > end) continue;
      if (!OnRawRoad(s.y, o.lanes)) {
        ++sc.dropped_states;
        continue;
      }
      out.states.push_back({static_cast<double>(s.time_ms - start) / 1000, s.x + shift, s.y, s.heading, s.speed});
      out.max_speed = std::max(out.max_speed, s.speed);
    }
    if (out.states.empty()) continue;  // not in the window (or never on the road in it)
    sc.tracks.push_back(std::move(out));
  }
  return sc;
}

void RequirePlausible(const ReplayScene& sc) {
  constexpr double kMaxSpeed = 100, kMaxDistance = 1e4, kMaxSideways = 100;  // [m/s], [m], [m]
  const double y_lo = -kMaxSideways, y_hi = sc.lane_width * (sc.lanes - 1) + kMaxSideways;
  auto check = [&](const std::string& who, double t, double x, double y, double heading, double speed) {
    std::string problem;
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(heading) || !std::isfinite(speed)) {
      problem = "a non-finite position, heading or speed";
    } else if (std::abs(speed) > kMaxSpeed) {
      problem = fmt::format("speed {:g} m/s is beyond {:g} m/s", speed, kMaxSpeed);
    } else if (std::abs(x - sc.ego_x) > kMaxDistance || !(y_lo <= y && y <= y_hi)) {
      problem = fmt::format("position ({:g}, {:g}) m is far off the road", x, y);
    } else {
      return;
    }
    throw InputError(fmt::format("{}: {} at t = {:g} s: {} (a recording error?)", sc.name, who, t, problem));
  };
  check("the ego", 0.0, sc.ego_x, sc.ego_y, sc.ego_heading, sc.ego_speed);
  for (const ReplayTrack& tr : sc.tracks) {
    for (const RoadState& s : tr.states) check(fmt::format("vehicle {}", tr.id), s.t, s.x, s.y, s.heading, s.speed);
  }
}

bool StateAt(const ReplayTrack& track, double t, RoadState* out) {
  const auto& s = track.states;
  if (s.empty() || t < s.front().t - 1e-9 || t > s.back().t + 1e-9) return false;
  // First state at or after t.
  const auto it = std::lower_bound(s.begin(), s.end(), t - 1e-9, [](const RoadState& a, double v) { return a.t < v; });
  if (it == s.begin() || std::abs(it->t - t) <= 1e-9) {
    *out = *it;
    out->t = t;
    return true;
  }
  const RoadState& a = *(it - 1);
  const RoadState& b = *it;
  if (b.t - a.t > kMaxGap + 1e-9) return false;
  const double w = (t - a.t) / (b.t - a.t);
  out->t = t;
  out->x = a.x + w * (b.x - a.x);
  out->y = a.y + w * (b.y - a.y);
  out->heading = Wrap(a.heading + w * Wrap(b.heading - a.heading));
  out->speed = a.speed + w * (b.speed - a.speed);
  return true;
}

std::vector<std::string> ListWindows(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".xml") files.push_back(e.path().string());
      }
      if (files.empty()) throw InputError(fmt::format("{}: no .xml files in this folder", p));
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(p, ec)) {
      out.push_back(p);
    } else {
      throw InputError(fmt::format("{}: no such file or folder", p));
    }
  }
  return out;
}

}  // namespace sratrl::ngsim
