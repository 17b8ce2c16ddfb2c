#include "sratrl/ngsim/raw.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <tuple>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"

namespace sratrl::ngsim {
namespace {

// The columns this reader uses, and the 18 of the original .txt in their order (docs/ngsim.md §1).
enum Col { kVehicle, kFrame, kTotalFrames, kTime, kLocalX, kLocalY, kGlobalX, kGlobalY, kLength, kWidth, kClass,
           kVel, kAcc, kLane, kPreceding, kFollowing, kSpaceHeadway, kTimeHeadway, kLocation, kNumCols };
constexpr std::array<const char*, kNumCols> kNames = {
    "vehicle_id", "frame_id", "total_frames", "global_time", "local_x",  "local_y",       "global_x",
    "global_y",   "v_length", "v_width",      "v_class",     "v_vel",    "v_acc",         "lane_id",
    "preceding",  "following", "space_headway", "time_headway", "location"};
constexpr int kTxtColumns = 18;  // the original file: kVehicle .. kTimeHeadway, no header

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::optional<Col> ColumnOf(const std::string& header_name) {
  std::string n = Lower(header_name);
  n.erase(0, n.find_first_not_of(" \t\"\r"));
  n.erase(n.find_last_not_of(" \t\"\r") + 1);
  if (n == "preceeding") n = "preceding";  // the data dictionary's misspelling
  if (n == "v_len") n = "v_length";
  for (int c = 0; c < kNumCols; ++c) {
    if (n == kNames[static_cast<std::size_t>(c)]) return static_cast<Col>(c);
  }
  return std::nullopt;
}

std::vector<std::string> Split(const std::string& line, bool comma) {
  std::vector<std::string> out;
  if (comma) {
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.emplace_back();
  } else {
    std::istringstream in(line);
    for (std::string cell; in >> cell;) out.push_back(cell);
  }
  for (std::string& c : out) {
    c.erase(0, c.find_first_not_of(" \t\"\r"));
    c.erase(c.find_last_not_of(" \t\"\r") + 1);
  }
  return out;
}

std::optional<double> ParseNumber(const std::string& s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Row {
  std::int64_t t0 = 0, time = 0;
  int vehicle = 0, v_class = 0, lane = 0, preceding = 0, following = 0;
  double local_x = 0, local_y = 0, length = NAN, width = NAN, vel = NAN, acc = NAN;
  std::int64_t line = 0;
};

// Central differences over (possibly uneven) times; one-sided at the ends; 0 for a single sample.
std::vector<double> Derivative(const std::vector<double>& v, const std::vector<double>& t) {
  const std::size_t n = v.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? n - 1 : k + 1;
    d[k] = (v[b] - v[a]) / (t[b] - t[a]);
  }
  return d;
}

void BuildTrack(std::vector<Row>& rows, const RawOptions& o, RawTrack& track) {
  const std::size_t n = rows.size();
  std::vector<double> t(n), fx(n), fy(n);
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = static_cast<double>(rows[k].time - rows[0].time) / 1000.0;
    fx[k] = rows[k].local_y * kFeet;                            // front centre, replay frame
    fy[k] = (rows[k].local_x - kLaneWidthFeet / 2) * kFeet;
  }
  if (o.smooth) {
    fx = SavitzkyGolay(fx, o.window, o.order);
    fy = SavitzkyGolay(fy, o.window, o.order);
  }
  // Heading from the displacement; a (nearly) stopped car keeps the last one; clipped to +-pi/4 (MCZhi's rule
  // against the lateral jitter of raw positions).
  std::vector<double> heading(n, 0.0);
  double last = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? n - 1 : k + 1;
    const double dx = fx[b] - fx[a], dy = fy[b] - fy[a];
    if (std::hypot(dx, dy) > 1e-3) last = std::clamp(std::atan2(dy, dx), -std::numbers::pi / 4, std::numbers::pi / 4);
    heading[k] = last;
  }
  const double half = std::isnan(track.length) ? 0.0 : track.length / 2;
  std::vector<double> cx(n), cy(n);
  for (std::size_t k = 0; k < n; ++k) {
    cx[k] = fx[k] - half * std::cos(heading[k]);
    cy[k] = fy[k] - half * std::sin(heading[k]);
  }
  const std::vector<double> vx = Derivative(cx, t), vy = Derivative(cy, t);
  std::vector<double> speed(n);
  for (std::size_t k = 0; k < n; ++k) {
    speed[k] = (o.smooth || std::isnan(rows[k].vel)) ? std::hypot(vx[k], vy[k]) : rows[k].vel * kFeet;
  }
  const std::vector<double> acc = Derivative(speed, t);
  track.states.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    RawState& s = track.states[k];
    s.time_ms = rows[k].time;
    s.x = cx[k];
    s.y = cy[k];
    s.heading = heading[k];
    s.speed = speed[k];
    s.acceleration = o.smooth ? std::clamp(acc[k], -8.0, 5.0) : rows[k].acc * kFeet;
    s.lane_id = rows[k].lane;
    s.preceding = rows[k].preceding;
    s.following = rows[k].following;
  }
}

}  // namespace

LaneMapping MapLaneId(int lane_id) {
  if (lane_id >= 1 && lane_id <= 5) return {LaneKind::kMainline, lane_id - 1};
  if (lane_id == 6) return {LaneKind::kAuxiliary, 5};
  if (lane_id == 7) return {LaneKind::kOnRamp, -1};
  if (lane_id == 8) return {LaneKind::kOffRamp, -1};
  return {};
}

std::vector<double> SavitzkyGolay(const std::vector<double>& v, int window, int order) {
  const int n = static_cast<int>(v.size());
  if (window < 1 || order < 0) throw InputError("Savitzky-Golay needs window >= 1 and order >= 0");
  const int w = std::min(window, n);
  const int p = std::min(order, w - 1);
  std::vector<double> out(v.size());
  for (int i = 0; i < n; ++i) {
    const int start = std::clamp(i - w / 2, 0, n - w);
    // Normal equations of the polynomial fit in u = j - i (small: (p+1) x (p+1)), solved by Gaussian elimination.
    std::vector<std::vector<double>> a(static_cast<std::size_t>(p + 1), std::vector<double>(static_cast<std::size_t>(p + 2), 0.0));
    for (int j = start; j < start + w; ++j) {
      const double u = j - i;
      std::vector<double> pw(static_cast<std::size_t>(2 * p + 1), 1.0);
      for (std::size_t q = 1; q < pw.size(); ++q) pw[q] = pw[q - 1] * u;
      for (int r = 0; r <= p; ++r) {
        for (int c = 0; c <= p; ++c) a[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] += pw[static_cast<std::size_t>(r + c)];
        a[static_cast<std::size_t>(r)][static_cast<std::size_t>(p + 1)] += pw[static_cast<std::size_t>(r)] * v[static_cast<std::size_t>(j)];
      }
    }
    for (int c = 0; c <= p; ++c) {  // partial pivoting
      int piv = c;
      for (int r = c + 1; r <= p; ++r) {
        if (std::abs(a[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]) > std::abs(a[static_cast<std::size_t>(piv)][static_cast<std::size_t>(c)])) piv = r;
      }
      std::swap(a[static_cast<std::size_t>(c)], a[static_cast<std::size_t>(piv)]);
      for (int r = 0; r <= p; ++r) {
        if (r == c) continue;
        const double f = a[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] / a[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)];
        for (int k = c; k <= p + 1; ++k) a[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)] -= f * a[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
      }
    }
    out[static_cast<std::size_t>(i)] = a[0][static_cast<std::size_t>(p + 1)] / a[0][0];  // the polynomial at u = 0
  }
  return out;
}

namespace {

/// The file's layout, read from its first non-blank line: the separator, the field count and each known column's
/// index (-1: absent).
struct Layout {
  std::array<int, kNumCols> index{};
  bool comma = false;
  std::size_t fields = 0;
  bool header = false;  // the first line names the columns (else it is the original .txt's first data row)
};

Layout ReadLayout(const std::string& line, std::int64_t line_no, const std::string& name) {
  Layout l;
  l.index.fill(-1);
  l.comma = line.find(',') != std::string::npos;
  const std::vector<std::string> first = Split(line, l.comma);
  if (first.empty()) throw InputError(fmt::format("{}: line {}: no fields", name, line_no));
  l.fields = first.size();
  if (ParseNumber(first[0])) {  // no header: the original .txt
    if (l.fields != kTxtColumns) {
      throw InputError(fmt::format("{}: line {}: no header and {} fields (the original .txt has {})", name, line_no,
                                   l.fields, kTxtColumns));
    }
    for (int c = 0; c < kTxtColumns; ++c) l.index[static_cast<std::size_t>(c)] = c;
    return l;
  }
  l.header = true;
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (const auto c = ColumnOf(first[k])) {
      if (l.index[*c] >= 0) throw InputError(fmt::format("{}: line {}: column '{}' twice", name, line_no, first[k]));
      l.index[*c] = static_cast<int>(k);
    }
  }
  for (const Col need : {kVehicle, kTime, kLocalX, kLocalY}) {
    if (l.index[need] < 0) {
      throw InputError(fmt::format("{}: line {}: no '{}' column (names are matched case-insensitively)", name,
                                   line_no, kNames[need]));
    }
  }
  return l;
}

/// One data line as a Row; nullopt for a row of another location than US-101 (counted in `data`).
std::optional<Row> ReadRow(const std::string& line, const Layout& layout, std::int64_t line_no,
                           const std::string& name, RawData& data) {
  const std::vector<std::string> cells = Split(line, layout.comma);
  if (cells.size() != layout.fields) {
    throw InputError(fmt::format("{}: line {}: {} fields, expected {}", name, line_no, cells.size(), layout.fields));
  }
  const auto& index = layout.index;
  auto number = [&](Col c) -> std::optional<double> {
    if (index[c] < 0) return std::nullopt;
    const std::string& s = cells[static_cast<std::size_t>(index[c])];
    if (s.empty() || Lower(s) == "nan" || Lower(s) == "null") return std::nullopt;
    const auto v = ParseNumber(s);
    if (!v) throw InputError(fmt::format("{}: line {}: column '{}': '{}' is not a number", name, line_no, kNames[c], s));
    return v;
  };
  auto integer = [&](Col c, bool required) -> std::int64_t {
    const auto v = number(c);
    if (!v) {
      if (required) throw InputError(fmt::format("{}: line {}: column '{}' is empty", name, line_no, kNames[c]));
      return 0;
    }
    if (*v != std::floor(*v) || std::abs(*v) > 9e15) {
      throw InputError(fmt::format("{}: line {}: column '{}': {} is not an integer", name, line_no, kNames[c], *v));
    }
    return static_cast<std::int64_t>(*v);
  };
  ++data.rows;
  if (index[kLocation] >= 0) {
    const std::string loc = Lower(cells[static_cast<std::size_t>(index[kLocation])]);
    if (!loc.empty() && loc != "us-101" && loc != "us101") {
      ++data.other_locations;
      return std::nullopt;
    }
  }
  Row r;
  r.line = line_no;
  r.vehicle = static_cast<int>(integer(kVehicle, true));
  r.time = integer(kTime, true);
  if (r.time % 100 != 0) {
    throw InputError(fmt::format("{}: line {}: Global_Time {} is not on NGSIM's 100 ms grid", name, line_no, r.time));
  }
  if (index[kFrame] >= 0) r.t0 = r.time - 100 * integer(kFrame, true);
  // The position has no default: an empty or NaN cell was read through an empty optional (issue #31).
  auto required = [&](Col c) {
    const auto v = number(c);
    if (!v) throw InputError(fmt::format("{}: line {}: column '{}' is empty or NaN", name, line_no, kNames[c]));
    return *v;
  };
  r.local_x = required(kLocalX);
  r.local_y = required(kLocalY);
  r.length = number(kLength).value_or(NAN) * kFeet;
  r.width = number(kWidth).value_or(NAN) * kFeet;
  r.v_class = static_cast<int>(integer(kClass, false));
  r.vel = number(kVel).value_or(NAN);
  // A column that is there must hold a value the replay can use (an empty or NaN speed was a NaN state).
  if (index[kVel] >= 0 && !(r.vel >= 0 && r.vel <= 300)) {
    throw InputError(fmt::format("{}: line {}: column 'v_Vel' is {}, not a speed in [0, 300] ft/s", name, line_no,
                                 cells[static_cast<std::size_t>(index[kVel])]));
  }
  r.acc = number(kAcc).value_or(NAN);
  r.lane = static_cast<int>(integer(kLane, index[kLane] >= 0));
  if (index[kLane] >= 0 && (r.lane < 1 || r.lane > 8)) {
    throw InputError(fmt::format("{}: line {}: column 'Lane_ID' is {}, not one of US-101's lanes 1 to 8", name,
                                 line_no, r.lane));
  }
  r.preceding = static_cast<int>(integer(kPreceding, false));
  r.following = static_cast<int>(integer(kFollowing, false));
  if (!(r.length > 0) && index[kLength] >= 0) {
    throw InputError(fmt::format("{}: line {}: v_Length must be positive", name, line_no));
  }
  return r;
}

/// The rows as tracks keyed by (period, vehicle), sorted by time, exact-time duplicates dropped (the Socrata export
/// repeats rows), each smoothed (BuildTrack); tracks ordered by period, start time and vehicle.
void GroupTracks(const std::vector<Row>& rows, const std::string& name, const RawOptions& o, RawData& data) {
  std::map<std::pair<std::int64_t, int>, std::vector<Row>> by_vehicle;
  for (const Row& r : rows) by_vehicle[{r.t0, r.vehicle}].push_back(r);
  for (auto& [key, vr] : by_vehicle) {
    std::stable_sort(vr.begin(), vr.end(), [](const Row& a, const Row& b) { return a.time < b.time; });
    const auto before = vr.size();
    vr.erase(std::unique(vr.begin(), vr.end(), [](const Row& a, const Row& b) { return a.time == b.time; }), vr.end());
    data.duplicates += static_cast<std::int64_t>(before - vr.size());
    RawTrack t;
    t.period_t0_ms = key.first;
    t.vehicle_id = key.second;
    t.length = vr.front().length;
    t.width = vr.front().width;
    t.v_class = vr.front().v_class;
    for (const Row& r : vr) {
      if (r.length != t.length && !(std::isnan(r.length) && std::isnan(t.length))) {
        throw InputError(fmt::format("{}: line {}: vehicle {} changes its v_Length", name, r.line, t.vehicle_id));
      }
    }
    BuildTrack(vr, o, t);
    data.tracks.push_back(std::move(t));
  }
  std::sort(data.tracks.begin(), data.tracks.end(), [](const RawTrack& a, const RawTrack& b) {
    return std::tuple(a.period_t0_ms, a.states.front().time_ms, a.vehicle_id) <
           std::tuple(b.period_t0_ms, b.states.front().time_ms, b.vehicle_id);
  });
}

}  // namespace

RawData ParseNgsimRaw(const std::string& text, const std::string& name, const RawOptions& o) {
  if (o.window < 1 || o.order < 0 || o.order >= o.window) {
    throw InputError(fmt::format("{}: smoothing window {} and order {} (need order < window)", name, o.window, o.order));
  }
  std::istringstream in(text);
  std::string line;
  std::int64_t line_no = 0;
  std::optional<Layout> layout;
  std::vector<Row> rows;
  RawData data;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // Blank by isspace's measure (a lone form feed splits into no cells).
    if (line.find_first_not_of(" \t\f\v\r") == std::string::npos) continue;
    if (!layout) {
      layout = ReadLayout(line, line_no, name);
      if (layout->header) continue;
    }
    if (std::optional<Row> r = ReadRow(line, *layout, line_no, name, data)) rows.push_back(*r);
  }
  if (rows.empty()) throw InputError(fmt::format("{}: no data rows", name));
  data.centre_shifted = layout->index[kLength] >= 0;
  GroupTracks(rows, name, o, data);
  return data;
}

RawData LoadNgsimRaw(const std::string& path, const RawOptions& options) {
  return ParseNgsimRaw(ReadFile(path), path, options);
}

}  // namespace sratrl::ngsim
