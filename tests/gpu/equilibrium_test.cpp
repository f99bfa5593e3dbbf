// Equilibrium (estimators.md, "What tests can check"): inside a very large
// homogeneous medium with k_e = sigma_a * Le, radiance is Le at any albedo.
// With at most D scattering events per path the exact value is
// Le (1 - albedo^(D+1)) (emission of D+1 segments, each weighted by albedo^k).
// pt and fnee: point-sampled NEE inside emitting, scattering medium has
// infinite variance (its 1/r^2 near the vertex), and in a medium this large its
// samples almost never land near the vertex, so a 4-sigma test of it here
// cannot be trusted; NEE is checked in technique_agreement_test.cpp. FNEE has
// no 1/r^2: it divides by p_e(w), which is bounded below inside the emission.
#include <cmath>
#include <numeric>
#include <vector>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/reference_ray.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 16;
constexpr uint32_t kDepth = 32;
constexpr double kSize = 1000.0;  // world units; 500 optical depths (at sigma_t = 1) to the walls

struct Config {
  uint32_t technique, estimator, weight;
  const char* name;
};

// Mean and standard error over kRuns seeds of a 16x16 view from the medium's centre.
test::MeanAndError equilibriumRuns(const BrickGrid& grid, const Config& c, double albedo, uint32_t filter, float phaseG,
                                   uint32_t seed) {
  std::vector<double> means;
  for (int run = 0; run < kRuns; ++run) {
    RenderSettings s;
    s.width = s.height = 16;
    s.camera.position = glm::vec3(float(kSize / 2));
    s.camera.lookAt = s.camera.position + glm::vec3(1, 0.3f, 0.2f);
    s.camera.fovDeg = 60;
    s.estimator = c.estimator;
    s.technique = c.technique;
    s.combinedWeight = c.weight;
    s.filter = filter;
    s.albedo = glm::vec3(float(albedo));
    s.phaseG = phaseG;
    s.maxDepth = kDepth;
    s.seed = seed + uint32_t(run);
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 8);
    EXPECT_EQ(r.totals().nonFinite, 0u);
    means.push_back(test::filmMean(r));
  }
  return test::meanOfRuns(means);
}

// float32: a path sums at most ~D+1 segment terms of relative rounding 2^-24 each, times a few.
double floatTolerance(double exact) { return 16.0 * (kDepth + 1) * std::ldexp(1.0, -24) * exact; }

}  // namespace

TEST_F(GpuTest, EquilibriumRadianceAtEveryAlbedo) {
  const double sigmaT = 1.0, Le = 1.0;
  for (double albedo : {0.0, 0.5, 0.95}) {
    float ke = float(sigmaT * (1.0 - albedo) * Le);
    BrickGrid grid = buildBrickGrid(
        makeVolumeField(glm::ivec3(64), [&](glm::ivec3) { return glm::vec4(float(sigmaT), ke, ke, ke); },
                        glm::scale(glm::mat4(1.0f), glm::vec3(float(kSize / 64)))),
        EMBER_STORAGE_FLOAT);
    double exact = Le * (1.0 - std::pow(albedo, double(kDepth + 1)));
    for (Config c : {Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_POINT, 0, "pt/point"},
                     Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_LINE, 0, "pt/line"},
                     Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, "pt/combined"},
                     Config{EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_LINE, 0, "fnee/line"},
                     Config{EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, "fnee/combined"},
                     Config{EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_ESTIMATOR_LINE, 0, "fnee-connected/line"}}) {
      const auto [mean, se] = equilibriumRuns(grid, c, albedo, EMBER_FILTER_NEAREST, 0.3f, 500u);
      EXPECT_NEAR(mean, exact, 4.0 * se + floatTolerance(exact)) << c.name << ", albedo " << albedo << ", standard error " << se;
    }
  }
}

// The equilibrium holds in a heterogeneous medium too: with a constant albedo and
// k_e = sigma_a Le everywhere, L = Le solves the transport equation whatever
// sigma_t does, and the k-th scattering generation contributes exactly
// albedo^k (1 - albedo) Le. Trilinear filtering (k_e stays proportional to
// sigma_t after filtering), every weight of the combined estimator.
TEST_F(GpuTest, EquilibriumInAHeterogeneousTrilinearMedium) {
  const double Le = 1.0, albedo = 0.5;
  BrickGrid grid = buildBrickGrid(
      makeVolumeField(glm::ivec3(64), [&](glm::ivec3 v) {
        float sigma = 1.0f + 0.9f * std::sin(0.7f * float(v.x)) * std::cos(0.45f * float(v.y) + 0.3f * float(v.z));
        float ke = float((1.0 - albedo) * Le) * sigma;
        return glm::vec4(sigma, ke, ke, ke);
      }, glm::scale(glm::mat4(1.0f), glm::vec3(float(kSize / 64)))),
      EMBER_STORAGE_FLOAT);
  const double exact = Le * (1.0 - std::pow(albedo, double(kDepth + 1)));
  for (Config c : {Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_POINT, 0, "pt/point"},
                   Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_MAJORANT, "pt/combined majorant"},
                   Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_LOCAL, "pt/combined local"},
                   Config{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, "pt/combined residual"},
                   Config{EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_MAJORANT, "fnee/combined majorant"}}) {
    const auto [mean, se] = equilibriumRuns(grid, c, albedo, EMBER_FILTER_TRILINEAR, -0.2f, 900u);
    EXPECT_NEAR(mean, exact, 4.0 * se + floatTolerance(exact)) << c.name << ", standard error " << se;
  }
}

// Depth without a cap: at albedo 0.999 a path scatters about 1000 times before
// roulette ends it (survival = throughput = 1 - 1/1000 a bounce), so only
// unbounded depth reaches the equilibrium Le; the renderer runs its bounces in
// submits of 64 until no path is alive. The walls are 500 optical depths away,
// 16 times the ~32 a path diffuses. One wave of 16x16 pixels x 32 spp; the
// standard error from the pixels' own spreads (pixels are independent).
// Negative control: max depth 64 (one submit) reads Le (1 - 0.999^65) = 0.063 Le.
// The megakernel loops until each path ends and must agree.
TEST_F(GpuTest, EquilibriumAtAlbedo0999WithUnboundedDepth) {
  const double sigmaT = 1.0, Le = 1.0, albedo = 0.999;
  const float ke = float(sigmaT * (1.0 - albedo) * Le);
  BrickGrid grid = buildBrickGrid(
      makeVolumeField(glm::ivec3(64), [&](glm::ivec3) { return glm::vec4(float(sigmaT), ke, ke, ke); },
                      glm::scale(glm::mat4(1.0f), glm::vec3(float(kSize / 64)))),
      EMBER_STORAGE_FLOAT);
  auto run = [&](uint32_t estimator, uint32_t weight, uint32_t maxDepth, bool megakernel) {
    RenderSettings s;
    s.width = s.height = 16;
    s.camera.position = glm::vec3(float(kSize / 2));
    s.camera.lookAt = s.camera.position + glm::vec3(1, 0.3f, 0.2f);
    s.camera.fovDeg = 60;
    s.estimator = estimator;
    s.technique = EMBER_TECHNIQUE_PT;
    s.combinedWeight = weight;
    s.filter = EMBER_FILTER_NEAREST;
    s.albedo = glm::vec3(float(albedo));
    s.maxDepth = maxDepth;
    s.megakernel = megakernel;
    s.seed = 700;
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 32);
    EXPECT_EQ(r.totals().nonFinite, 0u);
    return test::imageMean(r);
  };
  // About 1/(1 - albedo) segment terms a path, each rounded in float.
  const double tolerance = 16.0 * 1000.0 * std::ldexp(1.0, -24) * Le;
  for (uint32_t estimator : {uint32_t(EMBER_ESTIMATOR_LINE), uint32_t(EMBER_ESTIMATOR_COMBINED)}) {
    const char* name = estimator == EMBER_ESTIMATOR_LINE ? "pt/line" : "pt/combined residual";
    const auto [mean, se] = run(estimator, EMBER_WEIGHT_RESIDUAL, kUnboundedDepth, false);
    EXPECT_NEAR(mean, Le, 4.0 * se + tolerance) << name << ", standard error " << se;
    RecordProperty(std::string(name) + " unbounded", fmt::format("{} +- {}", mean, se));
    const auto [capped, cse] = run(estimator, EMBER_WEIGHT_RESIDUAL, 64, false);
    EXPECT_NEAR(capped, Le * (1.0 - std::pow(albedo, 65.0)), 4.0 * cse + tolerance) << name << ", max depth 64";
    EXPECT_GT(std::fabs(mean - capped), 10.0 * (se + cse)) << "the cap must show";
  }
  const auto [mega, mse] = run(EMBER_ESTIMATOR_LINE, 0, kUnboundedDepth, true);
  EXPECT_NEAR(mega, Le, 4.0 * mse + tolerance) << "megakernel, standard error " << mse;
}
