#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "shared/rng.h"

using namespace ember::gpu;

// Chi-square test of rng_next over 64 equal bins, 1e6 draws along the
// dimension axis and across pixels: the counter-based hash is uniform.
TEST(Rng, UniformAcrossDimensionsAndPixels) {
  const int bins = 64, n = 1 << 20;
  std::vector<double> count(bins, 0.0);
  for (int i = 0; i < n; ++i) {
    Rng r = rng_make(uint32_t(i / 16), 7u, 1u, uint32_t(i % 16));
    float u = rng_next(r);
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    count[size_t(u * bins)] += 1;
  }
  double chi2 = 0, e = double(n) / bins;
  for (double c : count) chi2 += (c - e) * (c - e) / e;
  // 63 degrees of freedom: P(chi2 > 120) < 1e-5.
  EXPECT_LT(chi2, 120.0);
}

TEST(Rng, KeyedByEveryComponent) {
  Rng a = rng_make(1, 2, 3, 4);
  float base = rng_next(a);
  for (int k = 0; k < 4; ++k) {
    uvec4 key(1, 2, 3, 4);
    key[k] += 1;
    Rng b = rng_make(key.x, key.y, key.z, key.w);
    EXPECT_NE(rng_next(b), base) << "component " << k;
  }
}
