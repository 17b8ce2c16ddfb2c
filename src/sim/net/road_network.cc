#include "sratrl/sim/net/road_network.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

namespace sratrl::sim::net {

int RoadNetwork::Node(std::string_view name) {
  if (const int n = FindNode(name); n >= 0) return n;
  names_.emplace_back(name);
  return static_cast<int>(names_.size()) - 1;
}

int RoadNetwork::FindNode(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

std::string RoadNetwork::Describe(const LaneIndex& i) const {
  const auto name = [&](int n) -> std::string_view {
    return n >= 0 && n < static_cast<int>(names_.size()) ? std::string_view(names_[static_cast<std::size_t>(n)]) : "?";
  };
  std::string out = "(";
  out.append(name(i.from)).append(", ").append(name(i.to)).append(", ");
  out.append(i.id == LaneIndex::kNoId ? std::string("None") : std::to_string(i.id)).append(")");
  return out;
}

void RoadNetwork::AddLane(std::string_view from, std::string_view to, const Lane& lane) {
  const int f = Node(from), t = Node(to);
  bool added = false;
  for (Edge& e : edges_) {
    if (e.from == f && e.to == t) {
      e.lanes.push_back(lane);
      added = true;
      break;
    }
  }
  if (!added) {
    // A new edge goes after the last edge of its from node (a Python dict of dicts keeps that order).
    auto last_of_from = edges_.end();
    for (auto it = edges_.begin(); it != edges_.end(); ++it) {
      if (it->from == f) last_of_from = it + 1;
    }
    edges_.insert(last_of_from, Edge{f, t, {lane}});
  }
  Reindex();
}

void RoadNetwork::Reindex() {
  nodes_ = static_cast<int>(names_.size());
  edge_of_.assign(static_cast<std::size_t>(nodes_ * nodes_), -1);
  flat_.clear();
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    edge_of_[static_cast<std::size_t>(e.from * nodes_ + e.to)] = static_cast<int>(k);
    for (std::size_t id = 0; id < e.lanes.size(); ++id) {
      flat_.push_back({{e.from, e.to, static_cast<int>(id)}, &e.lanes[id]});
    }
  }
}

RoadNetwork::RoadNetwork(const RoadNetwork& o) : names_(o.names_), edges_(o.edges_) { Reindex(); }

RoadNetwork& RoadNetwork::operator=(const RoadNetwork& o) {
  if (this != &o) {
    names_ = o.names_;
    edges_ = o.edges_;
    Reindex();
  }
  return *this;
}

const Lane& RoadNetwork::GetLane(const LaneIndex& i) const {
  const Edge* e = FindEdge(i.from, i.to);
  if (e == nullptr) throw std::out_of_range("no road " + Describe(i));
  const int id = i.id == LaneIndex::kNoId && e->lanes.size() == 1 ? 0 : i.id;
  if (id < 0 || id >= static_cast<int>(e->lanes.size())) throw std::out_of_range("no lane " + Describe(i));
  return e->lanes[static_cast<std::size_t>(id)];
}

int RoadNetwork::LaneCount(int from, int to) const {
  const Edge* e = FindEdge(from, to);
  return e == nullptr ? 0 : static_cast<int>(e->lanes.size());
}

bool RoadNetwork::HasOutgoing(int node) const {
  return std::any_of(edges_.begin(), edges_.end(), [&](const Edge& e) { return e.from == node; });
}

LaneIndex RoadNetwork::ClosestLaneIndex(Vec2 p, double heading, const LaneIndex& hint) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(heading)) {
    // np.argmin: the first NaN wins; evaluate every lane in order.
    LaneIndex best;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < flat_.size(); ++k) {
      const double d = DistanceWithHeading(*flat_[k].lane, p, heading);
      if (k == 0 || d < best_d || std::isnan(d)) {
        best = flat_[k].index;
        best_d = d;
        if (std::isnan(d)) return best;
      }
    }
    return best;
  }
  // The minimum of (distance, graph position) is np.argmin's choice whatever the evaluation order; a lane is
  // skipped only when an exact lower bound of its distance is above the best so far (LaneDistanceLowerBound).
  std::size_t best_k = flat_.size();
  double best_d = std::numeric_limits<double>::infinity();
  const auto consider = [&](std::size_t k) {
    const Lane& l = *flat_[k].lane;
    if (best_k < flat_.size()) {
      // Exact culls: the distance is at least the Euclidean distance to the lane's box, and at least the bound.
      const double reach = best_d + 1e-6;
      if (LaneBoxDistanceSq(l, p) > reach * reach) return;
      if (l.shape != LaneShape::kStraight && LaneDistanceLowerBound(l, p) > best_d) return;
    }
    const double d = DistanceWithHeading(l, p, heading);
    if (d < best_d || (d == best_d && k < best_k)) {
      best_d = d;
      best_k = k;
    }
  };
  std::size_t hint_k = flat_.size();
  if (hint.from >= 0) {
    for (std::size_t k = 0; k < flat_.size(); ++k) {
      if (flat_[k].index == hint) hint_k = k;
    }
    if (hint_k < flat_.size()) consider(hint_k);
  }
  for (std::size_t k = 0; k < flat_.size(); ++k) {
    if (k != hint_k) consider(k);
  }
  return flat_[best_k].index;
}

std::pair<int, double> RoadNetwork::NextLaneGivenNextRoad(const LaneIndex& current, int next_to, int next_id,
                                                          Vec2 position) const {
  const int n_next = LaneCount(current.to, next_to);
  if (LaneCount(current.from, current.to) == n_next) {
    if (next_id == LaneIndex::kNoId) next_id = current.id;
  } else {
    // The lane nearest to the projected point (the first of equals); a route's id is not used here.
    double best = std::numeric_limits<double>::infinity();
    for (int l = 0; l < n_next; ++l) {
      const double d = Distance(GetLane({current.to, next_to, l}), position);
      if (l == 0 || d < best) {
        best = d;
        next_id = l;
      }
    }
  }
  return {next_id, Distance(GetLane({current.to, next_to, next_id}), position)};
}

LaneIndex RoadNetwork::NextLane(const LaneIndex& current, Route* route, Vec2 position) const {
  int next_to = -1, next_id = LaneIndex::kNoId;
  if (route != nullptr && !route->empty()) {
    if (route->front().SameRoad(current)) route->erase(route->begin());
    if (!route->empty() && route->front().from == current.to) {
      next_to = route->front().to;
      next_id = route->front().id;
    }
  }
  const Lane& lane = GetLane(current);
  const LaneCoords c = LocalCoordinates(lane, position);
  const Vec2 projected = LanePosition(lane, c.s, 0);
  if (next_to < 0) {
    // min over graph[to]'s edges of their best lane's distance; a dead end (KeyError) keeps the current index.
    bool found = false;
    double best = 0;
    int best_to = -1, best_id = LaneIndex::kNoId;
    for (const Edge& e : edges_) {
      if (e.from != current.to) continue;
      const auto [id, d] = NextLaneGivenNextRoad(current, e.to, LaneIndex::kNoId, projected);
      if (!found || d < best) {
        found = true;
        best = d;
        best_to = e.to;
        best_id = id;
      }
    }
    if (!found) return current;
    return {current.to, best_to, best_id};
  }
  if (FindEdge(current.to, next_to) == nullptr) throw std::out_of_range("no road " + Describe({current.to, next_to}));
  return {current.to, next_to, NextLaneGivenNextRoad(current, next_to, next_id, projected).first};
}

std::vector<int> RoadNetwork::ShortestPath(int start, int goal) const {
  std::deque<std::pair<int, std::vector<int>>> queue;
  queue.push_back({start, {start}});
  while (!queue.empty()) {
    auto [node, path] = std::move(queue.front());
    queue.pop_front();
    if (!HasOutgoing(node)) return {};  // bfs_paths yields [] first
    std::vector<int> next;
    for (const Edge& e : edges_) {
      if (e.from == node && std::find(path.begin(), path.end(), e.to) == path.end()) next.push_back(e.to);
    }
    std::sort(next.begin(), next.end(), [&](int a, int b) { return NodeName(a) < NodeName(b); });
    for (const int n : next) {
      std::vector<int> extended = path;
      extended.push_back(n);
      if (n == goal) return extended;
      if (HasOutgoing(n)) queue.push_back({n, std::move(extended)});
    }
  }
  return {};
}

std::vector<LaneIndex> RoadNetwork::SideLanes(const LaneIndex& i) const {
  std::vector<LaneIndex> out;
  if (i.id > 0) out.push_back({i.from, i.to, i.id - 1});
  if (i.id < LaneCount(i.from, i.to) - 1) out.push_back({i.from, i.to, i.id + 1});
  return out;
}

std::pair<Vec2, double> RoadNetwork::PositionHeadingAlongRoute(const Route& route, double s, double r,
                                                               const LaneIndex& current) const {
  const auto head_with_id = [&](std::size_t k) {
    LaneIndex i = route[k];
    if (i.id == LaneIndex::kNoId) i.id = current.id < LaneCount(current.from, current.to) ? current.id : 0;
    return i;
  };
  std::size_t k = 0;
  LaneIndex index = head_with_id(k);
  while (route.size() - k > 1 && s > GetLane(index).length) {
    s -= GetLane(index).length;
    ++k;
    index = head_with_id(k);
  }
  const Lane& lane = GetLane(index);
  return {LanePosition(lane, s, r), HeadingAt(lane, s)};
}

}  // namespace sratrl::sim::net
