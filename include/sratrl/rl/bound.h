// Theorem 1 of the paper, measured (`sratrl bound`): |J(pi_mix) - J(pi_T)| <= sqrt(2) (1 - omega) R_max
// sqrt(-log delta) / (1 - gamma)^2, with pi_mix the student under SRATRL's takeover latch at a threshold tau, omega
// the effective intervention coefficient E||T(s)(pi_T - pi_S)||_1 / E||pi_T - pi_S||_1 and delta the student's
// smallest action probability, both over the states pi_mix visits. Every quantity is estimated on the same
// evaluation episodes (stochastic policies, as the theorem's): the bound's inputs, the measured returns with
// intervals, the bound over the measured gap, and the discount below which the bound is no longer vacuous.
#pragma once

#include <cstdint>
#include <vector>

#include "sratrl/core/stats.h"
#include "sratrl/env/config.h"
#include "sratrl/rl/policy_io.h"

namespace sratrl::rl {

struct BoundOptions {
  int episodes = 100;                     // per seed
  std::vector<std::uint64_t> seeds = {0};  // episode k of seed s: env seed s * 1e6 + k (as eval)
  double tau = 0;                          // the latch's threshold (the run's final one)
  double gamma = 0.99;                     // the run's discount
};

struct BoundResult {
  double tau = 0, gamma = 0, r_max = 0;
  std::size_t states = 0;         // visited by pi_mix
  double teacher_share = 0;       // fraction of those states with T(s) = 1
  double delta_min = 0;           // min over visited states of min_a pi_S(a|s)
  double delta_q001 = 0, delta_q01 = 0, delta_q05 = 0;  // its 0.1 %, 1 %, 5 % quantiles
  double omega = 0;
  double mean_l1 = 0;             // E ||pi_T - pi_S||_1 over the visited states
  Interval j_mix, j_teacher, j_student;  // discounted returns (gamma) per episode
  Interval gap;                          // J(pi_mix) - J(pi_T), per episode pair (same env seed)
  double bound = 0;                      // with delta_min
  double bound_q01 = 0;                  // with the 1 % quantile of delta (a bound for 99 % of the states' delta)
  double lemma_bound = 0;  // the step before Pinsker: R_max (1 - omega) E||pi_T - pi_S||_1 / (1 - gamma)^2
  double vacuous_above_gamma = 0;  // the bound exceeds the trivial R_max / (1 - gamma) for every gamma above this
                                   // (<= 0: for every gamma)
  double finite_horizon_bound = 0;  // the same with (1 - gamma)^-2 replaced by H^2, H the episode's steps
};

/// InputError when the two policies' observation widths differ from the env's.
[[nodiscard]] BoundResult MeasureBound(FrozenPolicy& student, FrozenPolicy& teacher, const env::EnvConfig& env,
                                       const BoundOptions& options);

}  // namespace sratrl::rl
