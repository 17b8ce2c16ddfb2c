// The road networks of highway-env's merge-v0, roundabout-v0 and intersection-v0 (their envs' _make_road), built
// with numpy's arithmetic in numpy's order so that every lane's geometry is bit-identical to highway-env's (checked
// against the `road.lanes` of every reference file in ../shared/reference/family).
#pragma once

#include "sratrl/sim/net/road_network.h"

namespace sratrl::env::family {

/// merge-v0: a-b-c-d (2 lanes), the forbidden ramp j-k-b (straight, then sine) and b-c lane 2.
[[nodiscard]] sim::net::RoadNetwork MergeRoad();
/// Where merge-v0's obstacle stands: the end of the merge lane (b, c, 2).
[[nodiscard]] sim::Vec2 MergeObstaclePosition(const sim::net::RoadNetwork& road);
/// roundabout-v0: the two-lane ring of 8 arcs, 4 entries and 4 exits.
[[nodiscard]] sim::net::RoadNetwork RoundaboutRoad();
/// intersection-v0: 4 arms with right turns, left turns and straight crossings, priorities 3 / 1.
[[nodiscard]] sim::net::RoadNetwork IntersectionRoad();

}  // namespace sratrl::env::family
