// highway-env's RoadNetwork (road/road.py; shared/docs/family-spec.md §1.3): a graph of named nodes whose edges hold
// lanes, kept in insertion order, which decides every tie (closest lane, next road). Node names are interned to
// integers, but names are kept: the breadth-first route search sorts neighbours by name.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sratrl/sim/net/lane.h"

namespace sratrl::sim::net {

/// (from, to, id); id kNoId is highway-env's None (a route entry planned without a lane).
struct LaneIndex {
  static constexpr int kNoId = -1;
  int from = -1, to = -1, id = kNoId;
  [[nodiscard]] bool SameRoad(const LaneIndex& o) const { return from == o.from && to == o.to; }
  friend bool operator==(const LaneIndex&, const LaneIndex&) = default;
};

using Route = std::vector<LaneIndex>;

class RoadNetwork {
 public:
  RoadNetwork() = default;
  RoadNetwork(const RoadNetwork& o);
  RoadNetwork& operator=(const RoadNetwork& o);
  RoadNetwork(RoadNetwork&&) noexcept = default;  // (moved vectors keep their elements: the lookups stay valid)
  RoadNetwork& operator=(RoadNetwork&&) noexcept = default;
  /// The node's integer, interning a new name.
  int Node(std::string_view name);
  /// The node's integer, or -1 for a name the network does not hold.
  [[nodiscard]] int FindNode(std::string_view name) const;
  [[nodiscard]] const std::string& NodeName(int node) const { return names_[static_cast<std::size_t>(node)]; }
  [[nodiscard]] std::string Describe(const LaneIndex& i) const;  // "(from, to, id)" for messages

  void AddLane(std::string_view from, std::string_view to, const Lane& lane);

  /// graph[from][to][id]; a None id on a one-lane edge is lane 0. Throws std::out_of_range for a missing lane.
  [[nodiscard]] const Lane& GetLane(const LaneIndex& i) const;
  /// Lanes on the edge from -> to (0 when there is no such edge).
  [[nodiscard]] int LaneCount(int from, int to) const;
  [[nodiscard]] bool HasOutgoing(int node) const;

  /// argmin over every lane in graph order of DistanceWithHeading (the first wins a tie). `hint` (a lane likely to
  /// be the closest, e.g. the vehicle's lane before it moved) changes nothing in the result: it is evaluated first
  /// so that lanes whose exact lower bound already exceeds it skip their trigonometry.
  [[nodiscard]] LaneIndex ClosestLaneIndex(Vec2 p, double heading, const LaneIndex& hint = {}) const;

  /// next_lane(current, route, position): pops the route's head when it is on the current edge; follows the route
  /// when its head starts where this edge ends, else takes the outgoing edge whose best lane is nearest to the
  /// projection of `position` on the current lane; a dead end keeps the current index. `route` may be null.
  [[nodiscard]] LaneIndex NextLane(const LaneIndex& current, Route* route, Vec2 position) const;

  /// The first path of the breadth-first search with neighbours sorted by name; empty when there is none (and,
  /// as highway-env's bfs_paths yields first, when `start` has no outgoing edge).
  [[nodiscard]] std::vector<int> ShortestPath(int start, int goal) const;

  /// Neighbouring lanes of the same edge (id - 1 first).
  [[nodiscard]] std::vector<LaneIndex> SideLanes(const LaneIndex& i) const;

  /// position_heading_along_route: a None id resolves to the current lane's id when the *current* edge has that
  /// many lanes (highway-env's test), else 0; then walks the route while s exceeds the lane's length.
  [[nodiscard]] std::pair<Vec2, double> PositionHeadingAlongRoute(const Route& route, double s, double r,
                                                                  const LaneIndex& current) const;

  struct Edge {
    int from, to;
    std::vector<Lane> lanes;
  };
  /// Edges in graph order: by the from node's first insertion, then by the to node's under it.
  [[nodiscard]] const std::vector<Edge>& Edges() const { return edges_; }

 private:
  [[nodiscard]] const Edge* FindEdge(int from, int to) const {
    if (from < 0 || to < 0 || from >= nodes_ || to >= nodes_) return nullptr;
    const int e = edge_of_[static_cast<std::size_t>(from * nodes_ + to)];
    return e < 0 ? nullptr : &edges_[static_cast<std::size_t>(e)];
  }
  void Reindex();
  [[nodiscard]] std::pair<int, double> NextLaneGivenNextRoad(const LaneIndex& current, int next_to, int next_id,
                                                             Vec2 position) const;

  std::vector<std::string> names_;
  std::vector<Edge> edges_;  // graph order (see Edges)
  // Lookups (rebuilt by AddLane): edge_of_[from * nodes_ + to] = index in edges_ or -1; every lane in graph order.
  int nodes_ = 0;
  std::vector<int> edge_of_;
  struct FlatLane {
    LaneIndex index;
    const Lane* lane;
  };
  std::vector<FlatLane> flat_;
};

}  // namespace sratrl::sim::net
