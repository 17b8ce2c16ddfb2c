#include "sratrl/rl/lagrange.h"

#include <algorithm>
#include <cmath>

#include "sratrl/core/check.h"

namespace sratrl::rl {
namespace {

double Softplus(double x) { return x > 30 ? x : std::log1p(std::exp(x)); }
double Sigmoid(double x) { return 1 / (1 + std::exp(-x)); }

void CheckSize(const std::vector<double>& s, std::size_t n, const char* what) {
  if (s.size() != n) throw InputError(std::string("corrupt checkpoint: ") + what + " multiplier state");
}

// Adam on the dual variable x, in one of two parameterisations:
//   softplus (WCSAC):  beta = softplus(x), L = beta (limit - J), dL/dx = sigmoid(x) (limit - J);
//   projected (OmniSafe): lambda = x >= 0, L = -x (J - limit), then x is projected onto [min_value, max_value].
// Either way x rises while J > limit; one step moves x by at most max_step.
class AdamDual final : public LagrangeMultiplier {
 public:
  AdamDual(const LagrangeConfig& c, bool softplus)
      : LagrangeMultiplier(c),
        softplus_(softplus),
        x_min_(softplus ? (c.min_value > 0 ? std::log(std::expm1(c.min_value)) : -kInf) : c.min_value),
        x_(std::max(c.init, x_min_)) {
    adam_ = {c.lr, c.adam_eps};
  }
  [[nodiscard]] double value() const override { return softplus_ ? Softplus(x_) : x_; }
  void Update(double j) override {
    if (std::isnan(j)) return;
    const double grad = softplus_ ? Sigmoid(x_) * (config_.limit - j) : -(j - config_.limit);
    x_ += std::clamp(adam_.Step(grad), -config_.max_step, config_.max_step);
    x_ = std::clamp(x_, x_min_, softplus_ ? kInf : config_.max_value);
  }
  [[nodiscard]] std::vector<double> State() const override {
    return {x_, adam_.m, adam_.v, static_cast<double>(adam_.t)};
  }
  void SetState(const std::vector<double>& s) override {
    CheckSize(s, 4, softplus_ ? "softplus_adam" : "projected_adam");
    x_ = s[0];
    adam_.m = s[1];
    adam_.v = s[2];
    adam_.t = static_cast<std::int64_t>(s[3]);
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  bool softplus_;
  double x_min_;  // floor of the dual variable: softplus^-1(min_value), or min_value itself
  double x_;
  ScalarAdam adam_;
};

// OmniSafe PIDLagrangian.pid_update (spec §3.7): integral with anti-windup at 0, EMA'd P term, derivative of the
// EMA'd cost against d_delay updates ago (increases only), lambda clipped to [0, max_value].
class Pid final : public LagrangeMultiplier {
 public:
  explicit Pid(const LagrangeConfig& c) : LagrangeMultiplier(c), integral_(c.init), lambda_(c.init), history_{0.0} {}
  [[nodiscard]] double value() const override { return lambda_; }
  void Update(double j) override {
    if (std::isnan(j)) return;
    const LagrangeConfig& c = config_;
    const double e = j - c.limit;
    integral_ = std::max(0.0, integral_ + c.ki * e);
    proportional_ = c.ema_p * proportional_ + (1 - c.ema_p) * e;
    cost_ema_ = c.ema_d * cost_ema_ + (1 - c.ema_d) * j;
    const double derivative = std::max(0.0, cost_ema_ - history_.front());
    lambda_ = std::min(std::max(0.0, c.kp * proportional_ + integral_ + c.kd * derivative), c.max_value);
    history_.push_back(cost_ema_);
    if (static_cast<std::int64_t>(history_.size()) > c.d_delay) history_.pop_front();
  }
  [[nodiscard]] std::vector<double> State() const override {
    std::vector<double> s = {integral_, proportional_, cost_ema_, lambda_};
    s.insert(s.end(), history_.begin(), history_.end());
    return s;
  }
  void SetState(const std::vector<double>& s) override {
    if (s.size() < 5) throw InputError("corrupt checkpoint: pid multiplier state");
    integral_ = s[0];
    proportional_ = s[1];
    cost_ema_ = s[2];
    lambda_ = s[3];
    history_.assign(s.begin() + 4, s.end());
  }

 private:
  double integral_, proportional_ = 0, cost_ema_ = 0, lambda_;
  std::deque<double> history_;
};

// EGPO's code: lambda = softplus(kp e + ki I + kd (e - e_prev)), I unbounded (no anti-windup).
class SoftplusPid final : public LagrangeMultiplier {
 public:
  explicit SoftplusPid(const LagrangeConfig& c) : LagrangeMultiplier(c), lambda_(c.init) {}
  [[nodiscard]] double value() const override { return lambda_; }
  void Update(double j) override {
    if (std::isnan(j)) return;
    const double error = j - config_.limit;
    integral_ += error;
    const double derivative = error - previous_error_;
    previous_error_ = error;
    lambda_ = Softplus(config_.kp * error + config_.ki * integral_ + config_.kd * derivative);
  }
  [[nodiscard]] std::vector<double> State() const override { return {integral_, previous_error_, lambda_}; }
  void SetState(const std::vector<double>& s) override {
    CheckSize(s, 3, "softplus_pid");
    integral_ = s[0];
    previous_error_ = s[1];
    lambda_ = s[2];
  }

 private:
  double integral_ = 0, previous_error_ = 0, lambda_;
};

}  // namespace

double ScalarAdam::Step(double g) {
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999;
  ++t;
  m = kBeta1 * m + (1 - kBeta1) * g;
  v = kBeta2 * v + (1 - kBeta2) * g * g;
  const double bias1 = 1 - std::pow(kBeta1, static_cast<double>(t));
  const double bias2 = 1 - std::pow(kBeta2, static_cast<double>(t));
  const double denom = std::sqrt(v) / std::sqrt(bias2) + eps;
  return -(lr / bias1) * m / denom;
}

void RecentMean::Push(double v) {
  values_.push_back(v);
  if (static_cast<std::int64_t>(values_.size()) > capacity_) values_.pop_front();
}

double RecentMean::Mean() const {
  if (values_.empty()) return std::nan("");
  double s = 0;
  for (const double v : values_) s += v;
  return s / static_cast<double>(values_.size());
}

void RecentMean::SetState(const std::vector<double>& s) {
  if (static_cast<std::int64_t>(s.size()) > capacity_) throw InputError("corrupt checkpoint: episode window");
  values_.assign(s.begin(), s.end());
}

std::unique_ptr<LagrangeMultiplier> MakeLagrangeMultiplier(const LagrangeConfig& c) {
  switch (c.rule) {
    case LagrangeRule::kSoftplusAdam:
      return std::make_unique<AdamDual>(c, true);
    case LagrangeRule::kProjectedAdam:
      return std::make_unique<AdamDual>(c, false);
    case LagrangeRule::kPid:
      return std::make_unique<Pid>(c);
    case LagrangeRule::kSoftplusPid:
      return std::make_unique<SoftplusPid>(c);
  }
  throw InputError("unknown Lagrange rule");
}

LagrangeRule ParseLagrangeRule(const std::string& name) {
  for (const LagrangeRule r :
       {LagrangeRule::kSoftplusAdam, LagrangeRule::kProjectedAdam, LagrangeRule::kPid, LagrangeRule::kSoftplusPid}) {
    if (LagrangeRuleName(r) == name) return r;
  }
  throw InputError("unknown Lagrange rule '" + name + "' (softplus_adam, projected_adam, pid or softplus_pid)");
}

std::string LagrangeRuleName(LagrangeRule rule) {
  switch (rule) {
    case LagrangeRule::kSoftplusAdam:
      return "softplus_adam";
    case LagrangeRule::kProjectedAdam:
      return "projected_adam";
    case LagrangeRule::kPid:
      return "pid";
    case LagrangeRule::kSoftplusPid:
      return "softplus_pid";
  }
  return "?";
}

}  // namespace sratrl::rl
