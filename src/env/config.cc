#include "sratrl/env/config.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "sratrl/core/check.h"
#include "sratrl/core/config_text.h"
#include "sratrl/env/registry.h"

namespace sratrl::env {
namespace {

using Member = std::variant<int EnvConfig::*, double EnvConfig::*, bool EnvConfig::*, std::string EnvConfig::*,
                            std::vector<double> EnvConfig::*>;

struct Field {
  FieldInfo info;
  Member member;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

Field F(const char* name, int EnvConfig::*m, double lo, double hi, const char* doc) {
  return {{name, "int", doc, lo, hi, {}}, m};
}
Field F(const char* name, double EnvConfig::*m, double lo, double hi, const char* doc) {
  return {{name, "double", doc, lo, hi, {}}, m};
}
Field F(const char* name, bool EnvConfig::*m, const char* doc) { return {{name, "bool", doc, 0, 1, {}}, m}; }
Field F(const char* name, std::string EnvConfig::*m, std::vector<std::string> choices, const char* doc) {
  return {{name, "string", doc, 0, 0, std::move(choices)}, m};
}
Field F(const char* name, std::vector<double> EnvConfig::*m, double lo, double hi, const char* doc) {
  return {{name, "double list", doc, lo, hi, {}}, m};
}

const std::vector<Field>& Fields() {
  using C = EnvConfig;
  static const std::vector<Field> fields = {
      F("scenario", &C::scenario, {}, "registered preset this config started from"),
      F("lanes", &C::lanes, 1, 16, "number of lanes"),
      F("lane_width", &C::lane_width, 2.0, 10.0, "lane width [m]"),
      F("speed_limit", &C::speed_limit, 1.0, 60.0, "lane speed limit [m/s]"),
      F("road_length", &C::road_length, 100.0, 1e6, "road length [m]"),
      F("simulation_frequency", &C::simulation_frequency, 1.0, 1000.0, "simulation frequency [Hz]"),
      F("policy_frequency", &C::policy_frequency, 0.01, 1000.0, "decision frequency [Hz]"),
      F("duration", &C::duration, 0.01, 1e5, "episode time limit [s]"),
      F("traffic", &C::traffic, {"highway-env", "density"}, "initial traffic model"),
      F("vehicles_count", &C::vehicles_count, 0, 1000, "highway-env: IDM cars besides the ego"),
      F("vehicles_density", &C::vehicles_density, 0.01, 100.0, "highway-env: density factor"),
      F("ego_spacing", &C::ego_spacing, 0.01, 100.0, "highway-env: ego spacing factor"),
      F("initial_lane", &C::initial_lane, -1, 15, "ego's initial lane (-1: random)"),
      F("density", &C::density, {"low", "medium", "high", "custom"}, "density preset of spacing_ds/spacing_zeta"),
      F("spacing_ds", &C::spacing_ds, 0.0, 1000.0, "density: safety distance d_s [m]"),
      F("spacing_zeta", &C::spacing_zeta, 1e-3, 100.0, "density: density coefficient zeta [1/s]"),
      F("traffic_behind", &C::traffic_behind, 0.0, 5000.0, "density: window behind the ego [m]"),
      F("traffic_ahead", &C::traffic_ahead, 0.0, 5000.0, "density: window ahead of the ego [m]"),
      F("traffic_speed_min", &C::traffic_speed_min, 0.0, 60.0, "density: min initial traffic speed [m/s]"),
      F("traffic_speed_max", &C::traffic_speed_max, 0.0, 60.0, "density: max initial traffic speed [m/s]"),
      F("other_collisions", &C::other_collisions, "whether IDM cars collide with each other"),
      F("target_speeds", &C::target_speeds, 0.0, 40.0,
        "ego's target speeds of FASTER/SLOWER, ascending and evenly spaced [m/s]"),
      F("observation_vehicles", &C::observation_vehicles, 1, 64, "observed vehicles M (ego included)"),
      F("reward", &C::reward, {"highway", "lanechange", "intrinsic"}, "reward function"),
      F("collision_reward", &C::collision_reward, -kInf, kInf, "highway: collision weight"),
      F("right_lane_reward", &C::right_lane_reward, -kInf, kInf, "highway: right-lane weight"),
      F("high_speed_reward", &C::high_speed_reward, -kInf, kInf, "highway: speed weight"),
      F("reward_speed_min", &C::reward_speed_min, 0.0, 100.0, "highway: speed range low [m/s]"),
      F("reward_speed_max", &C::reward_speed_max, 0.0, 100.0, "highway: speed range high [m/s]"),
      F("normalize_reward", &C::normalize_reward, "highway: map the reward to [0, 1]"),
      F("w_s", &C::w_s, 0.0, 1e3, "lanechange: collision weight w_s"),
      F("w_e", &C::w_e, 0.0, 1e3, "lanechange: efficiency weight w_e"),
      F("w_g", &C::w_g, 0.0, 1e3, "lanechange: goal weight w_g"),
      F("v_min", &C::v_min, 0.0, 100.0, "lanechange: v_min of r_e [m/s]"),
      F("v_max", &C::v_max, 0.0, 100.0, "lanechange: v_max of r_e [m/s]"),
      F("goal_lane", &C::goal_lane, -1, 15, "lanechange: goal lane (-1: rightmost)"),
      F("intrinsic_ref_speed", &C::intrinsic_ref_speed, 0.0, 100.0,
        "intrinsic: displacement normaliser [m/s] (0: raw metres)"),
      F("offroad_terminal", &C::offroad_terminal, "leaving the road terminates the episode"),
      F("t_safe", &C::t_safe, 0.01, 100.0, "THW cost: T_safe [s]"),
      F("cost_eps", &C::cost_eps, 1e-6, 100.0, "THW cost: epsilon of max(v, eps) [m/s]"),
      F("cost_neighbours", &C::cost_neighbours, {"front-rear", "front"},
        "THW cost: front and rear neighbours, or the leaders only (current and target lane)"),
      F("cost_gap", &C::cost_gap, {"bumper", "centre"}, "THW cost: bumper-to-bumper or centre-to-centre gap"),
      F("cost_combine", &C::cost_combine, {"max", "sum"}, "THW cost: worst neighbour, or the sum over them"),
      F("math", &C::math, {"simd", "exact"}, "simd (SLEEF) or exact (glibc, bit-identical)"),
  };
  return fields;
}

const Field* FindField(std::string_view name) {
  for (const Field& f : Fields()) {
    if (f.info.name == name) return &f;
  }
  return nullptr;
}

std::string FormatDouble(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

/// InputError unless lo <= v <= hi (NaN fails); integer fields print as integers.
void CheckRange(const FieldInfo& info, double v, const std::string& where) {
  if (v >= info.lo && v <= info.hi) return;
  const auto show = [&](double x) { return info.type == "int" ? fmt::format("{}", x) : FormatDouble(x); };
  throw InputError(fmt::format("{}: '{}' = {} is out of range [{}, {}]", where, info.name, show(v), show(info.lo),
                               show(info.hi)));
}

void SetField(EnvConfig* c, const Field& f, const toml::node& node, const std::string& where) {
  const std::string& name = f.info.name;
  auto range_check = [&](double v) { CheckRange(f.info, v, where); };
  std::visit(
      [&](auto member) {
        using T = std::remove_reference_t<decltype(c->*member)>;
        if constexpr (std::is_same_v<T, int>) {
          if (!node.is_integer()) throw InputError(fmt::format("{}: '{}' must be an integer", where, name));
          const auto v = node.as_integer()->get();
          range_check(static_cast<double>(v));
          c->*member = static_cast<int>(v);
        } else if constexpr (std::is_same_v<T, double>) {
          double v = 0;
          if (node.is_integer()) {
            v = static_cast<double>(node.as_integer()->get());
          } else if (node.is_floating_point()) {
            v = node.as_floating_point()->get();
          } else {
            throw InputError(fmt::format("{}: '{}' must be a number", where, name));
          }
          range_check(v);
          c->*member = v;
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!node.is_boolean()) throw InputError(fmt::format("{}: '{}' must be true or false", where, name));
          c->*member = node.as_boolean()->get();
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          const toml::array* a = node.as_array();
          if (a == nullptr || a->empty()) {
            throw InputError(fmt::format("{}: '{}' must be a non-empty array of numbers", where, name));
          }
          std::vector<double> v;
          for (const toml::node& e : *a) {
            if (e.is_integer()) {
              v.push_back(static_cast<double>(e.as_integer()->get()));
            } else if (e.is_floating_point()) {
              v.push_back(e.as_floating_point()->get());
            } else {
              throw InputError(fmt::format("{}: '{}' must be an array of numbers", where, name));
            }
            range_check(v.back());
          }
          c->*member = std::move(v);
        } else {
          if (!node.is_string()) throw InputError(fmt::format("{}: '{}' must be a string", where, name));
          std::string v = node.as_string()->get();
          if (!f.info.choices.empty() &&
              std::find(f.info.choices.begin(), f.info.choices.end(), v) == f.info.choices.end()) {
            throw InputError(
                fmt::format("{}: '{}' = \"{}\" is not one of: {}", where, name, v, fmt::join(f.info.choices, ", ")));
          }
          c->*member = std::move(v);
        }
      },
      f.member);
}

toml::table ParseToml(std::string_view text, const std::string& source) {
  CheckConfigText(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source, b.line, b.column, e.description()));
  }
}

}  // namespace

int EnvConfig::frames_per_step() const { return static_cast<int>(std::floor(simulation_frequency / policy_frequency)); }

const std::vector<FieldInfo>& EnvConfigFields() {
  static const std::vector<FieldInfo> infos = [] {
    std::vector<FieldInfo> v;
    for (const Field& f : Fields()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

namespace {

// One field's value in TOML syntax (what ToToml prints and ConfigDifferences compares).
std::string FieldValue(const EnvConfig& c, const Field& f) {
  return std::visit(
      [&](auto member) -> std::string {
        using T = std::remove_cvref_t<decltype(c.*member)>;
        if constexpr (std::is_same_v<T, int>) {
          return std::to_string(c.*member);
        } else if constexpr (std::is_same_v<T, double>) {
          return FormatDouble(c.*member);
        } else if constexpr (std::is_same_v<T, bool>) {
          return c.*member ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          std::vector<std::string> items;
          for (const double v : c.*member) items.push_back(FormatDouble(v));
          return fmt::format("[{}]", fmt::join(items, ", "));
        } else {
          return "\"" + c.*member + "\"";
        }
      },
      f.member);
}

}  // namespace

std::string ToToml(const EnvConfig& c, bool ranges) {
  std::string out;
  for (const Field& f : Fields()) {
    std::string accepts;
    if (ranges && !f.info.choices.empty()) {
      accepts = fmt::format("  (one of: {})", fmt::join(f.info.choices, ", "));
    } else if (ranges && f.info.type != "string" && f.info.type != "bool") {
      accepts = fmt::format("  (range [{}, {}])", f.info.lo, f.info.hi);
    }
    out += fmt::format("{} = {}  # {}{}\n", f.info.name, FieldValue(c, f), f.info.doc, accepts);
  }
  return out;
}

std::vector<std::string> ConfigDifferences(const EnvConfig& a, const EnvConfig& b) {
  std::vector<std::string> out;
  for (const Field& f : Fields()) {
    const std::string va = FieldValue(a, f), vb = FieldValue(b, f);
    if (va != vb) out.push_back(fmt::format("{} ({} -> {})", f.info.name, va, vb));
  }
  return out;
}

namespace {

// The scenario's preset of that name; nullptr when it has none.
const DensityPreset* FindDensityPreset(const std::string& scenario, const std::string& name) {
  const std::vector<DensityPreset>& presets = ScenarioDensityPresets(scenario);
  const auto it = std::find_if(presets.begin(), presets.end(), [&](const DensityPreset& p) { return p.name == name; });
  return it == presets.end() ? nullptr : &*it;
}

// A preset's name stays only while its parameters do: a config that overrides spacing_ds or spacing_zeta is "custom".
void RelabelDensity(EnvConfig* c) {
  if (c->density == "custom") return;
  const DensityPreset* p = FindDensityPreset(c->scenario, c->density);
  if (p == nullptr || p->spacing_ds != c->spacing_ds || p->spacing_zeta != c->spacing_zeta) c->density = "custom";
}

}  // namespace

void ApplyDensityPreset(EnvConfig* c, const std::string& name) {
  if (name != "custom") {
    const DensityPreset* p = FindDensityPreset(c->scenario, name);
    if (p == nullptr) {
      std::string names;
      for (const DensityPreset& d : ScenarioDensityPresets(c->scenario)) names += d.name + ", ";
      if (names.empty()) {
        throw InputError(fmt::format("density '{}': scenario '{}' has no density presets (its traffic is '{}'; the "
                                     "presets set the spacing of density traffic)",
                                     name, c->scenario, c->traffic));
      }
      throw InputError(fmt::format("unknown density '{}' (expected {}or custom)", name, names));
    }
    c->spacing_ds = p->spacing_ds;
    c->spacing_zeta = p->spacing_zeta;
  }
  c->density = name;
}

EnvConfig ParseEnvConfig(std::string_view toml_text, const std::string& source, const std::string& base_scenario) {
  const toml::table table = ParseToml(toml_text, source);
  for (const auto& [key, node] : table) {
    if (FindField(key.str()) == nullptr) throw InputError(fmt::format("{}: unknown key '{}'", source, key.str()));
  }
  EnvConfig c = base_scenario.empty() ? EnvConfig{} : ScenarioDefaults(base_scenario);
  if (const toml::node* s = table.get("scenario")) {
    EnvConfig tmp;
    SetField(&tmp, *FindField("scenario"), *s, source);
    c = ScenarioDefaults(tmp.scenario);
  }
  if (const toml::node* d = table.get("density")) {
    EnvConfig tmp;
    SetField(&tmp, *FindField("density"), *d, source);
    ApplyDensityPreset(&c, tmp.density);
  }
  for (const auto& [key, node] : table) {
    if (key.str() == "scenario" || key.str() == "density") continue;
    SetField(&c, *FindField(key.str()), node, source);
  }
  RelabelDensity(&c);
  Validate(c);
  return c;
}

void ApplyOverride(EnvConfig* c, std::string_view kv) {
  const auto eq = kv.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw InputError(fmt::format("override '{}' must look like key=value", kv));
  }
  const std::string key(kv.substr(0, eq));
  const std::string value(kv.substr(eq + 1));
  const Field* f = FindField(key);
  if (f == nullptr) throw InputError(fmt::format("unknown config key '{}'", key));
  toml::table t;
  try {
    t = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    t = toml::table{{"v", value}};  // a bare word is a string
  }
  if (f->info.type == "string" && !t.get("v")->is_string()) t = toml::table{{"v", value}};
  if (key == "scenario") {
    EnvConfig tmp;
    SetField(&tmp, *f, *t.get("v"), "override");
    *c = ScenarioDefaults(tmp.scenario);
    return;
  }
  if (key == "density") {
    EnvConfig tmp;
    SetField(&tmp, *f, *t.get("v"), "override");
    ApplyDensityPreset(c, tmp.density);
    return;
  }
  SetField(c, *f, *t.get("v"), "override");
  RelabelDensity(c);
}

void Validate(const EnvConfig& c) {
  // Every field within its documented range, however the config was built (TOML, --set, a highway-env case file,
  // Python, code): a config that bypassed the parser must not reach the simulator (lanes = 0 crashed it).
  for (const Field& f : Fields()) {
    const FieldInfo& info = f.info;
    auto range = [&](double v) { CheckRange(info, v, "config"); };
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(c.*member)>;
          const T& v = c.*member;
          if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double>) {
            range(static_cast<double>(v));
          } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            if (v.empty()) throw InputError(fmt::format("config: '{}' must not be empty", info.name));
            for (const double x : v) range(x);
          } else if constexpr (std::is_same_v<T, std::string>) {
            if (!info.choices.empty() && std::find(info.choices.begin(), info.choices.end(), v) == info.choices.end()) {
              throw InputError(fmt::format("config: '{}' = '{}' (expected {})", info.name, v, fmt::join(info.choices, ", ")));
            }
          }
        },
        f.member);
  }
  if (c.policy_frequency > c.simulation_frequency) {
    throw InputError(fmt::format("policy_frequency ({}) must not exceed simulation_frequency ({})", c.policy_frequency,
                                 c.simulation_frequency));
  }
  if (c.initial_lane >= c.lanes) {
    throw InputError(fmt::format("initial_lane {} does not exist on a {}-lane road", c.initial_lane, c.lanes));
  }
  if (c.goal_lane >= c.lanes) {
    throw InputError(fmt::format("goal_lane {} does not exist on a {}-lane road", c.goal_lane, c.lanes));
  }
  if (c.traffic_speed_min > c.traffic_speed_max) throw InputError("traffic_speed_min exceeds traffic_speed_max");
  if (c.reward_speed_min >= c.reward_speed_max) throw InputError("reward_speed_min must be below reward_speed_max");
  if (c.v_min >= c.v_max) throw InputError("v_min must be below v_max");
  // speed_to_index maps speeds linearly onto the indices, so the targets must be ascending and evenly spaced.
  const auto& ts = c.target_speeds;
  const double step = ts.size() > 1 ? ts[1] - ts[0] : 0.0;
  for (std::size_t k = 1; k < ts.size(); ++k) {
    if (!(ts[k] > ts[k - 1]) || std::abs((ts[k] - ts[k - 1]) - step) > 1e-9 * std::max(1.0, std::abs(step))) {
      throw InputError(fmt::format("target_speeds [{}] must be ascending and evenly spaced", fmt::join(ts, ", ")));
    }
  }
  if (c.density != "custom" && c.traffic_kind() != TrafficKind::kDensity) {
    throw InputError(fmt::format("density '{}' does nothing here: its presets set the spacing of traffic = \"density\", "
                                 "and this config's traffic is \"{}\"", c.density, c.traffic));
  }
  if (c.traffic_kind() == TrafficKind::kDensity && c.initial_lane >= 0 && c.has_goal_lane() &&
      c.initial_lane == c.goal_lane_index()) {
    throw InputError("initial_lane must differ from the goal lane in the lane-change task");
  }
}

RewardKind EnvConfig::reward_kind() const {
  if (reward == "highway") return RewardKind::kHighway;
  if (reward == "lanechange") return RewardKind::kLaneChange;
  if (reward == "intrinsic") return RewardKind::kIntrinsic;
  throw InputError("reward: unknown value '" + reward + "' (highway, lanechange or intrinsic)");
}

TrafficKind EnvConfig::traffic_kind() const {
  if (traffic == "highway-env") return TrafficKind::kHighwayEnv;
  if (traffic == "density") return TrafficKind::kDensity;
  throw InputError("traffic: unknown value '" + traffic + "' (highway-env or density)");
}

}  // namespace sratrl::env
