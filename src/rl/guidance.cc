#include "sratrl/rl/guidance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sratrl::rl {

double UpdateThreshold(double tau, double rate, const SratrlConfig& c) {
  return std::clamp(tau + c.kappa * (c.r_star - rate), 0.0, c.tau_max);
}

void InterventionWindow::Push(bool teacher) {
  ++steps_;
  teacher_ += teacher ? 1 : 0;
}

double InterventionWindow::CurrentEpochRate() const {
  return steps_ == 0 ? 0.0 : static_cast<double>(teacher_) / static_cast<double>(steps_);
}

void InterventionWindow::EndEpoch() {
  rates_.push_back(CurrentEpochRate());
  if (static_cast<std::int64_t>(rates_.size()) > epochs_) rates_.pop_front();
  steps_ = teacher_ = 0;
}

double InterventionWindow::Rate() const {
  if (rates_.empty()) return CurrentEpochRate();
  double sum = 0;
  for (const double r : rates_) sum += r;
  return sum / static_cast<double>(rates_.size());
}

std::vector<double> InterventionWindow::State() const {
  std::vector<double> s = {static_cast<double>(steps_), static_cast<double>(teacher_)};
  s.insert(s.end(), rates_.begin(), rates_.end());
  return s;
}

void InterventionWindow::SetState(const std::vector<double>& s) {
  if (s.size() < 2 || static_cast<std::int64_t>(s.size()) - 2 > epochs_) {
    throw std::invalid_argument("InterventionWindow: corrupt state");
  }
  steps_ = static_cast<std::int64_t>(s[0]);
  teacher_ = static_cast<std::int64_t>(s[1]);
  rates_.assign(s.begin() + 2, s.end());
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

}  // namespace sratrl::rl
