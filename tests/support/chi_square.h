// Pearson's chi-square test of observed counts against expected ones, for the
// sampling tests: cells expecting fewer than 5 draws are pooled into one, and
// the statistic is compared to the upper quantile at alpha = 1e-4 of the
// chi-square distribution (Wilson-Hilferty approximation, z = 3.719).
#pragma once
#include <cmath>
#include <vector>

namespace ember::test {

struct ChiSquare {
  double statistic = 0, limit = 0;
  int degreesOfFreedom = 0;
  bool passes() const { return statistic < limit; }
};

inline ChiSquare chiSquare(const std::vector<double>& observed, const std::vector<double>& expected) {
  ChiSquare r;
  double pooledE = 0, pooledO = 0;
  int cells = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] < 5) {
      pooledE += expected[i];
      pooledO += observed[i];
      continue;
    }
    r.statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++cells;
  }
  if (pooledE > 0) {
    r.statistic += (pooledO - pooledE) * (pooledO - pooledE) / pooledE;
    ++cells;
  }
  r.degreesOfFreedom = cells - 1;
  double k = r.degreesOfFreedom;
  r.limit = k * std::pow(1.0 - 2.0 / (9.0 * k) + 3.719 * std::sqrt(2.0 / (9.0 * k)), 3.0);
  return r;
}

}  // namespace ember::test
