// The camera's sub-pixel positions (shared/pixel_sequence.h): a (0,2)-sequence
// before and after Owen scrambling, and uniform over pixels (so the jittered
// estimate stays unbiased).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "shared/pixel_sequence.h"

using namespace ember::gpu;

namespace {

// Whether points [0, 2^m) put exactly one point in every elementary interval
// of area 2^-m: 2^a x 2^b cells with a + b = m.
bool isZeroTwoNet(const std::vector<glm::vec2>& pts, int m) {
  for (int a = 0; a <= m; ++a) {
    const int b = m - a;
    std::set<long> seen;
    for (const glm::vec2& p : pts) {
      const long cx = long(std::floor(double(p.x) * double(1L << a))), cy = long(std::floor(double(p.y) * double(1L << b)));
      if (!seen.insert(cx * (1L << b) + cy).second) return false;
    }
  }
  return true;
}

}  // namespace

TEST(PixelSequence, EveryPowerOfTwoPrefixIsStratified) {
  for (uint32_t pixel : {0u, 1u, 77u, 65535u}) {
    for (int m = 0; m <= 10; ++m) {
      std::vector<glm::vec2> pts;
      for (uint32_t i = 0; i < (1u << m); ++i) pts.push_back(pixel_sample_position(pixel, i, 1u));
      EXPECT_TRUE(isZeroTwoNet(pts, m)) << "pixel " << pixel << ", 2^" << m << " points";
    }
  }
  // Negative control: independent uniform points are not a net at 2^6.
  std::vector<glm::vec2> random;
  Rng r = rng_make(5u, 0u, 1u, 0u);
  for (int i = 0; i < 64; ++i) random.push_back({rng_next(r), rng_next(r)});
  EXPECT_FALSE(isZeroTwoNet(random, 6));
}

TEST(PixelSequence, PointsAreUniformOverPixelsAndSeeds) {
  // Sample 5 of 2^16 pixels: mean 1/2 and variance 1/12 per axis within 4 standard errors,
  // and 16 bins per axis pass chi-square.
  const int n = 1 << 16, bins = 16;
  for (uint32_t seed : {1u, 2u}) {
    double sum[2] = {0, 0}, sq[2] = {0, 0};
    std::vector<double> count(2 * bins, 0.0);
    for (int i = 0; i < n; ++i) {
      glm::vec2 p = pixel_sample_position(uint32_t(i), 5u, seed);
      for (int a = 0; a < 2; ++a) {
        ASSERT_GE(p[a], 0.0f);
        ASSERT_LT(p[a], 1.0f);
        sum[a] += p[a];
        sq[a] += double(p[a]) * p[a];
        count[size_t(a * bins + int(p[a] * bins))] += 1;
      }
    }
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(sum[a] / n, 0.5, 4.0 * std::sqrt(1.0 / 12.0 / n)) << "axis " << a;
      // Var of u^2 for uniform u: 1/5 - 1/9.
      EXPECT_NEAR(sq[a] / n, 1.0 / 3.0, 4.0 * std::sqrt((1.0 / 5.0 - 1.0 / 9.0) / n)) << "axis " << a;
      double chi2 = 0, e = double(n) / bins;
      for (int b = 0; b < bins; ++b) chi2 += (count[size_t(a * bins + b)] - e) * (count[size_t(a * bins + b)] - e) / e;
      EXPECT_LT(chi2, 45.0) << "15 degrees of freedom: P(chi2 > 45) < 1e-4";
    }
  }
  // Different seeds and pixels give different points.
  EXPECT_NE(pixel_sample_position(3u, 0u, 1u).x, pixel_sample_position(3u, 0u, 2u).x);
  EXPECT_NE(pixel_sample_position(3u, 0u, 1u).x, pixel_sample_position(4u, 0u, 1u).x);
}
