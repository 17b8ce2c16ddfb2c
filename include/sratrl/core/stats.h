// Summary statistics with 95 % confidence intervals, for evaluation tables: a mean with Student's t interval
// (episodes, windows or seeds as the sample), and Wilson's score interval for a ratio (crash or goal counts).
#pragma once

#include <cstddef>
#include <vector>

namespace sratrl {

struct Interval {
  double mean = 0, lo = 0, hi = 0;  // lo = hi = mean for fewer than two samples
  std::size_t n = 0;
};

/// Two-sided 95 % quantile of Student's t with `dof` degrees of freedom (exact to 3 decimals; 1.960 in the limit).
[[nodiscard]] double StudentT95(std::size_t dof);

/// Sample mean +- t_{0.975, n-1} s / sqrt(n), s the sample standard deviation.
[[nodiscard]] Interval MeanInterval(const std::vector<double>& samples);

/// Wilson score interval (z = 1.96) of `successes` out of `n`.
[[nodiscard]] Interval WilsonInterval(std::size_t successes, std::size_t n);

}  // namespace sratrl
