// Hard cases (issue: hard cases stay numerically stable), first part: a volume
// of one voxel and a camera 1e5 units away. Every case: no non-finite sample,
// the exact integrator within 1e-5 of the closed form, and each stochastic
// estimator's mean of 16 runs within 4 standard errors of it.
#include <cmath>
#include <numeric>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "volume/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

// A box of n^3 voxels of world size h, sigma_t and k_e constant, centred on 0.
BrickGrid box(int n, float h, float sigma, float ke) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f * h * float(n - 1)));
  return buildBrickGrid(makeVolumeField(glm::ivec3(n), [=](glm::ivec3) { return glm::vec4(sigma, ke, ke, ke); },
                                        glm::scale(m, glm::vec3(h))),
                        EMBER_STORAGE_FLOAT);
}

RenderSettings ortho(float distance, float height, uint32_t estimator, uint32_t seed) {
  RenderSettings s;
  s.width = s.height = 8;
  s.camera.position = {0.0f, 0.0f, distance};
  s.camera.lookAt = {0.0f, 0.0f, 0.0f};
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = height;
  s.filter = EMBER_FILTER_NEAREST;
  s.estimator = estimator;
  s.combinedWeight = EMBER_WEIGHT_RESIDUAL;
  s.seed = seed;
  return s;
}

void expectAllEstimators(const BrickGrid& grid, float distance, float height, double exact, const char* what) {
  {
    Renderer r(test::gpuContext(), grid, ortho(distance, height, EMBER_ESTIMATOR_EXACT, 1));
    r.renderSamples(0, 2);
    EXPECT_EQ(r.totals().nonFinite, 0u) << what;
    EXPECT_NEAR(test::filmMean(r), exact, 1e-5 * exact) << what << ", exact";
  }
  for (uint32_t e : {uint32_t(EMBER_ESTIMATOR_POINT), uint32_t(EMBER_ESTIMATOR_LINE), uint32_t(EMBER_ESTIMATOR_COMBINED)}) {
    std::vector<double> means;
    for (uint32_t run = 0; run < 16; ++run) {
      Renderer r(test::gpuContext(), grid, ortho(distance, height, e, 100 + run));
      r.renderSamples(0, 16);
      EXPECT_EQ(r.totals().nonFinite, 0u) << what;
      means.push_back(test::filmMean(r));
    }
    double m = std::accumulate(means.begin(), means.end(), 0.0) / 16, var = 0;
    for (double x : means) var += (x - m) * (x - m);
    double se = std::sqrt(var / 15 / 16);
    // + 16 float32 roundings of the value: a homogeneous box makes some estimators exact per sample.
    EXPECT_NEAR(m, exact, 4 * se + 16.0 * std::ldexp(1.0, -24) * exact) << what << ", estimator " << e << ", standard error " << se;
  }
}

}  // namespace

TEST_F(GpuTest, HardCaseVolumeOfOneVoxel) {
  // One voxel of size 0.5, sigma_t 1, k_e 1: L = 1 - e^{-0.5} through its centre.
  expectAllEstimators(box(1, 0.5f, 1.0f, 1.0f), 3.0f, 0.2f, -std::expm1(-0.5), "one voxel");
}

TEST_F(GpuTest, HardCaseCameraFarAway) {
  // A unit box of 16^3 voxels seen from 1e5 units: t is measured from the grid
  // entry, so float precision holds. L = (k/sigma)(1 - e^{-sigma}).
  expectAllEstimators(box(16, 1.0f / 16, 3.0f, 2.0f), 1e5f, 0.5f, 2.0 / 3.0 * -std::expm1(-3.0), "camera at 1e5");
}
