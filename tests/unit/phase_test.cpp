#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "shared/sampling.h"

using namespace ember::gpu;

namespace {

// Probability of cos(theta) <= x under HG, in closed form.
double hgCdf(double x, double g) {
  if (g == 0.0) return 0.5 * (x + 1.0);
  return (1.0 - g * g) / (2.0 * g) * (1.0 / std::sqrt(1.0 + g * g - 2.0 * g * x) - 1.0 / (1.0 + g));
}

// Integral of 2 pi hg_eval over [-1, 1] by composite Simpson (20000 intervals:
// quadrature error far below float32 evaluation error of hg_eval).
double hgIntegral(float g) {
  const int n = 20000;
  double h = 2.0 / n, s = 0;
  for (int i = 0; i <= n; ++i) {
    double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * 2.0 * M_PI * hg_eval(float(-1.0 + i * h), g);
  }
  return s * h / 3.0;
}

}  // namespace

// Chi-square test of hg_sample_cos against the HG distribution (closed-form CDF): 1e6 samples, 41 bins in
// cos(theta), bins with expected count < 5 pooled, Sidak-corrected over the
// four g values at overall significance 1e-3.
TEST(HenyeyGreenstein, SamplingMatchesDensity) {
  const int bins = 41, n = 1000000;
  for (float g : {-0.7f, 0.0f, 0.3f, 0.9f}) {
    std::vector<double> observed(bins, 0.0), expected(bins, 0.0);
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < n; ++i) {
      float c = hg_sample_cos(g, u(rng));
      observed[size_t(std::min(bins - 1, int((c + 1.0f) * 0.5f * bins)))] += 1;
    }
    for (int b = 0; b < bins; ++b)
      expected[size_t(b)] = n * (hgCdf(-1.0 + 2.0 * (b + 1) / bins, g) - hgCdf(-1.0 + 2.0 * b / bins, g));
    // hg_eval is float32; near the forward peak 1 + g^2 - 2 g cos cancels
    // (measured relative error 1.2e-6 at g = 0.9): allow 16 ulps of 1.
    EXPECT_NEAR(hgIntegral(g), 1.0, 16.0 * std::ldexp(1.0, -23)) << "hg_eval must integrate to 1, g = " << g;
    double chi2 = 0, pooledObs = 0, pooledExp = 0;
    int dof = -1;
    for (int b = 0; b < bins; ++b) {
      if (expected[size_t(b)] < 5) {
        pooledObs += observed[size_t(b)];
        pooledExp += expected[size_t(b)];
        continue;
      }
      chi2 += std::pow(observed[size_t(b)] - expected[size_t(b)], 2) / expected[size_t(b)];
      ++dof;
    }
    if (pooledExp > 0) {
      chi2 += std::pow(pooledObs - pooledExp, 2) / pooledExp;
      ++dof;
    }
    // Wilson-Hilferty upper quantile of chi-square at alpha = 1 - (1 - 1e-3)^(1/4).
    double alpha = 1.0 - std::pow(1.0 - 1e-3, 0.25);
    double zq = 3.48;  // standard normal upper quantile at alpha = 2.5e-4
    ASSERT_NEAR(0.5 * std::erfc(zq / std::sqrt(2.0)), alpha, 2e-5);
    double k = dof;
    double limit = k * std::pow(1.0 - 2.0 / (9.0 * k) + zq * std::sqrt(2.0 / (9.0 * k)), 3.0);
    EXPECT_LT(chi2, limit) << "g = " << g << ", dof " << dof;
  }
}

// Small |g| (issue 11): sampled isotropically below 1e-3 but evaluated as HG(g),
// the estimate was biased by up to 3|g|. The sampler must invert the HG CDF for
// every g: its stratified mean cosine is g (error O(1/n^2) plus float rounding),
// and the CDF at each sampled cosine returns the uniform it came from.
template <class Sampler>
bool meanCosineAndInverseHold(Sampler sample, float g) {
  const int n = 1 << 20;
  double mean = 0, worst = 0;
  for (int i = 0; i < n; ++i) {
    float u = (float(i) + 0.5f) / float(n);
    float c = sample(g, u);
    mean += c;
    worst = std::max(worst, std::fabs(hgCdf(c, g) - double(u)));
  }
  mean /= n;
  return std::fabs(mean - g) < 2e-7 && worst < 4e-7;
}

TEST(HenyeyGreenstein, SmallAsymmetryIsSampledAsHenyeyGreenstein) {
  for (float g : {1e-6f, -1e-5f, 2e-4f, 5e-4f, -9e-4f, 1e-3f, 0.02f})
    EXPECT_TRUE(meanCosineAndInverseHold(hg_sample_cos, g)) << "g = " << g;
  // Negative control: the isotropic shortcut below 1e-3 misses the mean cosine g.
  auto shortcut = [](float g, float u) { return std::fabs(g) < 1e-3f ? 1.0f - 2.0f * u : hg_sample_cos(g, u); };
  EXPECT_FALSE(meanCosineAndInverseHold(shortcut, 5e-4f));
}

// Large |g|: the sampled cosine against the inversion in double (the small-g form
// lost 2e-3 there at g = 0.99 to cancellation near s = -1/g).
TEST(HenyeyGreenstein, StrongAsymmetryIsSampledAccurately) {
  for (double g : {-0.99, -0.7, -0.5, 0.3, 0.49, 0.5, 0.8, 0.95, 0.99}) {
    double worst = 0;
    for (int i = 0; i < 100000; ++i) {
      const float uf = float((i + 0.5) / 100000.0), gf = float(g);
      const double u = uf, gd = gf;  // the inputs the float sampler sees
      double r = (1.0 - gd * gd) / (1.0 - gd + 2.0 * gd * u);
      double exact = std::clamp((1.0 + gd * gd - r * r) / (2.0 * gd), -1.0, 1.0);
      worst = std::max(worst, std::fabs(double(hg_sample_cos(gf, uf)) - exact));
    }
    EXPECT_LT(worst, 2e-5) << "g = " << g;
  }
}

TEST(HenyeyGreenstein, DirectionAroundKeepsTheCosine) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    vec3 w = glm::normalize(vec3(u(rng), u(rng), u(rng)));
    if (i == 0) w = vec3(0, 0, -1);
    if (i == 1) w = vec3(0, 0, 1);
    float c = u(rng);
    vec3 d = direction_around(w, c, 0.5f * (u(rng) + 1.0f));
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(d, w), c, 2e-5f);
  }
}
