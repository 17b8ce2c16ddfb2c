#include "sratrl/rl/bound.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"
#include "sratrl/env/highway_env.h"
#include "sratrl/rl/guidance.h"

namespace sratrl::rl {
namespace {

ActionProbs Exp(const ActionProbs& logp) {
  ActionProbs p{};
  for (std::size_t a = 0; a < p.size(); ++a) p[a] = std::exp(logp[a]);
  return p;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

enum class Driver { kMix, kTeacher, kStudent };

}  // namespace

BoundResult MeasureBound(FrozenPolicy& student, FrozenPolicy& teacher, const env::EnvConfig& env_config,
                         const BoundOptions& o) {
  env::HighwayEnv e(env_config);
  student.RequireObsDim(e.obs_size(), "the student");
  teacher.RequireObsDim(e.obs_size(), "the teacher");
  BoundResult r;
  r.tau = o.tau;
  r.gamma = o.gamma;
  const auto [lo, hi] = e.reward_range();
  r.r_max = std::max(std::abs(lo), std::abs(hi));
  std::vector<float> obs(static_cast<std::size_t>(e.obs_size()));
  std::vector<double> delta, returns[3];
  double l1_all = 0, l1_teacher = 0;
  std::size_t teacher_states = 0;
  for (const Driver driver : {Driver::kMix, Driver::kTeacher, Driver::kStudent}) {
    for (const std::uint64_t seed : o.seeds) {
      for (int k = 0; k < o.episodes; ++k) {
        const std::uint64_t episode_seed = seed * 1000000ULL + static_cast<std::uint64_t>(k);
        e.Reset(episode_seed, obs.data());
        Pcg64 rng(DeriveSeed(episode_seed, 0xb0d));  // the same action draws for all three drivers
        TakeoverLatch latch;
        double ret = 0, discount = 1;
        env::StepResult s;
        do {
          const ActionProbs ps = Exp(student.LogProbs(obs.data()));
          const ActionProbs pt = Exp(teacher.LogProbs(obs.data()));
          bool by_teacher = driver == Driver::kTeacher;
          if (driver == Driver::kMix) {
            by_teacher = latch.TeacherActs(o.tau);
            double l1 = 0;
            for (std::size_t a = 0; a < ps.size(); ++a) l1 += std::abs(pt[a] - ps[a]);
            l1_all += l1;
            l1_teacher += by_teacher ? l1 : 0.0;
            teacher_states += by_teacher ? 1 : 0;
            delta.push_back(*std::min_element(ps.begin(), ps.end()));
          }
          s = e.Step(SampleAction(by_teacher ? pt : ps, rng), obs.data());
          latch.Observe(s.cost);
          ret += discount * s.reward;
          discount *= o.gamma;
        } while (!s.terminated && !s.truncated);
        returns[static_cast<int>(driver)].push_back(ret);
      }
    }
  }
  r.states = delta.size();
  r.teacher_share = static_cast<double>(teacher_states) / static_cast<double>(r.states);
  r.delta_min = *std::min_element(delta.begin(), delta.end());
  r.delta_q001 = Quantile(delta, 0.001);
  r.delta_q01 = Quantile(delta, 0.01);
  r.delta_q05 = Quantile(delta, 0.05);
  r.omega = l1_all > 0 ? l1_teacher / l1_all : 1.0;
  r.mean_l1 = l1_all / static_cast<double>(r.states);
  r.j_mix = MeanInterval(returns[0]);
  r.j_teacher = MeanInterval(returns[1]);
  r.j_student = MeanInterval(returns[2]);
  std::vector<double> gap(returns[0].size());
  for (std::size_t k = 0; k < gap.size(); ++k) gap[k] = returns[0][k] - returns[1][k];
  r.gap = MeanInterval(gap);
  const double c = std::sqrt(2.0) * (1 - r.omega);
  const double h = 1 / ((1 - o.gamma) * (1 - o.gamma));
  r.bound = c * r.r_max * std::sqrt(-std::log(r.delta_min)) * h;
  r.bound_q01 = c * r.r_max * std::sqrt(-std::log(r.delta_q01)) * h;
  r.lemma_bound = r.r_max * (1 - r.omega) * r.mean_l1 * h;
  // bound(gamma) <= R_max / (1 - gamma)  <=>  1 - gamma >= c sqrt(-log delta).
  r.vacuous_above_gamma = 1 - c * std::sqrt(-std::log(r.delta_min));
  const double steps = e.max_episode_steps();
  r.finite_horizon_bound = c * r.r_max * std::sqrt(-std::log(r.delta_min)) * steps * steps;
  return r;
}

}  // namespace sratrl::rl
