#include "sratrl/env/family/roads.h"

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <fmt/format.h>

namespace sratrl::env::family {
namespace {

using sim::Vec2;
using sim::net::CircularLane;
using sim::net::LaneOptions;
using sim::net::LanePosition;
using sim::net::LineType;
using sim::net::RoadNetwork;
using sim::net::SineLane;
using sim::net::StraightLane;

constexpr double kPi = std::numbers::pi;
constexpr LineType kNone = LineType::kNone, kStriped = LineType::kStriped, kContinuous = LineType::kContinuous,
                   kContinuousLine = LineType::kContinuousLine;

LaneOptions Lines(LineType left, LineType right, bool forbidden = false) {
  LaneOptions o;
  o.line_types = {left, right};
  o.forbidden = forbidden;
  return o;
}

double Deg2Rad(double deg) { return deg * (kPi / 180.0); }  // numpy's deg2rad / radians

// rotation @ v for a 2 x 2 rotation matrix through the reference BLAS: each row a 2-element dot.
Vec2 Rotate(const std::array<std::array<double, 2>, 2>& m, Vec2 v) {
  return {sim::net::Dot2({m[0][0], m[0][1]}, v), sim::net::Dot2({m[1][0], m[1][1]}, v)};
}

}  // namespace

RoadNetwork MergeRoad() {
  RoadNetwork net;
  const std::array<double, 4> ends = {150, 80, 80, 150};
  const std::array<double, 2> y = {0, 4};
  const std::array<std::array<LineType, 2>, 2> line_type = {{{kContinuousLine, kStriped}, {kNone, kContinuousLine}}};
  const std::array<std::array<LineType, 2>, 2> line_type_merge = {{{kContinuousLine, kStriped}, {kNone, kStriped}}};
  for (std::size_t i = 0; i < 2; ++i) {
    net.AddLane("a", "b", StraightLane({0, y[i]}, {ends[0] + ends[1], y[i]}, Lines(line_type[i][0], line_type[i][1])));
    net.AddLane("b", "c", StraightLane({ends[0] + ends[1], y[i]}, {ends[0] + ends[1] + ends[2], y[i]},
                                       Lines(line_type_merge[i][0], line_type_merge[i][1])));
    net.AddLane("c", "d", StraightLane({ends[0] + ends[1] + ends[2], y[i]}, {ends[0] + ends[1] + ends[2] + ends[3], y[i]},
                                       Lines(line_type[i][0], line_type[i][1])));
  }
  const double amplitude = 3.25;
  const auto ljk = StraightLane({0, 6.5 + 4 + 4}, {ends[0], 6.5 + 4 + 4}, Lines(kContinuousLine, kContinuousLine, true));
  const auto lkb = SineLane(LanePosition(ljk, ends[0], -amplitude), LanePosition(ljk, ends[0] + ends[1], -amplitude),
                            amplitude, 2 * kPi / (2 * ends[1]), kPi / 2, Lines(kContinuousLine, kContinuousLine, true));
  const Vec2 bc_start = LanePosition(lkb, ends[1], 0);
  const auto lbc = StraightLane(bc_start, {bc_start.x + ends[2], bc_start.y + 0}, Lines(kNone, kContinuousLine, true));
  net.AddLane("j", "k", ljk);
  net.AddLane("k", "b", lkb);
  net.AddLane("b", "c", lbc);
  return net;
}

Vec2 MergeObstaclePosition(const RoadNetwork& road) {
  const int b = road.FindNode("b"), c = road.FindNode("c");
  return LanePosition(road.GetLane({b, c, 2}), 80, 0);
}

RoadNetwork RoundaboutRoad() {
  RoadNetwork net;
  const double radius = 20, alpha = 24;
  const std::array<double, 2> radii = {radius, radius + 4};
  const std::array<std::array<LineType, 2>, 2> line = {{{kContinuous, kStriped}, {kNone, kContinuous}}};
  for (std::size_t lane = 0; lane < 2; ++lane) {
    const auto arc = [&](const char* from, const char* to, double a0, double a1) {
      net.AddLane(from, to, CircularLane({0, 0}, radii[lane], Deg2Rad(a0), Deg2Rad(a1), false,
                                         Lines(line[lane][0], line[lane][1])));
    };
    arc("se", "ex", 90 - alpha, alpha);
    arc("ex", "ee", alpha, -alpha);
    arc("ee", "nx", -alpha, -90 + alpha);
    arc("nx", "ne", -90 + alpha, -90 - alpha);
    arc("ne", "wx", -90 - alpha, -180 + alpha);
    arc("wx", "we", -180 + alpha, -180 - alpha);
    arc("we", "sx", 180 - alpha, 90 + alpha);
    arc("sx", "se", 90 + alpha, 90 - alpha);
  }
  const double access = 170, dev = 85, a = 5;
  const double delta_st = 0.2 * dev;
  const double delta_en = dev - delta_st;
  const double w = 2 * kPi / dev;
  const LineType s = kStriped, c = kContinuous, n = kNone;
  net.AddLane("ser", "ses", StraightLane({2, access}, {2, dev / 2}, Lines(s, c)));
  net.AddLane("ses", "se", SineLane({2 + a, dev / 2}, {2 + a, dev / 2 - delta_st}, a, w, -kPi / 2, Lines(c, c)));
  net.AddLane("sx", "sxs", SineLane({-2 - a, -dev / 2 + delta_en}, {-2 - a, dev / 2}, a, w, -kPi / 2 + w * delta_en,
                                    Lines(c, c)));
  net.AddLane("sxs", "sxr", StraightLane({-2, dev / 2}, {-2, access}, Lines(n, c)));
  net.AddLane("eer", "ees", StraightLane({access, -2}, {dev / 2, -2}, Lines(s, c)));
  net.AddLane("ees", "ee", SineLane({dev / 2, -2 - a}, {dev / 2 - delta_st, -2 - a}, a, w, -kPi / 2, Lines(c, c)));
  net.AddLane("ex", "exs", SineLane({-dev / 2 + delta_en, 2 + a}, {dev / 2, 2 + a}, a, w, -kPi / 2 + w * delta_en,
                                    Lines(c, c)));
  net.AddLane("exs", "exr", StraightLane({dev / 2, 2}, {access, 2}, Lines(n, c)));
  net.AddLane("ner", "nes", StraightLane({-2, -access}, {-2, -dev / 2}, Lines(s, c)));
  net.AddLane("nes", "ne", SineLane({-2 - a, -dev / 2}, {-2 - a, -dev / 2 + delta_st}, a, w, -kPi / 2, Lines(c, c)));
  net.AddLane("nx", "nxs", SineLane({2 + a, dev / 2 - delta_en}, {2 + a, -dev / 2}, a, w, -kPi / 2 + w * delta_en,
                                    Lines(c, c)));
  net.AddLane("nxs", "nxr", StraightLane({2, -dev / 2}, {2, -access}, Lines(n, c)));
  net.AddLane("wer", "wes", StraightLane({-access, 2}, {-dev / 2, 2}, Lines(s, c)));
  net.AddLane("wes", "we", SineLane({-dev / 2, 2 + a}, {-dev / 2 + delta_st, 2 + a}, a, w, -kPi / 2, Lines(c, c)));
  net.AddLane("wx", "wxs", SineLane({dev / 2 - delta_en, -2 - a}, {-dev / 2, -2 - a}, a, w, -kPi / 2 + w * delta_en,
                                    Lines(c, c)));
  net.AddLane("wxs", "wxr", StraightLane({-dev / 2, -2}, {-access, -2}, Lines(n, c)));
  return net;
}

RoadNetwork IntersectionRoad() {
  RoadNetwork net;
  const double lane_width = 4;
  const double right_turn_radius = lane_width + 5;
  const double left_turn_radius = right_turn_radius + lane_width;
  const double outer_distance = right_turn_radius + lane_width / 2;
  const double access_length = 50 + 50;
  const LineType n = kNone, c = kContinuous, s = kStriped;
  for (int corner = 0; corner < 4; ++corner) {
    const double angle = Deg2Rad(90.0 * corner);
    const bool is_horizontal = corner % 2 != 0;
    const int priority = is_horizontal ? 3 : 1;
    const std::array<std::array<double, 2>, 2> rotation = {
        {{std::cos(angle), -std::sin(angle)}, {std::sin(angle), std::cos(angle)}}};
    const auto options = [&](LineType left, LineType right, int prio) {
      LaneOptions o = Lines(left, right);
      o.priority = prio;
      o.speed_limit = 10.0;
      return o;
    };
    const std::string o_c = fmt::format("o{}", corner), ir_c = fmt::format("ir{}", corner);
    const auto il = [](int k) { return fmt::format("il{}", ((k % 4) + 4) % 4); };
    Vec2 start = Rotate(rotation, {lane_width / 2, access_length + outer_distance});
    Vec2 end = Rotate(rotation, {lane_width / 2, outer_distance});
    net.AddLane(o_c, ir_c, StraightLane(start, end, options(s, c, priority)));
    const Vec2 r_center = Rotate(rotation, {outer_distance, outer_distance});
    net.AddLane(ir_c, il(corner - 1),
                CircularLane(r_center, right_turn_radius, angle + Deg2Rad(180), angle + Deg2Rad(270), true,
                             options(n, c, priority)));
    const Vec2 l_center = Rotate(rotation, {-left_turn_radius + lane_width / 2, left_turn_radius - lane_width / 2});
    net.AddLane(ir_c, il(corner + 1),
                CircularLane(l_center, left_turn_radius, angle + Deg2Rad(0), angle + Deg2Rad(-90), false,
                             options(n, n, priority - 1)));
    start = Rotate(rotation, {lane_width / 2, outer_distance});
    end = Rotate(rotation, {lane_width / 2, -outer_distance});
    net.AddLane(ir_c, il(corner + 2), StraightLane(start, end, options(s, n, priority)));
    start = Rotate(rotation, {access_length + outer_distance, lane_width / 2});  // np.flip
    end = Rotate(rotation, {outer_distance, lane_width / 2});
    net.AddLane(il(corner - 1), fmt::format("o{}", ((corner - 1) % 4 + 4) % 4),
                StraightLane(end, start, options(n, c, priority)));
  }
  return net;
}

}  // namespace sratrl::env::family
