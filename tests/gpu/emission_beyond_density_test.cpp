// Emission beyond density (issue 11): a 3D heterogeneous volume whose emission
// extends where sigma_t = 0 (a smoke blob in one half of an emitting ball, and
// a constant emitting tile with no density, as a temperature offset makes),
// seen by oblique perspective rays through pixel centres. Every estimator and
// weight, both filters, every storage, against the double-precision reference
// of each pixel's ray through the decoded voxels (tests/support/reference_ray.h):
//  - the exact integrator within 1e-5 in every pixel (plus float sensitivity);
//  - point, line and combined (majorant, local, residual) image means within 4
//    standard errors (from the pixels' own variances) plus float rounding.
// Negative control: without the vacuum-emission flags the point and
// majorant-weighted estimators must fail the same check.
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/reference_ray.h"
#include "support/segment_estimators.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;
using ember::test::RayReference;

namespace {

constexpr int kN = 24;                 // voxels per axis, world size 1, centred on the origin
constexpr uint32_t kSpp = 64;

using test::hash01;

BrickGrid emittingBeyondDensity(uint32_t storage) {
  const float h = 1.0f / kN;
  VolumeField field = makeVolumeField(glm::ivec3(kN), [](glm::ivec3 v) {
    if (v.x < 8 && v.y < 8 && v.z < 8) return glm::vec4(0.0f, 1.5f, 0.75f, 0.3f);  // one constant tile, no density
    glm::vec3 p = glm::vec3(v) - 11.5f;
    float r = glm::length(p);
    double ke = r < 11.5f ? 2.0 * (0.5 + hash01(v, 2)) : 0.0;
    // Smoke in the half x > 0 only (optical depth ~0.5 per voxel), with holes.
    double sigma = (p.x > 0.0f && r < 10.0f && hash01(v, 3) > 0.2) ? 12.0 * (0.5 + hash01(v, 1)) : 0.0;
    return glm::vec4(float(sigma), float(ke), float(0.5 * ke), float(0.25 * ke));
  }, glm::translate(glm::scale(glm::mat4(1.0f), glm::vec3(h)), glm::vec3(-11.5f)));
  return buildBrickGrid(field, storage);
}

RenderSettings obliqueView(uint32_t filter) {
  RenderSettings s;
  s.width = s.height = 12;
  s.camera.position = {1.3f, 0.9f, 1.7f};
  s.camera.lookAt = {0.02f, -0.03f, 0.01f};
  s.camera.fovDeg = 38.0f;
  s.filter = filter;
  s.pixelJitter = false;
  s.seed = 17;
  return s;
}

using Config = test::SegmentEstimator;
const auto& kConfigs = test::kSegmentEstimators;

// How far the image mean of `c` lies from the reference, in units of its tolerance (> 1 fails).
double deviation(const BrickGrid& grid, RenderSettings s, const Config& c, const test::ReferenceMean& want,
                 const std::string& what, uint32_t spp = kSpp) {
  s.estimator = c.estimator;
  s.combinedWeight = c.weight;
  Renderer r(test::gpuContext(), grid, s);
  r.renderSamples(0, spp);
  EXPECT_EQ(r.totals().nonFinite, 0u) << what;
  EXPECT_EQ(r.totals().cutWalks, 0u) << what;
  test::MeanAndError m = test::imageMean(r);
  return std::fabs(m.mean - want.mean) / (4.0 * m.standardError + want.rounding);
}

}  // namespace

TEST_F(GpuTest, EveryEstimatorIsUnbiasedWhereEmissionExceedsDensity) {
  for (uint32_t storage : {uint32_t(EMBER_STORAGE_FLOAT), uint32_t(EMBER_STORAGE_U16), uint32_t(EMBER_STORAGE_U8)}) {
    BrickGrid grid = emittingBeyondDensity(storage);
    for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)}) {
      const std::string what = fmt::format("{}, {}", storageName(storage), filterName(filter));
      ASSERT_TRUE(grid.hasVacuumEmission(filter)) << what << ": the volume must emit where sigma_t = 0";
      RenderSettings s = obliqueView(filter);
      std::vector<RayReference> ref = test::referenceImage(grid, s);
      double maxRef = 0;
      for (const RayReference& r : ref) maxRef = std::max(maxRef, r.radiance);
      {
        s.estimator = EMBER_ESTIMATOR_EXACT;
        Renderer r(test::gpuContext(), grid, s);
        r.renderSamples(0, 1);
        Image img = r.readImage();
        size_t bad = 0;
        std::string first;
        for (size_t i = 0; i < ref.size(); ++i)
          if (!(std::fabs(img.rgb[i][0] - ref[i].radiance) <=
                1e-5 * ref[i].radiance + std::ldexp(maxRef, -23) + ref[i].floatSensitivity) &&
              bad++ == 0)
            first = fmt::format("pixel {}: {} against {}", i, img.rgb[i][0], ref[i].radiance);
        EXPECT_EQ(bad, 0u) << what << ", exact: " << first;
      }
      const test::ReferenceMean want = test::referenceMean(ref);
      for (const Config& c : kConfigs)
        EXPECT_LE(deviation(grid, s, c, want, what + ", " + c.name), 1.0) << what << ", " << c.name;
    }
  }
}

TEST_F(GpuTest, DroppedVacuumFlagsAreDetectedInThreeDimensions) {
  BrickGrid grid = emittingBeyondDensity(EMBER_STORAGE_FLOAT);
  test::dropVacuumEmissionFlags(grid);
  RenderSettings s = obliqueView(EMBER_FILTER_TRILINEAR);
  const test::ReferenceMean want = test::referenceMean(test::referenceImage(grid, s));
  // At 16x the samples: the missing emission is a fixed bias while the noise
  // falls with the samples; at 64 spp whether it showed depended on the draw
  // (0.37 of the tolerance for combined/majorant once issue 30's replicates
  // changed the random numbers; the tolerance's per-pixel sums of squares also
  // overstate the noise under QMC).
  for (const Config& c : {kConfigs[0], kConfigs[2]})
    EXPECT_GT(deviation(grid, s, c, want, c.name, 16 * kSpp), 1.0) << c.name << " must fail without the flags";
}
