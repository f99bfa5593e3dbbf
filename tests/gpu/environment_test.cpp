// Environment light: an absorbing-only slab in front of a constant environment
// gives exp(-sigma_t d), and in front of a rotated map L(w) exp(-sigma_t d)
// with L(w) from the host's lookup; a white furnace (albedo 1, no emission, constant
// environment) gives exactly the environment radiance for every technique.
// Means of independent runs within 4 standard errors (from the runs' spread).
#include <cmath>
#include <numeric>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/sky_map.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 16;

BrickGrid box(float sigmaT) {
  return buildBrickGrid(makeVolumeField(glm::ivec3(32), [=](glm::ivec3) { return glm::vec4(sigmaT, 0, 0, 0); },
                                        glm::scale(glm::mat4(1.0f), glm::vec3(1.0f / 32))),
                        EMBER_STORAGE_FLOAT);
}

void expectMean(const BrickGrid& grid, RenderSettings s, double exact, const char* what) {
  std::vector<double> means;
  for (int run = 0; run < kRuns; ++run) {
    s.seed = 900u + uint32_t(run);
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 16);
    EXPECT_EQ(r.totals().nonFinite, 0u);
    means.push_back(test::filmMean(r));
  }
  const auto [mean, se] = test::meanOfRuns(means);
  // float32: a path sums at most ~65 terms of relative rounding 2^-24, times a few.
  double floatTol = 16.0 * 65.0 * std::ldexp(1.0, -24) * exact;
  EXPECT_NEAR(mean, exact, 4.0 * se + floatTol) << what << ", standard error " << se;
}

}  // namespace

TEST_F(GpuTest, AbsorbingSlabInFrontOfEnvironment) {
  BrickGrid grid = box(2.0f);
  for (uint32_t estimator : {uint32_t(EMBER_ESTIMATOR_POINT), uint32_t(EMBER_ESTIMATOR_LINE), uint32_t(EMBER_ESTIMATOR_COMBINED),
                             uint32_t(EMBER_ESTIMATOR_EXACT)}) {
    RenderSettings s;
    s.width = s.height = 16;
    float c = 15.5f / 32;  // box centre
    s.camera.position = {c, c, 3.0f};
    s.camera.lookAt = {c, c, 0.0f};
    s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
    s.camera.orthoHeight = 0.5f;
    s.filter = EMBER_FILTER_NEAREST;
    s.estimator = estimator;
    s.combinedWeight = EMBER_WEIGHT_RESIDUAL;
    s.environment = constantEnvironment(glm::vec3(1.0f));
    expectMean(grid, s, std::exp(-2.0), "slab");
  }
}

TEST_F(GpuTest, AbsorbingSlabInFrontOfEnvironmentMap) {
  BrickGrid grid = box(2.0f);
  RenderSettings s;
  s.width = s.height = 16;
  float c = 15.5f / 32;
  s.camera.position = {c, c, 3.0f};
  s.camera.lookAt = {c, c, 0.0f};  // every ray travels along -z
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = 0.5f;
  s.filter = EMBER_FILTER_NEAREST;
  s.estimator = EMBER_ESTIMATOR_LINE;
  s.environment = test::skyMap();
  expectMean(grid, s, s.environment->radiance(glm::vec3(0, 0, -1)).x * std::exp(-2.0), "slab before a map");
  s.estimator = EMBER_ESTIMATOR_EXACT;
  expectMean(grid, s, s.environment->radiance(glm::vec3(0, 0, -1)).x * std::exp(-2.0), "slab before a map, exact");
}

TEST_F(GpuTest, WhiteFurnaceGivesTheEnvironment) {
  BrickGrid grid = box(2.0f);
  for (uint32_t technique : {uint32_t(EMBER_TECHNIQUE_PT), uint32_t(EMBER_TECHNIQUE_NEE), uint32_t(EMBER_TECHNIQUE_NEE_RR),
                             uint32_t(EMBER_TECHNIQUE_FNEE), uint32_t(EMBER_TECHNIQUE_FNEE_CONNECTED)}) {
    RenderSettings s;
    s.width = s.height = 16;
    s.camera.position = {0.5f, 0.6f, 2.5f};
    s.camera.lookAt = {0.48f, 0.48f, 0.48f};
    s.camera.fovDeg = 30;
    s.estimator = EMBER_ESTIMATOR_LINE;
    s.technique = technique;
    s.albedo = glm::vec3(1.0f);
    s.phaseG = 0.5f;
    s.maxDepth = 64;
    s.environment = constantEnvironment(glm::vec3(1.0f));
    expectMean(grid, s, 1.0, "furnace");
  }
}
