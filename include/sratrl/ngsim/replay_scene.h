// A recorded CommonRoad window on the simulator's straight road (docs/ngsim-replay.md): the lane chains side by side
// with the left-most one (adjacent anywhere along them) make the road (lane count and mean width from the data), positions are projected on the
// left-most lane's centreline (x along it, y to the right of it, so lane k's centre is at y ~ k w as on the
// simulator's road), headings relative to it and mirrored (CommonRoad turns counter-clockwise, the simulator's y
// points right). The ego starts at the planning problem's initial state, placed at x = ego_x like the lanechange
// scenario's ego. A track's states off the road (a ramp, beyond the right-most lane) are dropped; a track with none
// left is not replayed (counted).
#pragma once

#include <string>
#include <vector>

#include "sratrl/ngsim/commonroad.h"
#include "sratrl/ngsim/raw.h"

namespace sratrl::ngsim {

/// One recorded state in the road frame; t in s since the ego's start.
struct RoadState {
  double t = 0, x = 0, y = 0, heading = 0, speed = 0;
};

struct ReplayTrack {
  int id = 0;
  double length = 0, width = 0;
  std::vector<RoadState> states;  // ascending t; at most 0.5 s apart within a run of states on the road
  double max_speed = 0;           // the IDM desired speed after a switch (as the car-following check)
};

struct ReplayScene {
  std::string name;  // benchmark id
  std::string path;
  std::vector<std::string> tags;
  int lanes = 0;
  double lane_width = 0;                 // mean lateral spacing of the lane centres [m]
  std::vector<double> lane_widths;       // each lane's mean bound-to-bound width [m]
  std::vector<double> centre_errors;     // per lane: largest |recorded centre - k w| along its chain [m]
  double duration = 0;                   // last recorded state after the ego's start [s]
  double ego_x = 0, ego_y = 0, ego_heading = 0, ego_speed = 0;
  int ego_lane = 0;                      // closest lane at the start
  std::vector<ReplayTrack> tracks;
  int dropped_tracks = 0;                // never on the road (ramp only)
  int dropped_states = 0;                // states off the road of the replayed tracks
  [[nodiscard]] bool starts_on_goal() const { return ego_lane == lanes - 1; }
};

struct ReplaySceneOptions {
  double ego_x = 200.0;  // [m] where the ego starts on the road (the lanechange scenario's ego_x)
};

/// Builds the replay of a loaded window; InputError naming the file for a map it cannot straighten (no lanelets,
/// bounds of unequal point counts, a lane chain that loops, lanes not side by side).
[[nodiscard]] ReplayScene BuildReplayScene(const Recording& recording, const ReplaySceneOptions& options = {});

/// A window of raw NGSIM tracks (ngsim/raw.h, already in the road frame: x along, y from lane 1's centre) with one
/// recorded vehicle as the ego (SMARTS-style: it is removed from the traffic and starts at its recorded state).
struct RawReplayOptions {
  double ego_x = 200.0;       // [m] as ReplaySceneOptions
  double duration = 10.0;     // [s] of the window
  std::int64_t start_ms = -1;  // window start (Global_Time); -1: 1 s after the ego's first record (its entry rows)
  int lanes = 5;              // US-101's mainline lanes 1-5 (the auxiliary lane 6 and the ramps are off the road)
};

/// The vehicles that can be the ego: on the road at their window's start and recorded throughout it, in the first
/// period of the file, by vehicle id.
[[nodiscard]] std::vector<int> RawEgoCandidates(const RawData& data, const RawReplayOptions& options = {});
/// The window with `ego_vehicle` as the ego; InputError if it is not a candidate. `name` names the scene.
[[nodiscard]] ReplayScene BuildRawReplayScene(const RawData& data, int ego_vehicle, const std::string& name,
                                              const RawReplayOptions& options = {});

/// The recorded states a simulator can take: finite, speeds within 100 m/s, positions within 10 km of the ego's
/// start and the ego within 100 m of the road sideways; InputError naming the scene, the vehicle and the time
/// otherwise (a recording error; the simulator's lane search assumes poses near the road).
void RequirePlausible(const ReplayScene& scene);

/// Recorded states linearly interpolated at time t (heading on the circle); false when t is outside the track or
/// inside a gap of more than 0.5 s.
[[nodiscard]] bool StateAt(const ReplayTrack& track, double t, RoadState* out);

/// The windows named by `paths`: files, or folders whose *.xml files are taken in name order.
[[nodiscard]] std::vector<std::string> ListWindows(const std::vector<std::string>& paths);

}  // namespace sratrl::ngsim
