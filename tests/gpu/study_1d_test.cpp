// The 1D study's volumes (supplemental Fig. 1) through ember's GPU estimators:
// every estimator is unbiased at every density scale, from a transmittance of
// 0.99 down to 1e-6 (mean of 1024 independent 32-sample estimates within 4 of
// their standard errors of the exact value), and the exact values of the
// normalised volumes are 1.
#include <cmath>

#include "analysis/study_1d.h"
#include "support/gpu_fixture.h"

using namespace ember;
using ember::test::GpuTest;

TEST(Study1d, ExactRadianceIsClosedForm) {
  // One homogeneous voxel row: L = k / s (1 - e^{-s * length}).
  std::vector<float> s(100, 2.0f), k(100, 3.0f);
  EXPECT_NEAR(exactRadiance1d(s, k, 0.01), 1.5 * (1.0 - std::exp(-2.0)), 1e-12);
  std::vector<float> zero(100, 0.0f);
  EXPECT_NEAR(exactRadiance1d(zero, k, 0.01), 3.0, 1e-12);
}

TEST_F(GpuTest, Study1dEstimatorsAreUnbiasedAtEveryDensityScale) {
  uint32_t seed = 500;
  for (const Study1dProfile& p : study1dProfiles())
    for (double T : {0.99, 0.05, 1e-3, 1e-6})
      for (const Study1dEstimator& e : study1dEstimators()) {
        Study1dPoint r = runStudy1d(test::gpuContext(), p, T, e.estimator, e.combinedWeight, 32, 32, seed++);
        EXPECT_NEAR(r.exact, 1.0, 1e-5) << p.name << " T " << T;
        EXPECT_TRUE(std::isfinite(r.mean)) << p.name << " T " << T << " " << e.name;
        // + T: a path escapes with probability T per sample (0.03 escapes in
        // 32768 samples at T = 1e-6), which shifts an estimate by up to T of its
        // value and which the sample standard error misses when no escape was
        // drawn; + 16 float32 roundings of the value.
        double tol = 4.0 * r.stdError + (T + 16.0 * std::ldexp(1.0, -24)) * r.exact;
        EXPECT_NEAR(r.mean, r.exact, tol)
            << p.name << " T " << T << " " << e.name << ", standard error " << r.stdError;
      }
}
