// highway-env's small numeric helpers (utils.py), with Python's semantics.
#pragma once

#include <cmath>
#include <numbers>

namespace sratrl::sim {

/// libm's pow, called out of line so the compiler cannot replace pow(x, 2.0) by x * x (they differ in rare cases).
[[nodiscard]] double LibmPow(double x, double y);

/// x if |x| > eps, else +eps (x >= 0) or -eps.
[[nodiscard]] inline double NotZero(double x, double eps = 1e-2) {
  if (std::abs(x) > eps) return x;
  return x >= 0 ? eps : -eps;
}

/// Python's floor modulo (result has the sign of the divisor).
[[nodiscard]] inline double FloorMod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0 && ((m < 0) != (b < 0))) m += b;
  return m;
}

/// ((x + pi) % 2pi) - pi with floor modulo.
[[nodiscard]] inline double WrapToPi(double x) {
  const double t = x + std::numbers::pi;
  // fmod is the identity on [0, 2pi), where nearly every argument falls.
  const double m = (t >= 0 && t < 2 * std::numbers::pi) ? t : FloorMod(t, 2 * std::numbers::pi);
  return m - std::numbers::pi;
}

/// Linear map of v from [x0, x1] to [y0, y1], evaluated in highway-env's order.
[[nodiscard]] inline double Lmap(double v, double x0, double x1, double y0, double y1) {
  return y0 + ((v - x0) * (y1 - y0)) / (x1 - x0);
}

/// NumPy's clip (min then max).
[[nodiscard]] inline double Clip(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

}  // namespace sratrl::sim
