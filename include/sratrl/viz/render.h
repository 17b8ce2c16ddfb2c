// Draws one traffic scene to an RGB image with cairo: road and lanes (goal lane tinted), cars as rotated
// rectangles (ego green, others blue, crashed red), the ego's THW zone (T_safe * v ahead of it, in its lane and its
// target lane) and a one-line HUD. The view follows the ego like highway-env's (ego at 30 % of the width).
// A Scene is plain numbers, so a live env (SceneOf) and a recorded episode draw the same way.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace sratrl::env {
class HighwayEnv;
struct RecordedEpisode;
}

namespace sratrl::viz {

struct SceneVehicle {
  double x = 0, y = 0, heading = 0;  // centre [m], heading [rad]
  double length = 5, width = 2;      // [m]
  bool crashed = false;
};

struct Scene {
  int lanes = 4;
  double lane_width = 4;
  int goal_lane = -1;                 // tinted; -1: none
  std::vector<SceneVehicle> vehicles;  // [0] is the ego
  double ego_speed = 0;               // [m/s]
  int ego_lane = 0, ego_target_lane = 0;
  double t_safe = 0;  // THW zone length T_safe * v; 0: no zone
  // HUD.
  int step = 0;
  double time = 0;
  int action = -1;  // last action, -1: none (after reset)
  double cost = 0;
  double reward = 0;
  std::string driver;  // "student" / "teacher" (SRATRL takeovers); empty: not shown
  std::string caption;  // shown first in the HUD (e.g. the method and phase of a snapshot)
  double reference_x = std::numeric_limits<double>::quiet_NaN();  // a vertical yellow line at this world x (NaN: none)
};

struct RenderOptions {
  int width = 600, height = 150;  // highway-env's default screen
  double scale = 5.5;             // pixels per metre
  double ego_at = 0.3;            // horizontal position of the ego as a fraction of the width
  bool hud = true;
};

/// Row-major H x W x 3 bytes.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Throws InputError for a size outside 16..8192 pixels or a scale outside (0, 100].
[[nodiscard]] Image Render(const Scene& scene, const RenderOptions& options = {});

/// The scene of an env's current state (the HUD fields other than step and time left at their defaults).
[[nodiscard]] Scene SceneOf(const env::HighwayEnv& env);

/// The scene of a recorded episode between step k and k + 1: positions and headings linearly interpolated at
/// fraction `frac` in [0, 1) (a display aid for smooth video; frac = 0 is the recorded state); the HUD shows step
/// k's action, reward, cost and driver. Cars are matched by index (the simulator never removes one).
[[nodiscard]] Scene SceneOf(const env::RecordedEpisode& episode, std::size_t k, double frac = 0);

/// The paper's lane-change snapshots (its Fig. "Comparative Visualization"): per episode (one row each, its label in
/// the HUD) the initial state, the lane change under way (the first step after a lane change toward the goal was
/// commanded; else any lane change; else the middle step) and the final state (the last step), with the paper's
/// yellow vertical reference line at a fixed distance from each episode's start — the median over the episodes of
/// the distance covered — so that the final panels compare longitudinal progress. Throws InputError for an empty
/// list.
[[nodiscard]] Image SnapshotStrip(const std::vector<std::pair<std::string, env::RecordedEpisode>>& episodes,
                                  const RenderOptions& panel = {400, 110, 4.0, 0.3, true});

/// Writes a PNG (atomically); throws InputError when the file cannot be written.
void WritePng(const Image& image, const std::string& path);

}  // namespace sratrl::viz
