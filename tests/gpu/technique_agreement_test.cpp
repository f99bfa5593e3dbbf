// Agreement (estimators.md): on a small heterogeneous emissive volume that
// scatters, pt, nee, nee-rr and fnee converge to the same image. Compared per 4x4
// pixel region: the difference of region means from independent runs must lie
// within 4 combined standard errors (from the runs' own spread) in every region.
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/sky_map.h"
#include "volume/bricks/brick_grid.h"
#include "volume/motion/velocity_cells.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 12, kSize = 16, kBlock = 4, kRegions = (kSize / kBlock) * (kSize / kBlock);

BrickGrid scatteringBlob(float emission = 40.0f) {
  // A hot, non-scattering emitter (sigma_t = 0) inside a scattering shell with
  // a vacuum gap: scattering vertices stay away from the emission, so the 1/r^2
  // of point-sampled NEE keeps a finite variance (inside emitting, scattering
  // medium it is infinite and 4-sigma tests on it are unreliable). All the
  // emission lies where sigma_t = 0: the point and majorant-weighted
  // estimators see it only through their line integral over such pieces.
  return buildBrickGrid(makeVolumeField(glm::ivec3(24), [=](glm::ivec3 v) {
    glm::vec3 p = glm::vec3(v) - 11.5f;
    float r = glm::length(p);
    float sigma = (r > 7 && r < 11) ? 6.0f + 3.0f * std::sin(0.9f * p.x) * std::cos(0.7f * p.y) : 0.0f;
    float e = r < 4 ? emission : 0.0f;
    return glm::vec4(sigma, e, 0.6f * e, 0.3f * e);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(1.0f / 24))), EMBER_STORAGE_FLOAT);
}

// Per run: the mean of each region (channel 0).
// `motion` (velocity blur): the shutter and velocity cells of the render.
struct Motion {
  glm::vec2 shutter{0.0f};
  std::shared_ptr<const VelocityCells> velocity;
};

std::vector<std::vector<double>> regionMeans(const BrickGrid& grid, uint32_t technique, uint32_t estimator,
                                             std::shared_ptr<const EnvironmentLight> environment = nullptr, uint32_t spp = 64,
                                             uint32_t weight = EMBER_WEIGHT_RESIDUAL, const Motion& motion = {}) {
  std::vector<std::vector<double>> runs;
  for (int run = 0; run < kRuns; ++run) {
    RenderSettings s;
    s.width = s.height = kSize;
    s.camera.position = {0.5f, 0.5f, 2.2f};
    s.camera.lookAt = {0.48f, 0.48f, 0.48f};
    s.camera.fovDeg = 40;
    s.technique = technique;
    s.estimator = estimator;
    s.combinedWeight = weight;
    s.albedo = glm::vec3(0.8f);
    s.phaseG = 0.4f;
    s.maxDepth = 8;
    s.environment = environment;
    s.seed = 100u * technique + 10000u * estimator + uint32_t(run);
    s.camera.shutter = motion.shutter;
    s.velocity = motion.velocity;
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, spp);
    EXPECT_EQ(r.totals().nonFinite, 0u);
    std::vector<double> m(kRegions, 0.0);
    const std::vector<gpu::FilmPixel> filmSums = r.film();
  const gpu::FilmPixel* f = filmSums.data();
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        m[size_t((y / kBlock) * (kSize / kBlock) + x / kBlock)] += f[y * kSize + x].sum[0] / f[y * kSize + x].samples;
    for (double& v : m) v /= kBlock * kBlock;
    double whole = 0;  // the whole image as one more region: its mean is the least noisy
    for (double v : m) whole += v / kRegions;
    m.push_back(whole);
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

struct Config {
  uint32_t technique, estimator;
  const char* name;
  uint32_t weight = EMBER_WEIGHT_RESIDUAL;
};

// Every configuration against pt/line, region by region.
void expectAgreement(const BrickGrid& grid, const std::vector<Config>& configs,
                     std::shared_ptr<const EnvironmentLight> environment = nullptr, uint32_t spp = 64, const Motion& motion = {}) {
  auto base = regionMeans(grid, EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_LINE, environment, spp, EMBER_WEIGHT_RESIDUAL, motion);
  for (const Config& c : configs) {
    auto other = regionMeans(grid, c.technique, c.estimator, environment, spp, c.weight, motion);
    // Sidak: 17 regions per comparison at 4 sigma each.
    for (int region = 0; region <= kRegions; ++region) {
      double ma, sa, mb, sb;
      meanAndError(base, region, ma, sa);
      meanAndError(other, region, mb, sb);
      EXPECT_NEAR(mb, ma, 4.0 * std::hypot(sa, sb))
          << c.name << " vs pt/line, " << (region == kRegions ? std::string("whole image") : "region " + std::to_string(region));
    }
  }
}

// Velocity blur of the blob: a translation of 24 voxels per frame along x and a
// swirl about the blob's z axis (1 voxel per frame per voxel of radius), over
// the shutter [-0.5, 0.5]: the emitter sweeps over more than a brick each way,
// into cells where the static p_V is 0, and the cells' shifts differ.
Motion swirlingBlob(const BrickGrid& grid) {
  Motion m;
  m.shutter = glm::vec2(-0.5f, 0.5f);
  VelocityCellOptions o;
  o.shutter = m.shutter;
  const glm::dvec3 centre = glm::dvec3(11.5) - glm::dvec3(grid.originVoxel);  // the blob's centre, local index
  m.velocity = std::make_shared<const VelocityCells>(buildVelocityCells(grid, [=](glm::dvec3 p) {
    const glm::dvec3 q = p - centre;
    return glm::dvec3(24.0 - q.y, q.x, 0.0);
  }, o));
  return m;
}

}  // namespace

TEST_F(GpuTest, TechniquesAgreeOnScatteringVolume) {
  expectAgreement(scatteringBlob(), {{EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_LINE, "nee/line"},
                                     {EMBER_TECHNIQUE_NEE_RR, EMBER_ESTIMATOR_COMBINED, "nee-rr/combined"},
                                     {EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_COMBINED, "nee/combined"},
                                     {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_LINE, "fnee/line"},
                                     {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, "fnee/combined"},
                                     {EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_ESTIMATOR_COMBINED, "fnee-connected/combined"}});
}

// The estimators whose point term cannot reach the emitter (sigma_t = 0 there)
// under every technique that collects emission on segments.
TEST_F(GpuTest, PointTermsAgreeWhereEmissionHasNoDensity) {
  expectAgreement(scatteringBlob(), {{EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_POINT, "pt/point"},
                                     {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_POINT, "fnee/point"},
                                     {EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_POINT, "nee/point"},
                                     {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, "fnee/combined majorant", EMBER_WEIGHT_MAJORANT},
                                     {EMBER_TECHNIQUE_NEE_RR, EMBER_ESTIMATOR_COMBINED, "nee-rr/combined majorant", EMBER_WEIGHT_MAJORANT}});
}

// Negative control: without the vacuum-emission flags pt/point sees only the
// light scattered into the shell, and the whole-image comparison must fail.
TEST_F(GpuTest, AgreementDetectsAPointTermBlindToTheEmitter) {
  BrickGrid grid = scatteringBlob();
  auto base = regionMeans(grid, EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_LINE);
  test::dropVacuumEmissionFlags(grid);
  auto blind = regionMeans(grid, EMBER_TECHNIQUE_PT, EMBER_ESTIMATOR_POINT);
  double ma, sa, mb, sb;
  meanAndError(base, kRegions, ma, sa);
  meanAndError(blind, kRegions, mb, sb);
  EXPECT_GT(std::fabs(mb - ma), 4.0 * std::hypot(sa, sb)) << "pt/point without flags: " << mb << " against " << ma;
}

// The same volume, dimmer, lit also by an environment map with a small hot sun:
// MIS of map sampling, emission sampling and phase sampling. The sun makes pt's
// region means heavy-tailed (their 64-spp standard errors come out too small),
// hence more samples; the whole-image mean is what catches a wrong MIS weight
// (it read 6 standard errors off with the map's density replaced by 1/4pi).
TEST_F(GpuTest, TechniquesAgreeUnderAnEnvironmentMap) {
  expectAgreement(scatteringBlob(2.0f), {{EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_COMBINED, "nee/combined"},
                                     {EMBER_TECHNIQUE_NEE_RR, EMBER_ESTIMATOR_COMBINED, "nee-rr/combined"},
                                     {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, "fnee/combined"},
                                     {EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_ESTIMATOR_COMBINED, "fnee-connected/combined"}},
                  test::skyMap(10.0f), 192);
}


// Velocity blur (volume/motion/velocity_cells.h): every technique agrees on the
// advected blob, region by region, with the emission distribution dilated over
// the cells the emitter sweeps.
TEST_F(GpuTest, TechniquesAgreeOnAnAdvectedVolume) {
  const BrickGrid grid = scatteringBlob();
  const Motion motion = swirlingBlob(grid);
  ASSERT_TRUE(motion.velocity->moves());
  ASSERT_GE(motion.velocity->marginBricks, 2);
  expectAgreement(grid, {{EMBER_TECHNIQUE_NEE, EMBER_ESTIMATOR_COMBINED, "nee/combined"},
                         {EMBER_TECHNIQUE_NEE_RR, EMBER_ESTIMATOR_COMBINED, "nee-rr/combined"},
                         {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_COMBINED, "fnee/combined"},
                         {EMBER_TECHNIQUE_FNEE, EMBER_ESTIMATOR_POINT, "fnee/point"},
                         {EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_ESTIMATOR_COMBINED, "fnee-connected/combined"}},
                  nullptr, 64, motion);
}
