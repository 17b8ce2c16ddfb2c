// sratrl._core: the env layer for Python. Thin on purpose; the Gymnasium-shaped classes and the spaces live in
// python/sratrl/*.py. No LibTorch here, so importing sratrl never loads it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <chrono>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sratrl/core/check.h"
#include "sratrl/env/batched_env.h"
#include "sratrl/env/config.h"
#include "sratrl/env/family/family_env.h"

#include <nlohmann/json.hpp>
#include "sratrl/env/highway_env.h"
#include "sratrl/env/registry.h"
#include "sratrl/viz/render.h"

namespace py = pybind11;
using sratrl::InputError;
using sratrl::env::BatchedEnv;
using sratrl::env::EnvConfig;
using sratrl::env::HighwayEnv;
using sratrl::env::StepInfo;

namespace {

/// A Python value as the TOML text ApplyOverride parses; the key is only for the message.
std::string TomlValue(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();  // repr round-trips
  if (py::isinstance<py::str>(v)) {
    std::string out = "\"";
    for (const char ch : v.cast<std::string>()) {
      if (ch == '"' || ch == '\\') out += '\\';
      if (static_cast<unsigned char>(ch) < 0x20) throw py::value_error(fmt::format("{}: control character in string", key));
      out += ch;
    }
    return out + "\"";
  }
  if (py::hasattr(v, "tolist")) return TomlValue(key, v.attr("tolist")());  // numpy scalars and arrays
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    const py::list items(py::reinterpret_borrow<py::object>(v));
    std::string out = "[";
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + TomlValue(key, items[i]);
    return out + "]";
  }
  throw py::value_error(
      fmt::format("{}: unsupported value type {}", key, py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
}

bool KnownKey(const std::string& key) {
  for (const auto& f : sratrl::env::EnvConfigFields()) {
    if (f.name == key) return true;
  }
  return false;
}

/// Scenario preset, then `density`, then every other key (the order ParseEnvConfig uses); then Validate.
EnvConfig MakeConfig(const std::string& id, const py::dict& overrides) {
  EnvConfig c;
  try {
    c = sratrl::env::ScenarioDefaults(id);
  } catch (const InputError& e) {
    throw py::key_error(e.what());
  }
  std::vector<std::pair<std::string, py::handle>> rest;
  for (const auto& [k, v] : overrides) {
    const std::string key = py::str(k).cast<std::string>();
    if (!KnownKey(key)) throw py::key_error(fmt::format("unknown config key '{}' (`sratrl scenario show --scenario {}` lists them)", key, id));
    if (key == "scenario") throw py::key_error("'scenario' is the first argument of make(), not a config key");
    if (v.is_none()) continue;
    if (key == "density") {
      rest.insert(rest.begin(), {key, v});
    } else {
      rest.emplace_back(key, v);
    }
  }
  try {
    for (const auto& [key, v] : rest) sratrl::env::ApplyOverride(&c, key + "=" + TomlValue(key, v));
    sratrl::env::Validate(c);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  return c;
}

std::uint64_t SeedOf(const py::handle& seed) {
  if (py::isinstance<py::bool_>(seed) || !py::hasattr(seed, "__index__")) {
    throw py::type_error("seed must be an int or None");
  }
  const py::object s = seed.attr("__index__")();
  const bool negative = PyObject_RichCompareBool(s.ptr(), py::int_(0).ptr(), Py_LT) == 1;
  const unsigned long long v = PyLong_AsUnsignedLongLong(s.ptr());
  if (negative || (v == static_cast<unsigned long long>(-1) && PyErr_Occurred())) {
    PyErr_Clear();
    throw py::value_error(fmt::format("seed must be in [0, 2**64), got {}", py::repr(s).cast<std::string>()));
  }
  return v;
}

int ActionOf(const py::handle& a) {
  long long v = 0;
  if (PyLong_CheckExact(a.ptr())) {  // the common case, without attribute lookups
    v = PyLong_AsLongLong(a.ptr());
    if (v == -1 && PyErr_Occurred()) {
      PyErr_Clear();
      v = -1;
    }
  } else if (py::isinstance<py::bool_>(a) || !py::hasattr(a, "__index__")) {
    throw py::type_error("action must be an int in [0, 5)");
  } else {
    v = py::int_(a.attr("__index__")()).cast<long long>();
  }
  if (v < 0 || v >= sratrl::env::kNumActions) throw py::value_error(fmt::format("action {} outside [0, 5)", v));
  return static_cast<int>(v);
}

/// Names of the reward terms in StepInfo::term for a reward kind (highway-env's names for highway).
std::vector<std::string> TermNames(sratrl::env::RewardKind reward) {
  using enum sratrl::env::RewardKind;
  switch (reward) {
    case kHighway: return {"collision_reward", "right_lane_reward", "high_speed_reward", "on_road_reward"};
    case kLaneChange: return {"safety", "efficiency", "goal"};
    case kIntrinsic: break;
  }
  return {"displacement"};
}

void CheckActions(const py::array_t<int, py::array::c_style | py::array::forcecast>& actions) {
  const int* a = actions.data();
  for (py::ssize_t k = 0; k < actions.size(); ++k) {
    if (a[k] < 0 || a[k] >= sratrl::env::kNumActions) throw py::value_error(fmt::format("action {} outside [0, 5)", a[k]));
  }
}

/// An H x W x 3 frame of `env` now (the HUD shows the last action and reward); viz's InputError is a ValueError.
py::array_t<std::uint8_t> RenderFrame(const HighwayEnv& env, int action, double reward, int width, int height,
                                      double scale, bool hud) {
  sratrl::viz::Scene scene = sratrl::viz::SceneOf(env);
  scene.action = action;
  scene.reward = reward;
  const sratrl::viz::Image img = sratrl::viz::Render(scene, {width, height, scale, 0.3, hud});
  py::array_t<std::uint8_t> out({img.height, img.width, 3});
  std::copy(img.rgb.begin(), img.rgb.end(), out.mutable_data());
  return out;
}

class PyEnv {
 public:
  PyEnv(const EnvConfig& c, std::uint64_t seed) : env_(c, seed) {
    for (const char* k : {"speed", "crashed", "offroad", "lane", "target_lane", "on_goal_lane", "cost", "rewards",
                          "time", "step"}) {
      keys_.emplace_back(k);
    }
    for (const auto& t : TermNames(c.reward_kind())) term_keys_.emplace_back(t);
  }

  py::tuple Reset(const py::object& seed) {
    std::optional<std::uint64_t> s;
    if (!seed.is_none()) s = SeedOf(seed);
    py::array_t<float> obs = NewObs();
    const StepInfo info = env_.Reset(s, obs.mutable_data());
    last_ = {};
    last_action_ = -1;
    started_ = true;
    return py::make_tuple(std::move(obs), Info(info));
  }

  py::tuple Step(const py::handle& action) {
    if (!started_) throw py::value_error("step() before reset(): call reset() first");
    if (last_.terminated || last_.truncated) {
      // Gymnasium's env checker: a step after the episode ended is undefined behaviour, warned about.
      if (PyErr_WarnEx(PyExc_UserWarning,
                       "step() after the episode ended (terminated or truncated): call reset(); the simulation goes on "
                       "past the episode's end",
                       1) != 0) {
        throw py::error_already_set();
      }
    }
    const int a = ActionOf(action);
    py::array_t<float> obs = NewObs();
    last_ = env_.Step(a, obs.mutable_data());
    last_action_ = a;
    return py::make_tuple(std::move(obs), last_.reward, last_.terminated, last_.truncated, Info(last_.info));
  }

  py::array_t<std::uint8_t> Render(int width, int height, double scale, bool hud) const {
    if (!started_) throw py::value_error("render() before reset(): call reset() first");
    return RenderFrame(env_, last_action_, last_.reward, width, height, scale, hud);
  }

  /// Every vehicle now: x, y, heading, speed, lane, target_lane, crashed (the episode JSON's fields).
  py::array_t<double> Vehicles() const {
    const auto& t = env_.world().traffic();
    py::array_t<double> out({t.size(), 7});
    auto m = out.mutable_unchecked<2>();
    for (int i = 0; i < t.size(); ++i) {
      const double row[7] = {t.x[i], t.y[i], t.heading[i], t.speed[i], double(t.lane[i]), double(t.target_lane[i]),
                             t.crashed[i] ? 1.0 : 0.0};
      for (int k = 0; k < 7; ++k) m(i, k) = row[k];
    }
    return out;
  }

  const HighwayEnv& env() const { return env_; }

  /// bench: the same actions stepped in C++ alone (resets included), seconds; the Python loop's extra time over
  /// this is what the binding costs.
  double StepLoop(const py::array_t<int, py::array::c_style | py::array::forcecast>& actions) {
    if (!started_) throw py::value_error("call reset() first");
    CheckActions(actions);
    std::vector<float> obs(static_cast<std::size_t>(env_.obs_size()));
    const int* a = actions.data();
    const auto n = actions.size();
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    for (py::ssize_t k = 0; k < n; ++k) {
      const auto r = env_.Step(a[k], obs.data());
      if (r.terminated || r.truncated) env_.Reset(std::nullopt, obs.data());
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

 private:
  py::array_t<float> NewObs() const { return py::array_t<float>({env_.obs_rows(), sratrl::env::kObsFeatures}); }

  py::dict Info(const StepInfo& i) const {
    py::dict d;
    d[keys_[0]] = i.speed;
    d[keys_[1]] = py::bool_(i.crashed);
    d[keys_[2]] = py::bool_(i.offroad);
    d[keys_[3]] = i.lane;
    d[keys_[4]] = i.target_lane;
    d[keys_[5]] = py::bool_(i.on_goal_lane);
    d[keys_[6]] = i.cost;
    py::dict r;
    for (std::size_t k = 0; k < term_keys_.size(); ++k) r[term_keys_[k]] = i.term[k];
    d[keys_[7]] = std::move(r);
    d[keys_[8]] = env_.time();
    d[keys_[9]] = env_.policy_steps();
    return d;
  }

  HighwayEnv env_;
  std::vector<py::str> keys_, term_keys_;  // made once: a dict key from a C string costs ~50 ns per use
  sratrl::env::StepResult last_;
  int last_action_ = -1;
  bool started_ = false;
};

/// BatchedEnv plus the per-env info fields as arrays; every buffer has a fixed address for the object's life, so
/// Python takes numpy views of them once (they change in place at each reset and step).
class PyVectorEnv {
 public:
  PyVectorEnv(const EnvConfig& c, int n, std::uint64_t seed, int threads) : rows_(c.observation_vehicles) {
    if (n < 1 || n > 65536) throw py::value_error(fmt::format("num_envs {} outside [1, 65536]", n));
    if (threads < 1 || threads > 1024) throw py::value_error(fmt::format("threads {} outside [1, 1024]", threads));
    env_ = std::make_unique<BatchedEnv>(c, n, seed, threads);
    const auto size = static_cast<std::size_t>(n);
    lane_.assign(size, 0);
    target_lane_.assign(size, 0);
    speed_.assign(size, 0);
    crashed_.assign(size, 0);
    offroad_.assign(size, 0);
    on_goal_.assign(size, 0);
    done_.assign(size, 0);
    actions_.assign(size, 0);
  }

  void Reset(const py::object& seed) {
    if (py::isinstance<py::list>(seed) || py::isinstance<py::tuple>(seed)) {  // Gymnasium: one seed (or None) per env
      const auto seeds = seed.cast<py::sequence>();
      if (static_cast<int>(seeds.size()) != n()) {
        throw py::value_error(fmt::format("reset(seed=[...]) needs {} seeds (one per env), got {}", n(), seeds.size()));
      }
      std::vector<std::optional<std::uint64_t>> each;
      for (const auto& s : seeds) each.push_back(s.is_none() ? std::nullopt : std::optional<std::uint64_t>(SeedOf(s)));
      env_->ReseedEach(each);
    } else if (!seed.is_none()) {
      env_->Reseed(SeedOf(seed));
    }
    {
      py::gil_scoped_release release;
      env_->Reset();
    }
    Gather();
    std::fill(done_.begin(), done_.end(), 0);
    started_ = true;
  }

  void Step(const py::array& actions) {
    if (!started_) throw py::value_error("step() before reset(): call reset() first");
    if (actions.ndim() != 1 || actions.shape(0) != n()) {
      throw py::value_error(fmt::format("actions must have shape ({},), got {}", n(),
                                        py::str(actions.attr("shape")).cast<std::string>()));
    }
    const char kind = actions.dtype().kind();
    if (kind != 'i' && kind != 'u') throw py::type_error("actions must be an integer array");
    const auto a = py::array_t<long long, py::array::forcecast>::ensure(actions);
    const long long* p = a.data();
    for (std::size_t i = 0; i < actions_.size(); ++i) {
      if (p[i] < 0 || p[i] >= sratrl::env::kNumActions) {
        throw py::value_error(fmt::format("actions[{}] = {} outside [0, 5)", i, p[i]));
      }
      actions_[i] = static_cast<int>(p[i]);
    }
    {
      py::gil_scoped_release release;
      env_->Step(actions_);
    }
    Gather();
    const auto& out = env_->last();
    for (std::size_t i = 0; i < done_.size(); ++i) done_[i] = out.terminated[i] || out.truncated[i];
  }

  /// bench: T x N actions stepped in C++ alone, seconds.
  double StepLoop(const py::array_t<int, py::array::c_style | py::array::forcecast>& actions) {
    if (!started_) throw py::value_error("call reset() first");
    if (actions.ndim() != 2 || actions.shape(1) != n()) throw py::value_error("actions must be T x num_envs");
    CheckActions(actions);
    const int* a = actions.data();
    const auto steps = actions.shape(0);
    const auto n = static_cast<std::size_t>(this->n());
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    for (py::ssize_t k = 0; k < steps; ++k) env_->Step(std::span<const int>(a + k * static_cast<py::ssize_t>(n), n));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  /// Read-only numpy views of every buffer, keeping `self` alive.
  static py::dict Buffers(const py::object& self) {
    auto& v = self.cast<PyVectorEnv&>();
    const auto& o = v.env_->last();
    const py::ssize_t n = v.n(), rows = v.rows_, f = sratrl::env::kObsFeatures;
    const py::dtype b("bool");
    py::dict d;
    d["obs"] = View(o.obs, {n, rows, f}, self);
    d["final_obs"] = View(o.final_obs, {n, rows, f}, self);
    d["reward"] = View(o.reward, {n}, self);
    d["cost"] = View(o.cost, {n}, self);
    d["terminated"] = View(o.terminated, {n}, self, b);
    d["truncated"] = View(o.truncated, {n}, self, b);
    d["done"] = View(v.done_, {n}, self, b);
    d["speed"] = View(v.speed_, {n}, self);
    d["crashed"] = View(v.crashed_, {n}, self, b);
    d["offroad"] = View(v.offroad_, {n}, self, b);
    d["lane"] = View(v.lane_, {n}, self);
    d["target_lane"] = View(v.target_lane_, {n}, self);
    d["on_goal_lane"] = View(v.on_goal_, {n}, self, b);
    return d;
  }

  [[nodiscard]] int n() const { return env_->size(); }
  [[nodiscard]] int obs_rows() const { return rows_; }
  [[nodiscard]] double policy_frequency() const { return env_->env(0).config().policy_frequency; }

  py::array_t<std::uint8_t> Render(int i, int width, int height, double scale) const {
    if (!started_) throw py::value_error("render() before reset(): call reset() first");
    if (i < 0 || i >= n()) throw py::index_error(fmt::format("env {} outside [0, {})", i, n()));
    const auto k = static_cast<std::size_t>(i);
    return RenderFrame(env_->env(i), actions_[k], env_->last().reward[k], width, height, scale, true);
  }

 private:
  void Gather() {
    const auto& info = env_->last().info;
    for (std::size_t i = 0; i < info.size(); ++i) {
      lane_[i] = info[i].lane;
      target_lane_[i] = info[i].target_lane;
      speed_[i] = info[i].speed;
      crashed_[i] = info[i].crashed;
      offroad_[i] = info[i].offroad;
      on_goal_[i] = info[i].on_goal_lane;
    }
  }

  template <typename T>
  static py::array View(const std::vector<T>& data, std::vector<py::ssize_t> shape, const py::object& owner,
                        const py::dtype& dtype = py::dtype::of<T>()) {
    std::vector<py::ssize_t> strides(shape.size());
    auto s = static_cast<py::ssize_t>(sizeof(T));
    for (std::size_t k = shape.size(); k-- > 0;) {
      strides[k] = s;
      s *= shape[k];
    }
    py::array a(dtype, shape, strides, data.data(), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }

  int rows_;
  std::unique_ptr<BatchedEnv> env_;
  std::vector<int> lane_, target_lane_, actions_;
  std::vector<double> speed_;
  std::vector<std::uint8_t> crashed_, offroad_, on_goal_, done_;
  bool started_ = false;
};

/// merge-v0, roundabout-v0, intersection-v0 (the network simulator) with their default configs.
class PyFamilyEnv {
 public:
  PyFamilyEnv(sratrl::env::family::FamilyId id, const std::string& config_json) : env_(id, ParseDict(config_json)) {}

  void Configure(const std::string& config_json) { env_.Configure(ParseDict(config_json)); }
  [[nodiscard]] std::string ConfigJson() const { return env_.dict().dump(); }

  py::tuple Reset(std::optional<std::uint64_t> seed) {
    const auto r = env_.Reset(seed);
    started_ = true;
    return py::make_tuple(Obs(r), Info(r, -1));
  }
  py::tuple Step(int action) {
    if (!started_) throw py::value_error("step() before reset()");
    if (action < 0 || action >= env_.NumActions()) {
      throw py::value_error(fmt::format("action {} is not in [0, {})", action, env_.NumActions()));
    }
    const auto r = env_.Step(action);
    return py::make_tuple(Obs(r), r.reward, r.terminated, r.truncated, Info(r, action));
  }
  /// Every vehicle as a dict (uid, kind, x, y, heading, speed, lane, target_lane, crashed).
  [[nodiscard]] py::list Vehicles() const {
    py::list out;
    const auto& w = env_.world();
    for (const auto& v : w.vehicles()) {
      py::dict d;
      d["uid"] = v.uid;
      d["ego"] = v.uid == env_.ego_uid();
      d["x"] = v.position.x;
      d["y"] = v.position.y;
      d["heading"] = v.heading;
      d["speed"] = v.speed;
      d["lane"] = w.network().Describe(v.lane_index);
      d["target_lane"] = w.network().Describe(v.target_lane_index);
      d["crashed"] = v.crashed;
      out.append(d);
    }
    return out;
  }
  [[nodiscard]] int num_actions() const { return env_.NumActions(); }
  [[nodiscard]] std::pair<int, int> obs_shape() const {
    const auto& o = env_.config().observation;
    return {o.vehicles_count, static_cast<int>(o.features.size())};
  }
  [[nodiscard]] int max_episode_steps() const {
    const auto& d = env_.config().duration;
    return d ? static_cast<int>(*d) : -1;
  }
  [[nodiscard]] int policy_frequency() const { return env_.config().policy_frequency; }

 private:
  py::array_t<float> Obs(const sratrl::env::family::FamilyStep& r) const {
    const auto [rows, cols] = obs_shape();
    py::array_t<float> a({rows, cols});
    std::copy(r.obs.begin(), r.obs.end(), a.mutable_data());
    return a;
  }
  py::dict Info(const sratrl::env::family::FamilyStep& r, int action) const {
    py::dict info;
    info["speed"] = r.speed;
    info["crashed"] = r.crashed;
    info["action"] = action < 0 ? py::object(py::none()) : py::object(py::int_(action));
    py::dict rewards;
    for (const auto& [name, value] : r.reward_terms) rewards[py::str(name)] = value;
    info["rewards"] = rewards;
    info["time"] = env_.time();
    return info;
  }

  static nlohmann::json ParseDict(const std::string& text) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw py::value_error(fmt::format("config: not JSON-serialisable ({})", e.what()));
    }
  }

  sratrl::env::family::FamilyEnv env_;
  bool started_ = false;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "sratrl's C++ env layer (use the sratrl package, not this module)";
  m.attr("__version__") = SRATRL_VERSION;
  m.attr("num_actions") = sratrl::env::kNumActions;
  m.attr("obs_features") = sratrl::env::kObsFeatures;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("scenario_names", &sratrl::env::ScenarioNames);
  m.def("family_default_config", [](const std::string& id) {
    const auto family = sratrl::env::family::FamilyIdNamed(id);
    if (!family) throw py::key_error(fmt::format("'{}' is not merge-v0, roundabout-v0 or intersection-v0", id));
    return sratrl::env::family::DefaultFamilyDict(*family).dump();
  });
  m.def("family_names", [] {
    return std::vector<std::string>{"merge-v0", "roundabout-v0", "intersection-v0"};
  });
  m.def("config_toml", [](const std::string& id, const py::dict& overrides) {
    return sratrl::env::ToToml(MakeConfig(id, overrides));
  });
  m.def("config_keys", [] {
    std::vector<std::string> out;
    for (const auto& f : sratrl::env::EnvConfigFields()) out.push_back(f.name);
    return out;
  });

  py::class_<PyEnv>(m, "Env")
      .def(py::init([](const std::string& id, const py::dict& overrides, const py::object& seed) {
             return std::make_unique<PyEnv>(MakeConfig(id, overrides), seed.is_none() ? 0 : SeedOf(seed));
           }),
           py::arg("id"), py::arg("overrides"), py::arg("seed") = py::none())
      .def("reset", &PyEnv::Reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::Step, py::arg("action"))
      .def("render", &PyEnv::Render, py::arg("width") = 600, py::arg("height") = 150, py::arg("scale") = 5.5,
           py::arg("hud") = true)
      .def("vehicles", &PyEnv::Vehicles)
      .def("_step_loop", &PyEnv::StepLoop)
      .def("get_state", [](const PyEnv& e) { return e.env().GetState(); })
      .def_property_readonly("obs_rows", [](const PyEnv& e) { return e.env().obs_rows(); })
      .def_property_readonly("max_episode_steps", [](const PyEnv& e) { return e.env().max_episode_steps(); })
      .def_property_readonly("reward_range", [](const PyEnv& e) { return e.env().reward_range(); })
      .def_property_readonly("policy_frequency", [](const PyEnv& e) { return e.env().config().policy_frequency; })
      .def_property_readonly("config_toml", [](const PyEnv& e) { return sratrl::env::ToToml(e.env().config()); });

  py::class_<PyFamilyEnv>(m, "FamilyEnv")
      .def(py::init([](const std::string& id, const std::string& config_json) {
             const auto family = sratrl::env::family::FamilyIdNamed(id);
             if (!family) throw py::key_error(fmt::format("'{}' is not merge-v0, roundabout-v0 or intersection-v0", id));
             return std::make_unique<PyFamilyEnv>(*family, config_json);
           }),
           py::arg("id"), py::arg("config_json") = "null")
      .def("configure", &PyFamilyEnv::Configure, py::arg("config_json"))
      .def_property_readonly("config_json", &PyFamilyEnv::ConfigJson)
      .def("reset",
           [](PyFamilyEnv& e, const py::object& seed) {
             return e.Reset(seed.is_none() ? std::nullopt : std::optional<std::uint64_t>(SeedOf(seed)));
           },
           py::arg("seed") = py::none())
      .def("step", &PyFamilyEnv::Step, py::arg("action"))
      .def("vehicles", &PyFamilyEnv::Vehicles)
      .def_property_readonly("num_actions", &PyFamilyEnv::num_actions)
      .def_property_readonly("obs_shape", &PyFamilyEnv::obs_shape)
      .def_property_readonly("max_episode_steps", &PyFamilyEnv::max_episode_steps)
      .def_property_readonly("policy_frequency", &PyFamilyEnv::policy_frequency);

  py::class_<PyVectorEnv>(m, "VectorEnv")
      .def(py::init([](const std::string& id, int n, const py::object& seed, int threads, const py::dict& overrides) {
             return std::make_unique<PyVectorEnv>(MakeConfig(id, overrides), n, seed.is_none() ? 0 : SeedOf(seed),
                                                  threads);
           }),
           py::arg("id"), py::arg("num_envs"), py::arg("seed"), py::arg("threads"), py::arg("overrides"))
      .def("reset", &PyVectorEnv::Reset, py::arg("seed") = py::none())
      .def("step", &PyVectorEnv::Step, py::arg("actions"))
      .def("buffers", &PyVectorEnv::Buffers)
      .def("_step_loop", &PyVectorEnv::StepLoop)
      .def("render", &PyVectorEnv::Render, py::arg("index"), py::arg("width") = 600, py::arg("height") = 150,
           py::arg("scale") = 5.5)
      .def_property_readonly("policy_frequency", &PyVectorEnv::policy_frequency)
      .def_property_readonly("num_envs", &PyVectorEnv::n)
      .def_property_readonly("obs_rows", &PyVectorEnv::obs_rows);
}
