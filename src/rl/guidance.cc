#include "sratrl/rl/guidance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sratrl::rl {

double UpdateThreshold(double tau, double rate, const SratrlConfig& c) {
  return std::clamp(tau + c.kappa * (c.r_star - rate), 0.0, c.tau_max);
}

void InterventionWindow::Push(bool teacher) {
  flags_.push_back(teacher);
  teacher_ += teacher ? 1 : 0;
  if (static_cast<std::int64_t>(flags_.size()) > capacity_) {
    teacher_ -= flags_.front() ? 1 : 0;
    flags_.pop_front();
  }
}

double InterventionWindow::Rate() const {
  return flags_.empty() ? 0.0 : static_cast<double>(teacher_) / static_cast<double>(flags_.size());
}

std::vector<double> InterventionWindow::State() const { return {flags_.begin(), flags_.end()}; }

void InterventionWindow::SetState(const std::vector<double>& state) {
  flags_.clear();
  teacher_ = 0;
  for (const double f : state) Push(f != 0.0);
}

int SampleAction(const ActionProbs& p, Pcg64& rng) {
  double total = 0;
  for (const double v : p) total += v;
  const double u = rng.NextDouble() * total;
  double acc = 0;
  for (int a = 0; a < kActions; ++a) {
    acc += p[static_cast<std::size_t>(a)];
    if (u < acc) return a;
  }
  // Rounding can leave u at the very top: the last action with mass.
  for (int a = kActions - 1; a >= 0; --a) {
    if (p[static_cast<std::size_t>(a)] > 0) return a;
  }
  return 0;
}

int Argmax(const ActionProbs& p) {
  return static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
}

EgpoDecision EgpoDecide(int proposal, const ActionProbs& teacher, bool& flagged_prev, const EgpoConfig& c,
                        Pcg64& rng) {
  const bool flagged = teacher[static_cast<std::size_t>(proposal)] < c.epsilon;
  EgpoDecision d;
  d.takeover_start = flagged && !flagged_prev;
  d.takeover = c.one_step_delay ? flagged && flagged_prev : flagged;
  flagged_prev = flagged;
  if (!d.takeover) {
    d.action = proposal;
    return d;
  }
  ActionProbs masked = teacher;
  for (double& v : masked) v = v >= c.epsilon ? v : 0.0;  // non-empty: max p_T >= 1/5 > epsilon
  d.action = SampleAction(masked, rng);
  return d;
}

void TakeoverPid::EpisodeEnd(double takeover_cost) {
  recent_.push_back(takeover_cost);
  if (static_cast<std::int64_t>(recent_.size()) > c_.window_episodes) recent_.pop_front();
  double mean = 0;
  for (const double v : recent_) mean += v;
  mean /= static_cast<double>(recent_.size());
  const double error = mean - c_.takeover_limit;
  integral_ += error;
  const double derivative = error - previous_error_;
  previous_error_ = error;
  const double x = c_.kp * error + c_.ki * integral_ + c_.kd * derivative;
  lambda_ = x > 30 ? x : std::log1p(std::exp(x));  // softplus
}

std::vector<double> TakeoverPid::State() const {
  std::vector<double> s = {integral_, previous_error_, lambda_};
  s.insert(s.end(), recent_.begin(), recent_.end());
  return s;
}

void TakeoverPid::SetState(const std::vector<double>& s) {
  if (s.size() < 3) throw std::invalid_argument("TakeoverPid: corrupt state");
  integral_ = s[0];
  previous_error_ = s[1];
  lambda_ = s[2];
  recent_.assign(s.begin() + 3, s.end());
}

}  // namespace sratrl::rl
