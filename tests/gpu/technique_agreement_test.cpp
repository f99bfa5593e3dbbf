// Agreement (estimators.md): on a small heterogeneous emissive volume that
// scatters, pt, nee, nee-rr and fnee converge to the same image. Compared per 4x4
// pixel region: the difference of region means from independent runs must lie
// within 4 combined standard errors (from the runs' own spread) in every region.
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "volume/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 12, kSize = 16, kBlock = 4, kRegions = (kSize / kBlock) * (kSize / kBlock);

BrickGrid scatteringBlob() {
  // A hot, non-scattering emitter (sigma_t = 0) inside a scattering shell with
  // a vacuum gap: scattering vertices stay away from the emission, so the 1/r^2
  // of point-sampled NEE keeps a finite variance (inside emitting, scattering
  // medium it is infinite and 4-sigma tests on it are unreliable). The point
  // estimator cannot see emission where sigma_t = 0, so it is not used here.
  return buildBrickGrid(makeVolumeField(glm::ivec3(24), [](glm::ivec3 v) {
    glm::vec3 p = glm::vec3(v) - 11.5f;
    float r = glm::length(p);
    float sigma = (r > 7 && r < 11) ? 6.0f + 3.0f * std::sin(0.9f * p.x) * std::cos(0.7f * p.y) : 0.0f;
    float e = r < 4 ? 40.0f : 0.0f;
    return glm::vec4(sigma, e, 0.6f * e, 0.3f * e);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(1.0f / 24))), EMBER_STORAGE_FLOAT);
}

// Per run: the mean of each region (channel 0).
std::vector<std::vector<double>> regionMeans(const BrickGrid& grid, uint32_t technique, uint32_t estimator) {
  std::vector<std::vector<double>> runs;
  for (int run = 0; run < kRuns; ++run) {
    RenderSettings s;
    s.width = s.height = kSize;
    s.camera.position = {0.5f, 0.5f, 2.2f};
    s.camera.lookAt = {0.48f, 0.48f, 0.48f};
    s.camera.fovDeg = 40;
    s.technique = technique;
    s.estimator = estimator;
    s.combinedWeight = EMBER_WEIGHT_RESIDUAL;
    s.albedo = glm::vec3(0.8f);
    s.phaseG = 0.4f;
    s.maxDepth = 8;
    s.seed = 100u * technique + 10000u * estimator + uint32_t(run);
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 64);
    EXPECT_EQ(r.totals().nonFinite, 0u);
    std::vector<double> m(kRegions, 0.0);
    const gpu::FilmPixel* f = r.filmPixels();
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        m[size_t((y / kBlock) * (kSize / kBlock) + x / kBlock)] += f[y * kSize + x].sum[0] / f[y * kSize + x].samples;
    for (double& v : m) v /= kBlock * kBlock;
    runs.push_back(m);
  }
  return runs;
}

void meanAndError(const std::vector<std::vector<double>>& runs, int region, double& mean, double& se) {
  mean = 0;
  for (auto& r : runs) mean += r[size_t(region)];
  mean /= double(runs.size());
  double var = 0;
  for (auto& r : runs) var += (r[size_t(region)] - mean) * (r[size_t(region)] - mean);
  se = std::sqrt(var / double(runs.size() - 1) / double(runs.size()));
}

}  // namespace

TEST_F(GpuTest, TechniquesAgreeOnScatteringVolume) {
  BrickGrid grid = scatteringBlob();
  auto base = regionMeans(grid, EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_LINE);
  struct Config { uint32_t technique, estimator; const char* name; };
  for (Config c : {Config{EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_LINE, "nee/line"},
                   Config{EMBER_TECHNIQUE_NEE_RR, EMBER_ESTIMATOR_COMBINED, "nee-rr/combined"},
                   Config{EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_COMBINED, "nee/combined"},
                   Config{EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_LINE, "fnee/line"},
                   Config{EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, "fnee/combined"},
                   Config{EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_ESTIMATOR_COMBINED, "fnee-connected/combined"}}) {
    auto other = regionMeans(grid, c.technique, c.estimator);
    // Sidak: 16 regions per comparison at 4 sigma each.
    for (int region = 0; region < kRegions; ++region) {
      double ma, sa, mb, sb;
      meanAndError(base, region, ma, sa);
      meanAndError(other, region, mb, sb);
      EXPECT_NEAR(mb, ma, 4.0 * std::hypot(sa, sb)) << c.name << " vs pt/line, region " << region;
    }
  }
}
