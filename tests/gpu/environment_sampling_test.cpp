// Environment map sampling on the GPU: directions drawn by environment_sample
// follow the texel probabilities (chi-square), the density it reports equals
// environment_pdf and the host's, environment_pdf integrates to 1 over the
// sphere, and the GPU's lookups match the host's mapping under a rotation.
#include <cmath>
#include <random>
#include <vector>

#include "support/chi_square.h"
#include "support/gpu_fixture.h"
#include "support/probe.h"
#include "support/sky_map.h"
#include "shared/environment_mapping.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr uint32_t kWidth = test::kSkyWidth, kHeight = test::kSkyHeight;
using test::skyMap;

std::vector<gpu::PathState> probe(const EnvironmentLight& env, uint32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<gpu::PathState> paths(n);
  for (auto& p : paths) {
    float z = 1.0f - 2.0f * u(rng), phi = 2.0f * float(M_PI) * u(rng), s = std::sqrt(std::max(0.0f, 1.0f - z * z));
    p.direction = {s * std::cos(phi), s * std::sin(phi), z};
  }
  gpu::FrameConstants fc{};
  fc.seed = seed;
  test::runProbe("environment_probe", fc, nullptr, &env, paths);
  return paths;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-4 * std::max(std::abs(a), std::abs(b)); }

}  // namespace

TEST_F(GpuTest, EnvironmentSamplesFollowTexelProbabilities) {
  auto env = skyMap();
  const uint32_t n = 1 << 18;
  auto paths = probe(*env, n, 17);
  std::vector<double> observed(kWidth * kHeight, 0.0);
  uint32_t pdfMismatch = 0;
  for (auto& p : paths) {
    glm::vec3 w = p.origin;
    ASSERT_NEAR(glm::length(w), 1.0f, 1e-4f);
    glm::uvec2 t = gpu::latlong_texel(glm::transpose(env->worldFromEnv) * w, glm::uvec2(kWidth, kHeight));
    observed[t.y * kWidth + t.x] += 1;
    // The reported density, environment_pdf and the host's agree (but on texel
    // edges, where float rounding may pick the neighbour).
    if (!close(p.radiance.x, env->pdf(w)) || !close(p.radiance.x, p.radiance.y)) ++pdfMismatch;
  }
  EXPECT_LT(pdfMismatch, n / 1000) << "samples whose densities disagree";
  std::vector<double> expected(kWidth * kHeight);
  for (uint32_t y = 0; y < kHeight; ++y)
    for (uint32_t x = 0; x < kWidth; ++x) {
      expected[y * kWidth + x] = env->texelProbability(x, y) * n;
      if (y == test::kSkyBlackRow) {
        EXPECT_EQ(observed[y * kWidth + x], 0.0) << "drew a black texel";
      }
    }
  test::ChiSquare c = test::chiSquare(observed, expected);
  EXPECT_TRUE(c.passes()) << c.statistic << " against " << c.limit << " at " << c.degreesOfFreedom << " degrees of freedom";
}

// Monte Carlo over uniform directions: the mean of 4 pi p(w) must lie within 4
// standard errors of 1; lookups of the same directions match the host.
TEST_F(GpuTest, EnvironmentPdfIntegratesToOneAndLookupsMatchTheHost) {
  auto env = skyMap();
  const uint32_t n = 1 << 18;
  auto paths = probe(*env, n, 23);
  double sum = 0, sq = 0;
  uint32_t mismatch = 0;
  for (auto& p : paths) {
    double f = 4.0 * M_PI * p.radiance.z;
    sum += f;
    sq += f * f;
    glm::vec3 host = env->radiance(p.direction);
    if (!close(p.radiance.z, env->pdf(p.direction)) || !close(p.throughput.x, host.x) || !close(p.throughput.z, host.z))
      ++mismatch;
  }
  double mean = sum / n, se = std::sqrt((sq / n - mean * mean) / (n - 1));
  EXPECT_NEAR(mean, 1.0, 4.0 * se) << "standard error " << se;
  EXPECT_LT(mismatch, n / 1000) << "directions whose GPU lookups differ from the host's";
}
