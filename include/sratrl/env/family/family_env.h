// highway-env's merge-v0, roundabout-v0 and intersection-v0 on the network simulator (shared/docs/family-spec.md
// §1.7–§1.8): their default configs, reset draws, the Kinematics observation, rewards with their terms, termination,
// truncation, and intersection-v0's regulated road with vehicles cleared and spawned after each step.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sratrl/core/rng.h"
#include "sratrl/sim/net/net_world.h"

namespace sratrl::env::family {

enum class FamilyId { kMerge, kRoundabout, kIntersection };

[[nodiscard]] const char* FamilyEnvName(FamilyId id);
/// "merge-v0" | "roundabout-v0" | "intersection-v0"; std::nullopt for another name.
[[nodiscard]] std::optional<FamilyId> FamilyIdNamed(const std::string& name);

enum class Feature : std::uint8_t { kPresence, kX, kY, kVx, kVy, kCosH, kSinH };

/// KinematicObservation's configuration.
struct KinematicsConfig {
  std::vector<Feature> features = {Feature::kPresence, Feature::kX, Feature::kY, Feature::kVx, Feature::kVy};
  int vehicles_count = 5;
  /// features_range for x, y, vx, vy; absent: computed at the first observation after reset (from the ego's edge).
  std::optional<std::array<std::pair<double, double>, 4>> features_range;
  bool absolute = false, normalize = true, clip = true, see_behind = false, include_obstacles = true;
};

/// The env's config dict (highway-env's key names in the comments), with its default per env.
struct FamilyConfig {
  FamilyId id = FamilyId::kMerge;
  int simulation_frequency = 15, policy_frequency = 1;
  std::optional<double> duration;  // "duration" [policy steps]; merge-v0 has none (never truncated)
  KinematicsConfig observation;
  std::vector<double> target_speeds = {20, 25, 30};  // action.target_speeds
  bool longitudinal = true, lateral = true;          // action.longitudinal / lateral
  double collision_reward = -1, right_lane_reward = 0.1, high_speed_reward = 0.2, lane_change_reward = -0.05,
         merging_speed_reward = -0.5, arrived_reward = 1;
  std::pair<double, double> reward_speed_range = {20, 30};
  bool normalize_reward = true;
  std::optional<int> incoming_vehicle_destination;  // roundabout-v0
  int initial_vehicle_count = 10;                   // intersection-v0
  double spawn_probability = 0.6;
  std::string destination = "o1";
  bool offroad_terminal = false;
};

/// The env's default_config() as highway-env 1.12.1 has it (rendering keys included): its config dict.
[[nodiscard]] nlohmann::json DefaultFamilyDict(FamilyId id);
/// highway-env's configure(delta) on `dict`: each top-level key replaces its value (so an "observation" or "action"
/// dict replaces the whole dict and must name its type). A key the env's default config lacks is refused by name;
/// the result is checked (FamilyConfigFromDict) before it is returned.
[[nodiscard]] nlohmann::json ConfigureFamilyDict(FamilyId id, const nlohmann::json& dict, const nlohmann::json& delta);
/// The typed config of a config dict; InputError naming the key for a value not modelled or out of range (rendering
/// keys are accepted and unused).
[[nodiscard]] FamilyConfig FamilyConfigFromDict(FamilyId id, const nlohmann::json& dict);
[[nodiscard]] FamilyConfig DefaultFamilyConfig(FamilyId id);

struct FamilyStep {
  std::vector<float> obs;  // vehicles_count x features, row-major
  double reward = 0;
  bool terminated = false, truncated = false;
  std::vector<std::pair<std::string, double>> reward_terms;  // info["rewards"], in highway-env's dict order
  double speed = 0;
  bool crashed = false;
};

class FamilyEnv {
 public:
  /// gymnasium.make(id, config=delta): the default dict configured with `delta` (none: the defaults).
  explicit FamilyEnv(FamilyId id, const nlohmann::json& delta = nullptr);
  /// configure(delta), effective at the next Reset.
  void Configure(const nlohmann::json& delta);
  /// The config dict as highway-env's env.config (with a pending configure() applied).
  [[nodiscard]] const nlohmann::json& dict() const { return pending_ ? pending_->second : dict_; }

  /// reset(seed): the road, the vehicles with highway-env's draws from default_rng(seed), the first observation;
  /// without a seed the generator's stream continues (Gymnasium's reset(seed=None)).
  FamilyStep Reset(std::optional<std::uint64_t> seed);
  /// step(action): 15 frames with the meta-action on the first, then observation, reward, flags (and, in
  /// intersection-v0, vehicles cleared and one spawn attempt).
  FamilyStep Step(int action);

  [[nodiscard]] int NumActions() const { return static_cast<int>(actions_.size()); }
  [[nodiscard]] const FamilyConfig& config() const { return config_; }
  [[nodiscard]] const sim::net::NetWorld& world() const { return *world_; }
  /// For a replay from a recorded state: the world, the generator and the clock as the recording left them.
  [[nodiscard]] sim::net::NetWorld& mutable_world() { return *world_; }
  [[nodiscard]] Pcg64& rng() { return rng_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] int ego_uid() const { return ego_uid_; }
  [[nodiscard]] int next_uid() const { return next_uid_; }
  /// The network of this env (what Reset builds), for a world restored from a recording.
  [[nodiscard]] sim::net::RoadNetwork BuildRoad() const;
  /// Starts an episode on `world` (its vehicles and objects already placed) with `rng`: what Reset does after its
  /// draws. `frames` is the regulated road's frame counter (intersection-v0 counts the warm-up).
  FamilyStep StartFrom(sim::net::NetWorld world, const Pcg64& rng, int ego_uid, int next_uid, long frames);
  /// Called after every simulation frame of Step with the frame's number since reset (1, 2, ...).
  void SetFrameObserver(std::function<void(long)> observer) { frame_observer_ = std::move(observer); }

 private:
  void SetActions();
  void MakeVehicles();
  void MakeMergeVehicles();
  void MakeRoundaboutVehicles();
  void MakeIntersectionVehicles();
  bool SpawnIntersectionVehicle(double longitudinal, double position_deviation, double speed_deviation,
                                double spawn_probability, bool go_straight);
  void ClearIntersectionVehicles();
  void Frame(double dt);
  void EnforceRoadRules();
  struct Pose {
    sim::Vec2 position;
    double heading = 0;
  };
  [[nodiscard]] std::array<Pose, 11> Predict(const sim::net::NetVehicle& v) const;
  [[nodiscard]] bool ConflictPossible(const sim::net::NetVehicle& a, const std::array<Pose, 11>& pa,
                                      const sim::net::NetVehicle& b, const std::array<Pose, 11>& pb) const;
  [[nodiscard]] std::vector<float> Observe();
  [[nodiscard]] std::vector<std::pair<std::string, double>> Rewards(int action) const;
  [[nodiscard]] double Reward(const std::vector<std::pair<std::string, double>>& terms) const;
  [[nodiscard]] bool HasArrived(const sim::net::NetVehicle& v) const;
  [[nodiscard]] bool Terminated() const;
  [[nodiscard]] sim::net::NetVehicle& Ego();
  [[nodiscard]] const sim::net::NetVehicle& Ego() const;
  FamilyStep Result(int action);
  sim::net::NetVehicle& AddVehicle(sim::net::NetVehicle v);

  FamilyConfig config_;
  nlohmann::json dict_;
  std::optional<std::pair<FamilyConfig, nlohmann::json>> pending_;
  std::vector<sim::net::Meta> actions_;
  std::unique_ptr<sim::net::NetWorld> world_;
  Pcg64 rng_{0};
  double time_ = 0;
  long env_frames_ = 0;   // AbstractEnv.steps: frames since reset
  long road_frames_ = 0;  // RegulatedRoad.steps: frames since the road was built (warm-up included)
  int ego_uid_ = 0, next_uid_ = 0;
  std::optional<std::array<std::pair<double, double>, 4>> obs_range_;  // fixed at the first observation
  std::function<void(long)> frame_observer_;
};

}  // namespace sratrl::env::family
