// Recorded US-101 traffic as the lanechange task's traffic (docs/ngsim-replay.md): a HighwayEnv built on a
// ngsim::ReplayScene replays every recorded car (placed at its interpolated recorded state each frame, colliding
// with the ego only), starts the ego at the planning problem's state, and keeps the task's observation, actions,
// reward and THW cost, so every trained policy runs on it unchanged. Reactive fallback (the highway-env NGSIM
// forks'): a replayed car whose leader is the ego, a switched car or a crashed car switches for good to the
// simulator's IDM/MOBIL when the gap becomes risky (UnsafeGap).
#pragma once

#include "sratrl/env/config.h"
#include "sratrl/sim/params.h"

namespace sratrl::ngsim {
struct ReplayScene;
}

namespace sratrl::env {

struct ReplayOptions {
  /// false: the episode lasts the recording (whole policy steps, at least one); a car leaves when its track ends.
  /// true: it runs the base config's duration; a car whose track ends drives on with IDM/MOBIL from its last state.
  bool continue_after_end = false;
  bool reactive = true;           // the IDM/MOBIL switch of replayed followers (false: pure replay)
  double idm_time_headway = 1.5;  // T of the switched cars' IDM [s]: highway-env's (recorded drivers: ~0.8 s)
};

/// kReplayed: a replayed car, which cannot react, ran into the ego: from behind (overlapping laterally), or from the
/// side moving toward it faster than the ego moved toward the car (a cut-in). Every other crash is the ego's.
enum class CrashCause { kNone, kEgo, kReplayed };

struct ReplayStats {
  int switches = 0;  // replayed cars switched to IDM/MOBIL by the reactive rule
  int expired = 0;   // continue mode: cars that drove on with IDM/MOBIL after their track ended
  CrashCause crash = CrashCause::kNone;
};

/// The risk triggers of a replayed follower behind `leader` (treeizard/HighwayEnv-NGSIM's, with the simulator's
/// IDM): bumper gap g <= 0; or, closing at dv > 0, a braking need dv^2 / (2 g) above 0.75 m/s^2; g below
/// max(6 m, 0.45 d*) while closing faster than 1 m/s; or a deficit d* - g above max(2 m, 0.1 d*) with g / dv < 3 s.
/// d* = s0 + v T + v dv / (2 sqrt(a b)) is IDM's desired bumper gap (s0 = d0 - 5 m, d0 being centre to centre).
[[nodiscard]] bool UnsafeGap(const sim::IdmParams& idm, double bumper_gap, double speed, double leader_speed);

/// The base config (the lanechange task) on the scene's road: its lane count and width, the goal the right-most
/// lane, the episode the recording's length unless options.continue_after_end.
[[nodiscard]] EnvConfig ReplayConfig(const EnvConfig& base, const ngsim::ReplayScene& scene,
                                     const ReplayOptions& options);

}  // namespace sratrl::env
