#include "sratrl/viz/render.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/highway_env.h"

namespace sratrl::viz {
namespace {

struct Rgb {
  double r, g, b;
};
// highway-env's VehicleGraphics palette, on its grey road.
constexpr Rgb kRoad{100 / 255.0, 100 / 255.0, 100 / 255.0};
constexpr Rgb kGrass{60 / 255.0, 120 / 255.0, 60 / 255.0};
constexpr Rgb kLine{1, 1, 1};
constexpr Rgb kEgo{50 / 255.0, 200 / 255.0, 0};
constexpr Rgb kOther{100 / 255.0, 200 / 255.0, 1};
constexpr Rgb kCrashed{1, 100 / 255.0, 100 / 255.0};
constexpr Rgb kGoal{120 / 255.0, 140 / 255.0, 100 / 255.0};
constexpr Rgb kZone{1, 170 / 255.0, 0};
constexpr Rgb kReference{1, 0.85, 0.1};
constexpr int kHudHeight = 18;
constexpr int kKeyHeight = 24;

const char* const kActionNames[] = {"LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"};

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void SetColour(cairo_t* cr, const Rgb& c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// A row naming every colour of the snapshots (appended below the strip).
Image ColourKey(int width) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, kKeyHeight), cairo_surface_destroy);
  ContextPtr ctx(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = ctx.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 11);
  struct Entry {
    Rgb colour;
    double alpha;
    const char* text;
  };
  const Entry entries[] = {{kEgo, 1, "ego"},
                           {kOther, 1, "other cars"},
                           {kCrashed, 1, "crashed car (x: a crash)"},
                           {kGoal, 1, "goal lane"},
                           {kZone, 0.5, "THW zone (T_safe x v ahead)"},
                           {kReference, 1, "reference: median final position of the rows"}};
  double x = 8;
  for (const Entry& e : entries) {
    cairo_rectangle(cr, x, 6, 18, 12);
    cairo_set_source_rgba(cr, e.colour.r, e.colour.g, e.colour.b, e.alpha);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    cairo_move_to(cr, x + 24, 16);
    cairo_show_text(cr, e.text);
    cairo_text_extents_t te;
    cairo_text_extents(cr, e.text, &te);
    x += 24 + te.x_advance + 18;
  }
  cairo_surface_flush(surface.get());
  Image img{width, kKeyHeight, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * kKeyHeight * 3)};
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < kKeyHeight; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int px = 0; px < width; ++px) {
      std::uint8_t* out = img.rgb.data() + (static_cast<std::size_t>(y) * width + px) * 3;
      out[0] = static_cast<std::uint8_t>(row[px] >> 16);
      out[1] = static_cast<std::uint8_t>(row[px] >> 8);
      out[2] = static_cast<std::uint8_t>(row[px]);
    }
  }
  return img;
}

}  // namespace

namespace {

/// World -> screen: the ego at (ego_at * width, road centre); y grows downward on screen as in highway-env.
struct View {
  double cx, cy, ex, road_mid, scale, top, bottom;
  View(const Scene& s, const RenderOptions& o)
      : cx(o.ego_at * o.width),
        cy(Hud(o) + (o.height - Hud(o)) / 2),
        ex(s.vehicles.empty() ? 0 : s.vehicles[0].x),
        road_mid((s.lanes - 1) * s.lane_width / 2),
        scale(o.scale),
        top(sy(-s.lane_width / 2)),
        bottom(sy((s.lanes - 0.5) * s.lane_width)) {}
  static double Hud(const RenderOptions& o) { return o.hud ? kHudHeight : 0; }
  [[nodiscard]] double sx(double x) const { return cx + (x - ex) * scale; }
  [[nodiscard]] double sy(double y) const { return cy + (y - road_mid) * scale; }
};

/// The road, the goal lane and the lane lines: solid edges, dashed (3 m stripes every 9 m, highway-env's) between
/// lanes, anchored to the road; the reference line when in view.
void DrawRoad(cairo_t* cr, const Scene& s, const RenderOptions& o, const View& v) {
  SetColour(cr, kRoad);
  cairo_rectangle(cr, 0, v.top, o.width, v.bottom - v.top);
  cairo_fill(cr);
  if (s.goal_lane >= 0 && s.goal_lane < s.lanes) {
    SetColour(cr, kGoal);
    const double y0 = v.sy((s.goal_lane - 0.5) * s.lane_width);
    cairo_rectangle(cr, 0, y0, o.width, s.lane_width * v.scale);
    cairo_fill(cr);
  }
  SetColour(cr, kLine);
  cairo_set_line_width(cr, std::max(1.0, 0.15 * v.scale));
  for (int k = 0; k <= s.lanes; ++k) {
    const double y = v.sy((k - 0.5) * s.lane_width);
    if (k == 0 || k == s.lanes) {
      cairo_set_dash(cr, nullptr, 0, 0);
    } else {
      const double dash[] = {3 * v.scale, 6 * v.scale};
      cairo_set_dash(cr, dash, 2, std::fmod(v.ex * v.scale - v.cx, 9 * v.scale));
    }
    cairo_move_to(cr, 0, y);
    cairo_line_to(cr, o.width, y);
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  if (std::isfinite(s.reference_x)) {
    SetColour(cr, kReference);
    const double rx = v.sx(s.reference_x);
    if (rx >= 0 && rx <= o.width) {
      cairo_set_line_width(cr, 2);
      cairo_move_to(cr, rx, v.top);
      cairo_line_to(cr, rx, v.bottom);
      cairo_stroke(cr);
    }
  }
}


/// The THW zone: the gap the ego must keep, T_safe * v from its front bumper, in its lane and target lane.
void DrawThwZone(cairo_t* cr, const Scene& s, const View& v) {
  if (s.t_safe > 0 && !s.vehicles.empty()) {
    const SceneVehicle& e = s.vehicles[0];
    const double len = s.t_safe * std::max(s.ego_speed, 0.0);
    SetColour(cr, kZone, 0.35);
    const int zone_lanes[] = {s.ego_lane, s.ego_target_lane};
    for (int k = 0; k < (s.ego_target_lane == s.ego_lane ? 1 : 2); ++k) {
      cairo_rectangle(cr, v.sx(e.x + e.length / 2),
                      v.sy((zone_lanes[k] - 0.5) * s.lane_width) + 0.15 * s.lane_width * v.scale, len * v.scale,
                      0.7 * s.lane_width * v.scale);
      cairo_fill(cr);
    }
  }
}


/// The cars, the ego last so that it is on top; a cross over a crashed one.
void DrawCars(cairo_t* cr, const Scene& s, const RenderOptions& o, const View& v) {
  for (std::size_t j = 1; j <= s.vehicles.size(); ++j) {
    const std::size_t i = j % s.vehicles.size();  // 1, 2, ..., n-1, then 0
    const SceneVehicle& car = s.vehicles[i];
    if (v.sx(car.x) < -5 * car.length * v.scale || v.sx(car.x) > o.width + 5 * car.length * v.scale) continue;
    cairo_save(cr);
    cairo_translate(cr, v.sx(car.x), v.sy(car.y));
    cairo_rotate(cr, car.heading);
    cairo_rectangle(cr, -car.length / 2 * v.scale, -car.width / 2 * v.scale, car.length * v.scale, car.width * v.scale);
    // The ego keeps its colour when it crashes (the cross below marks the crash), so a still tells which car it is.
    SetColour(cr, i == 0 ? kEgo : (car.crashed ? kCrashed : kOther));
    cairo_fill_preserve(cr);
    SetColour(cr, {0, 0, 0});
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    cairo_restore(cr);
    if (car.crashed) {  // a cross over the car
      SetColour(cr, {0.8, 0, 0});
      cairo_set_line_width(cr, 2);
      const double r = car.width * v.scale;
      cairo_move_to(cr, v.sx(car.x) - r, v.sy(car.y) - r);
      cairo_line_to(cr, v.sx(car.x) + r, v.sy(car.y) + r);
      cairo_move_to(cr, v.sx(car.x) - r, v.sy(car.y) + r);
      cairo_line_to(cr, v.sx(car.x) + r, v.sy(car.y) - r);
      cairo_stroke(cr);
    }
  }
}

/// A reference out of view: an arrow at the edge with its distance (over the cars, so it stays readable).
void DrawReferenceArrow(cairo_t* cr, const Scene& s, const RenderOptions& o, const View& v) {
  if (std::isfinite(s.reference_x) && (v.sx(s.reference_x) < 0 || v.sx(s.reference_x) > o.width)) {
    SetColour(cr, kReference);
    const double rx = v.sx(s.reference_x);
    const bool ahead = rx > o.width;
    const double edge = ahead ? o.width - 2 : 2, dir = ahead ? -1 : 1, ay = v.top + 7;  // inside the first lane
    cairo_move_to(cr, edge, ay);
    cairo_line_to(cr, edge + dir * 10, ay - 5);
    cairo_line_to(cr, edge + dir * 10, ay + 5);
    cairo_close_path(cr);
    cairo_fill(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 10);
    const std::string label = fmt::format("reference {:+.0f} m", s.reference_x - v.ex);
    cairo_text_extents_t te;
    cairo_text_extents(cr, label.c_str(), &te);
    cairo_move_to(cr, ahead ? edge - 14 - te.width : edge + 14, ay + 4);
    cairo_show_text(cr, label.c_str());
  }
}

void DrawHud(cairo_t* cr, const Scene& s, const RenderOptions& o) {
  SetColour(cr, {0.1, 0.1, 0.1});
  cairo_rectangle(cr, 0, 0, o.width, kHudHeight);
  cairo_fill(cr);
  std::string text = fmt::format("step {}  t {:.1f} s  v {:.1f} m/s  {}  cost {:.2f}  reward {:.2f}", s.step,
                                 s.time, s.ego_speed, s.action >= 0 && s.action < 5 ? kActionNames[s.action] : "-",
                                 s.cost, s.reward);
  if (!s.driver.empty()) text += "  " + s.driver;
  if (!s.caption.empty()) {  // snapshots: the caption and what matters in a still
    text = fmt::format("{}  (step {}, {:.1f} m/s)", s.caption, s.step, s.ego_speed);
  }
  SetColour(cr, s.driver == "teacher" ? Rgb{1, 0.7, 0.3} : Rgb{0.95, 0.95, 0.95});
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, 4, 13);
  cairo_show_text(cr, text.c_str());
}

Image SurfacePixels(cairo_surface_t* surface, const RenderOptions& o) {
  cairo_surface_flush(surface);
  Image img{o.width, o.height, std::vector<std::uint8_t>(static_cast<std::size_t>(o.width) * o.height * 3)};
  const unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  for (int y = 0; y < o.height; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    std::uint8_t* out = img.rgb.data() + static_cast<std::size_t>(y) * o.width * 3;
    for (int x = 0; x < o.width; ++x) {
      out[3 * x] = static_cast<std::uint8_t>(row[x] >> 16);
      out[3 * x + 1] = static_cast<std::uint8_t>(row[x] >> 8);
      out[3 * x + 2] = static_cast<std::uint8_t>(row[x]);
    }
  }
  return img;
}

}  // namespace

Image Render(const Scene& s, const RenderOptions& o) {
  if (o.width < 16 || o.width > 8192 || o.height < 16 || o.height > 8192) {
    throw InputError(fmt::format("render size {}x{} outside 16..8192 pixels", o.width, o.height));
  }
  if (!(o.scale > 0 && o.scale <= 100)) throw InputError(fmt::format("render scale {} outside (0, 100]", o.scale));
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, o.width, o.height), cairo_surface_destroy);
  ContextPtr ctx(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = ctx.get();
  SetColour(cr, kGrass);
  cairo_paint(cr);
  const View v(s, o);
  DrawRoad(cr, s, o, v);
  DrawThwZone(cr, s, v);
  DrawCars(cr, s, o, v);
  DrawReferenceArrow(cr, s, o, v);
  if (o.hud) DrawHud(cr, s, o);
  return SurfacePixels(surface.get(), o);
}

Scene SceneOf(const env::HighwayEnv& env) {
  const auto& c = env.config();
  const auto& t = env.world().traffic();
  const auto& body = env.world().params().body;
  Scene s;
  s.lanes = c.lanes;
  s.lane_width = c.lane_width;
  s.goal_lane = c.has_goal_lane() ? c.goal_lane_index() : -1;
  for (int i = 0; i < t.size(); ++i) {
    s.vehicles.push_back({t.x[i], t.y[i], t.heading[i], body.length, body.width, t.crashed[i] != 0});
  }
  s.ego_speed = t.speed[0];
  s.ego_lane = t.lane[0];
  s.ego_target_lane = t.target_lane[0];
  s.t_safe = c.t_safe;
  s.step = env.policy_steps();
  s.time = env.time();
  s.cost = env.CurrentCost();
  return s;
}

Scene SceneOf(const env::RecordedEpisode& episode, std::size_t k, double frac) {
  SRATRL_CHECK(k < episode.steps.size(), "SceneOf: step outside the episode");
  const auto& c = episode.config;
  const auto body = env::MakeSimParams(c).body;
  const env::RecordedStep& a = episode.steps[k];
  const env::RecordedStep* b = k + 1 < episode.steps.size() && frac > 0 ? &episode.steps[k + 1] : nullptr;
  Scene s;
  s.lanes = c.lanes;
  s.lane_width = c.lane_width;
  s.goal_lane = c.has_goal_lane() ? c.goal_lane_index() : -1;
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    const auto& v = a.vehicles[i];
    SceneVehicle sv{v.x, v.y, v.heading, body.length, body.width, v.crashed};
    if (b != nullptr && i < b->vehicles.size()) {
      const auto& w = b->vehicles[i];
      sv.x += frac * (w.x - v.x);
      sv.y += frac * (w.y - v.y);
      sv.heading += frac * (w.heading - v.heading);
    }
    s.vehicles.push_back(sv);
  }
  s.ego_speed = a.vehicles[0].speed + (b != nullptr ? frac * (b->vehicles[0].speed - a.vehicles[0].speed) : 0);
  s.ego_lane = a.vehicles[0].lane;
  s.ego_target_lane = a.vehicles[0].target_lane;
  s.t_safe = c.t_safe;
  s.step = a.t;
  s.time = a.time + (b != nullptr ? frac * (b->time - a.time) : 0);
  s.action = a.action;
  s.reward = a.reward;
  s.cost = a.cost;
  s.driver = a.driver;
  return s;
}

Image SnapshotStrip(const std::vector<std::pair<std::string, env::RecordedEpisode>>& episodes,
                    const RenderOptions& panel) {
  if (episodes.empty()) throw InputError("snapshots: no episodes");
  const int cols = 3, rows = static_cast<int>(episodes.size());
  std::vector<double> progress;
  for (const auto& [label, ep] : episodes) progress.push_back(ep.steps.back().vehicles[0].x - ep.steps.front().vehicles[0].x);
  std::nth_element(progress.begin(), progress.begin() + static_cast<std::ptrdiff_t>(progress.size() / 2), progress.end());
  const double reference = progress[progress.size() / 2];
  Image out{panel.width * cols, panel.height * rows + kKeyHeight, {}};
  out.rgb.assign(static_cast<std::size_t>(out.width) * out.height * 3, 255);
  const Image key = ColourKey(out.width);
  std::copy(key.rgb.begin(), key.rgb.end(), out.rgb.end() - static_cast<std::ptrdiff_t>(key.rgb.size()));
  for (int r = 0; r < rows; ++r) {
    const auto& [label, ep] = episodes[static_cast<std::size_t>(r)];
    const int goal = ep.config.goal_lane_index();
    const std::size_t n = ep.steps.size();
    // During: the first step after a lane change was commanded (the target lane left the lane the ego was in),
    // toward the goal if there is one; final: the last step.
    std::size_t during = n / 2;
    const std::size_t end = n - 1;
    bool found = false;
    for (int pass = 0; pass < 2 && !found; ++pass) {
      for (std::size_t k = 1; k < n; ++k) {
        const auto& e = ep.steps[k].vehicles[0];
        const int before = ep.steps[k - 1].vehicles[0].lane;
        if (e.target_lane != before && (pass == 1 || std::abs(goal - e.target_lane) < std::abs(goal - before))) {
          during = k;
          found = true;
          break;
        }
      }
    }
    const std::size_t picks[cols] = {0, during, end};
    const char* const phases[cols] = {"initial", "lane change", "final"};
    for (int c = 0; c < cols; ++c) {
      Scene scene = SceneOf(ep, picks[c]);
      scene.caption = fmt::format("{}: {}", label, phases[c]);
      scene.reference_x = ep.steps.front().vehicles[0].x + reference;
      const Image img = Render(scene, panel);
      for (int y = 0; y < panel.height; ++y) {
        std::copy_n(img.rgb.begin() + static_cast<std::ptrdiff_t>(y) * panel.width * 3, panel.width * 3,
                    out.rgb.begin() + (static_cast<std::ptrdiff_t>(r * panel.height + y) * out.width + c * panel.width) * 3);
      }
    }
  }
  return out;
}

void WritePng(const Image& image, const std::string& path) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height),
                     cairo_surface_destroy);
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    const std::uint8_t* in = image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3;
    for (int x = 0; x < image.width; ++x) {
      row[x] = (std::uint32_t{in[3 * x]} << 16) | (std::uint32_t{in[3 * x + 1]} << 8) | in[3 * x + 2];
    }
  }
  cairo_surface_mark_dirty(surface.get());
  std::string bytes;
  const auto append = [](void* closure, const unsigned char* d, unsigned int n) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(d), n);
    return CAIRO_STATUS_SUCCESS;
  };
  if (cairo_surface_write_to_png_stream(surface.get(), append, &bytes) != CAIRO_STATUS_SUCCESS) {
    throw InputError(fmt::format("cannot encode PNG for {}", path));
  }
  WriteFileAtomic(path, bytes);
}

}  // namespace sratrl::viz
