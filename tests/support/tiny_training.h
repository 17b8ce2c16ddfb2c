// The tiny training run of the rl tests: 100-step epochs, 5 gradient steps every 25 env steps from step 50, batch
// 16, 16x16 networks, one evaluation episode (a run of a few hundred steps takes a fraction of a second); and their
// tiny SAC-Lag configuration.
#pragma once

#include <cstdint>
#include <string>

#include "sratrl/rl/trainer.h"

namespace sratrl::testing {

inline rl::TrainConfig TinyTraining(std::int64_t total, std::uint64_t seed, Method method = Method::kSacLag,
                                    std::string teacher = "") {
  rl::TrainConfig c;
  c.method = method;
  c.teacher = std::move(teacher);
  c.total_steps = total;
  c.epoch_steps = 100;
  c.update_every = 25;
  c.updates_per_phase = 5;
  c.update_after = 50;
  c.batch = 16;
  c.eval_episodes = 1;
  c.buffer_capacity = 1000;
  c.seed = seed;
  c.sac.hidden = {16, 16};
  return c;
}

// The tiny SAC-Lag of the update-rule tests: 32x32 networks, fast learning rates, bootstrapped discounted cost
// targets (the hand-derived targets of those tests are these).
inline rl::SacLagConfig TinySacLagConfig(std::int64_t obs_dim) {
  rl::SacLagConfig c;
  c.obs_dim = obs_dim;
  c.hidden = {32, 32};
  c.lr_actor = c.lr_critic = c.lr_cost_critic = 3e-3;
  c.episodic_cost = false;
  return c;
}

}  // namespace sratrl::testing
