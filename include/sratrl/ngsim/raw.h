// Raw NGSIM US-101 trajectories (docs/ngsim.md §1-4) in any of the three published variants: the original
// whitespace-separated .txt without a header (18 columns in order), the portal CSV (25 columns, six of them in the
// middle) and the Socrata export (lower-case names) — columns found by name, case-insensitively, with the known
// misspellings. Rows are deduplicated on (period, vehicle, time), sorted, split into 15-minute periods by the
// recording origin t0 = Global_Time - 100 Frame_ID, converted from feet to metres (0.3048) into the replay frame
//   x = Local_Y (longitudinal, downstream), y = Local_X - 6 ft (lateral, to the right; lane 1's centre at 0),
// and moved from the front centre to the vehicle centre (L/2 back along the heading). Optional smoothing: Savitzky-
// Golay (window 21, order 3) on x and y per track, speed and acceleration recomputed by central differences.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sratrl::ngsim {

inline constexpr double kFeet = 0.3048;          // m per ft, exact
inline constexpr double kLaneWidthFeet = 12.0;   // US-101 lanes (docs/ngsim.md §2)

/// What Lane_ID means on US-101: 1-5 mainline (1 = left-most), 6 auxiliary, 7 on-ramp, 8 off-ramp.
enum class LaneKind { kUnknown, kMainline, kAuxiliary, kOnRamp, kOffRamp };

struct LaneMapping {
  LaneKind kind = LaneKind::kUnknown;
  int index = -1;  // lane index from the left on the straight road: Lane_ID - 1 for 1-6; -1 for ramps / unknown
};
[[nodiscard]] LaneMapping MapLaneId(int lane_id);

struct RawState {
  std::int64_t time_ms = 0;  // Global_Time
  double x = 0, y = 0;       // vehicle centre, m (replay frame)
  double heading = 0;        // rad, from the positions, clipped to +-pi/4
  double speed = 0;          // m/s: v_Vel, or from the positions (smoothed: always from the positions)
  double acceleration = 0;   // m/s^2: v_Acc, NaN where absent (smoothed: from the speeds, clipped to [-8, 5])
  int lane_id = 0;           // 0 where absent
  int preceding = 0, following = 0;
};

struct RawTrack {
  std::int64_t period_t0_ms = 0;  // recording origin of its period (0 where Frame_ID is absent: one period)
  int vehicle_id = 0;
  int v_class = 0;                                 // 0 where absent
  double length = 0, width = 0;                    // m, NaN where absent (then no front-to-centre shift)
  std::vector<RawState> states;                    // ascending time
};

struct RawOptions {
  bool smooth = false;
  int window = 21, order = 3;  // Savitzky-Golay
};

struct RawData {
  std::vector<RawTrack> tracks;  // ordered by (period, first time, vehicle id)
  std::int64_t rows = 0, duplicates = 0, other_locations = 0;  // read, dropped as duplicates, dropped (not us-101)
  bool centre_shifted = false;                                  // false when the file has no v_Length
};

/// Reads a raw NGSIM file; InputError naming the file, the line and the problem for anything malformed.
[[nodiscard]] RawData LoadNgsimRaw(const std::string& path, const RawOptions& options = {});
[[nodiscard]] RawData ParseNgsimRaw(const std::string& text, const std::string& name, const RawOptions& options = {});

/// Savitzky-Golay smoothing of equally spaced samples: at each point the least-squares polynomial of `order` over
/// the `window` points centred on it (shifted inward at the ends, as scipy's mode "interp"), evaluated there.
[[nodiscard]] std::vector<double> SavitzkyGolay(const std::vector<double>& v, int window, int order);

}  // namespace sratrl::ngsim
