#include "sratrl/core/stats.h"

#include <array>
#include <cmath>

namespace sratrl {

double StudentT95(std::size_t dof) {
  static constexpr std::array<double, 30> kT = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                                2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                                2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof == 0) return 0;
  if (dof <= kT.size()) return kT[dof - 1];
  if (dof <= 40) return 2.021;
  if (dof <= 60) return 2.000;
  if (dof <= 120) return 1.980;
  return 1.960;
}

Interval MeanInterval(const std::vector<double>& v) {
  Interval r;
  r.n = v.size();
  if (v.empty()) return r;
  for (const double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  r.lo = r.hi = r.mean;
  if (v.size() < 2) return r;
  double ss = 0;
  for (const double x : v) ss += (x - r.mean) * (x - r.mean);
  const double half = StudentT95(v.size() - 1) * std::sqrt(ss / static_cast<double>(v.size() - 1)) /
                      std::sqrt(static_cast<double>(v.size()));
  r.lo = r.mean - half;
  r.hi = r.mean + half;
  return r;
}

Interval WilsonInterval(std::size_t successes, std::size_t n) {
  Interval r;
  r.n = n;
  if (n == 0) return r;
  const double z = 1.96, nn = static_cast<double>(n), p = static_cast<double>(successes) / nn;
  const double centre = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  r.mean = p;
  r.lo = centre - half;
  r.hi = centre + half;
  return r;
}

}  // namespace sratrl
