// Hard cases (issue: hard cases stay numerically stable). Each case renders
// through pixel centres (no jitter), so every pixel has an exact value: the
// double-precision reference of tests/support/reference_ray.h along that ray
// through the decoded voxels. Every case asserts:
//  - no NaN or Inf: no sample was skipped as non-finite and every pixel is finite;
//  - the exact integrator within 1e-5 of the reference in every pixel (plus two
//    float roundings of the largest pixel, and the ray's float sensitivity);
//  - each stochastic estimator's (and each combined weight's) image mean within 4 standard errors (from the
//    pixels' own sample variances) of the reference's mean, plus float
//    rounding: 16 roundings of 2^-24 per cell piece the ray crosses;
//  - bounded time: each render below kRenderSecondsBound.
// Scattering cases have no closed form: techniques are cross-checked against
// each other, or against the furnace (albedo 1, constant environment: L = 1).
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <functional>
#include <numeric>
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

// A render that takes longer has lost its bound (a runaway loop ends at max_steps only).
constexpr double kRenderSecondsBound = 60.0;
using test::kFloatRounding;

using test::hash01;

// n^3 voxels of world size h, voxel v's centre at world (v - c) * h.
glm::mat4 worldFromIndex(float h, float c) {
  return glm::translate(glm::scale(glm::mat4(1.0f), glm::vec3(h)), glm::vec3(-c));
}

template <class F>
double timeIt(F&& f) {
  auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Timings and steps per render on stderr with HC_DEBUG=1 (docs/performance.md quotes them).
void report(const std::string& line) {
  if (std::getenv("HC_DEBUG")) std::cerr << line << "\n";
}

void expectFinite(const Renderer& r, const std::string& what) {
  EXPECT_EQ(r.totals().nonFinite, 0u) << what << ": non-finite samples";
  Image img = r.readImage();
  size_t bad = 0;
  for (size_t i = 0; i < img.rgb.size(); ++i)
    for (int c = 0; c < 3; ++c) bad += !std::isfinite(img.rgb[i][c]) || !std::isfinite(img.stdError[i][c]);
  EXPECT_EQ(bad, 0u) << what << ": non-finite pixels";
}

using ImageMean = test::MeanAndError;
using test::imageMean;
using test::referenceMean;
using test::ReferenceMean;

const uint32_t kStochastic[] = {EMBER_ESTIMATOR_POINT, EMBER_ESTIMATOR_LINE, EMBER_ESTIMATOR_COMBINED};

// The exact integrator in every pixel, then the stochastic estimators' image means.
// `alternatives` (optional): other admissible references per pixel (one-sided limits
// where a nearest-filtered ray runs exactly along a voxel face).
void expectMatchesReference(const BrickGrid& grid, RenderSettings s, const std::string& what, uint32_t spp = 64,
                            const std::vector<std::vector<RayReference>>& alternatives = {}) {
  s.pixelJitter = false;
  std::vector<RayReference> ref;
  report(fmt::format("{}: reference {:.2f} s", what, timeIt([&] { ref = test::referenceImage(grid, s); })));
  double maxRef = 0;
  for (const RayReference& r : ref) maxRef = std::max(maxRef, r.radiance);
  {
    s.estimator = EMBER_ESTIMATOR_EXACT;
    Renderer r(test::gpuContext(), grid, s);
    double sec = timeIt([&] { r.renderSamples(0, 1); });
    EXPECT_LT(sec, kRenderSecondsBound) << what << ", exact";
    report(fmt::format("  exact {:.2f} s", sec));
    expectFinite(r, what + ", exact");
    Image img = r.readImage();
    size_t bad = 0;
    std::string first;
    for (size_t i = 0; i < ref.size(); ++i) {
      auto close = [&](const RayReference& want) {
        // 1e-5: the exact integrator's accuracy (estimator_test); a floor of two float
        // roundings of the image's largest value for pixels near 0.
        return std::fabs(img.rgb[i][0] - want.radiance) <=
               1e-5 * want.radiance + std::ldexp(maxRef, -23) + want.floatSensitivity;
      };
      bool ok = close(ref[i]);
      for (const auto& alt : alternatives) ok = ok || close(alt[i]);
      if (!ok && bad++ == 0)
        first = fmt::format("pixel {}: {} against {} (optical depth {}, float sensitivity {})", i, img.rgb[i][0],
                            ref[i].radiance, ref[i].opticalDepth, ref[i].floatSensitivity);
    }
    EXPECT_EQ(bad, 0u) << what << ", exact: " << first;
  }
  if (!alternatives.empty()) return;  // the image mean needs one reference per pixel
  const ReferenceMean want = referenceMean(ref);
  // The point estimator scores only at real collisions: in a medium this thin a
  // run has too few of them for a normal standard error (it is unbiased, but
  // nearly every sample is 0). Needs 100 expected collisions to be tested.
  double collisions = 0;
  for (const RayReference& r : ref) collisions += spp * -std::expm1(-r.opticalDepth);
  for (uint32_t e : kStochastic)
    for (uint32_t w : {uint32_t(EMBER_WEIGHT_RESIDUAL), uint32_t(EMBER_WEIGHT_MAJORANT), uint32_t(EMBER_WEIGHT_LOCAL)}) {
      if (e != EMBER_ESTIMATOR_COMBINED && w != EMBER_WEIGHT_RESIDUAL) continue;  // the weight is the combined one's
      if (e == EMBER_ESTIMATOR_POINT && collisions < 100) continue;
      s.estimator = e;
      s.combinedWeight = w;
      const std::string name = e == EMBER_ESTIMATOR_COMBINED ? fmt::format("combined/{}", combinedWeightName(w))
                                                             : std::string(estimatorName(e));
      Renderer r(test::gpuContext(), grid, s);
      double sec = timeIt([&] { r.renderSamples(0, spp); });
      EXPECT_LT(sec, kRenderSecondsBound) << what << ", " << name;
      report(fmt::format("  {} {:.2f} s, steps/sample {:.1f}", name, sec, r.totals().steps / double(r.totals().samples)));
      expectFinite(r, what + ", " + name);
      EXPECT_EQ(r.totals().cutWalks, 0u) << what << ", " << name;
      ImageMean m = imageMean(r);
      EXPECT_NEAR(m.mean, want.mean, 4.0 * m.standardError + want.rounding)
          << what << ", " << name << ": standard error " << m.standardError;
    }
}

RenderSettings orthoAlong(glm::vec3 lookFrom, uint32_t pixels, float height, uint32_t filter) {
  RenderSettings s;
  s.width = s.height = pixels;
  s.camera.position = lookFrom;
  s.camera.lookAt = glm::vec3(0.0f);
  if (lookFrom.x == 0.0f && lookFrom.z == 0.0f) s.camera.up = {0.0f, 0.0f, 1.0f};
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = height;
  s.filter = filter;
  s.seed = 7;
  return s;
}


}  // namespace

// Optical thickness per voxel from 1e-7 to 1e5 (up to 2.4e6 along a ray),
// emission from 1e-8 to 1e8, in every storage, both filters. 16^3 voxels whose
// sigma_t and k_e vary independently per voxel (x0.5..1.5 and x0.25..1.25).
struct Extremes {
  double tauVoxel, emission;
  uint32_t storage;
};

class HardCaseExtremes : public GpuTest, public ::testing::WithParamInterface<Extremes> {};

TEST_P(HardCaseExtremes, MatchReferenceInEveryEstimator) {
  const Extremes& sc = GetParam();
  const float h = 1.0f / 16;
  VolumeField field = makeVolumeField(glm::ivec3(16), [&](glm::ivec3 v) {
    double sigma = sc.tauVoxel / h * (0.5 + hash01(v, 1)), ke = sc.emission * (0.25 + hash01(v, 2));
    return glm::vec4(float(sigma), float(ke), float(0.5 * ke), float(0.25 * ke));
  }, worldFromIndex(h, 7.5f));
  BrickGrid grid = buildBrickGrid(field, sc.storage);
  for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)}) {
    RenderSettings s = orthoAlong({0.0f, 0.0f, 2.0f}, 8, 0.8f, filter);
    expectMatchesReference(grid, s, fmt::format("tau/voxel {:g}, emission {:g}, {}, {}", sc.tauVoxel, sc.emission,
                                                storageName(sc.storage), filterName(filter)), 32);
  }
}

std::vector<Extremes> extremeCases() {
  std::vector<Extremes> out;
  const std::pair<double, double> scales[] = {{1e-7, 1.0}, {1e-3, 1.0}, {1.0, 1.0}, {1e3, 1.0}, {1e5, 1.0},
                                              {1.0, 1e-8}, {1.0, 1e8}, {1e5, 1e8}, {1e-7, 1e-8}};
  for (auto [tau, e] : scales)
    for (uint32_t storage : {uint32_t(EMBER_STORAGE_FLOAT), uint32_t(EMBER_STORAGE_U16), uint32_t(EMBER_STORAGE_U8)})
      out.push_back({tau, e, storage});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Cases, HardCaseExtremes, ::testing::ValuesIn(extremeCases()),
                         [](const ::testing::TestParamInfo<Extremes>& i) {
                           std::string n = fmt::format("tau{:g}_emission{:g}_{}", i.param.tauVoxel, i.param.emission,
                                                       storageName(i.param.storage));
                           for (char& c : n) if (c == '-' || c == '+' || c == '.') c = c == '-' ? 'm' : 'p';
                           return n;
                         });

// A volume of one voxel, and a camera 1e5 units away from a 16^3 box (t is
// measured from the grid entry, so float precision holds there).
TEST_F(GpuTest, HardCaseVolumeOfOneVoxelAndFarCamera) {
  VolumeField one = makeVolumeField(glm::ivec3(1), [](glm::ivec3) { return glm::vec4(1.0f, 1.0f, 1.0f, 1.0f); },
                                    glm::scale(glm::mat4(1.0f), glm::vec3(0.5f)));
  BrickGrid oneGrid = buildBrickGrid(one, EMBER_STORAGE_FLOAT);
  for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)})
    expectMatchesReference(oneGrid, orthoAlong({0.0f, 0.0f, 3.0f}, 8, 0.4f, filter), fmt::format("one voxel, {}", filterName(filter)));
  VolumeField box = makeVolumeField(glm::ivec3(16), [](glm::ivec3 v) {
    float s = float(3.0 * (0.5 + hash01(v, 8)));
    return glm::vec4(s, 2.0f, 1.0f, 0.5f);
  }, worldFromIndex(1.0f / 16, 7.5f));
  BrickGrid boxGrid = buildBrickGrid(box, EMBER_STORAGE_FLOAT);
  for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)})
    expectMatchesReference(boxGrid, orthoAlong({0.0f, 0.0f, 1e5f}, 8, 0.5f, filter), fmt::format("camera at 1e5, {}", filterName(filter)));
}

namespace {

// 32^3 voxels (4^3 bricks) centred so that the brick corner at index (15.5)^3 is
// the world origin. Bricks are empty (majorant 0), constant tiles (stored, as
// their aprons differ), or varying voxels; brick (1,2,1) holds a single non-empty, strongly emitting voxel.
BrickGrid structuredGrid(uint32_t storage) {
  const float h = 1.0f / 32;
  VolumeField field = makeVolumeField(glm::ivec3(32), [](glm::ivec3 v) {
    glm::ivec3 b = v >> 3;
    if (b == glm::ivec3(1, 2, 1)) return v == glm::ivec3(11, 19, 13) ? glm::vec4(40.0f, 300.0f, 150.0f, 75.0f) : glm::vec4(0.0f);
    int kind = int(hash01(b, 3) * 3.0);
    if (b == glm::ivec3(2, 2, 2)) kind = 0;
    if (b == glm::ivec3(1, 1, 1)) kind = 1;
    if (kind == 0) return glm::vec4(0.0f);
    if (kind == 1) {
      float s = float(4.0 + 30.0 * hash01(b, 4)), e = float(2.0 * hash01(b, 5));
      return glm::vec4(s, e, 0.5f * e, 0.25f * e);
    }
    float s = float(40.0 * hash01(v, 6)), e = float(3.0 * hash01(v, 7));
    return glm::vec4(s, e, 0.5f * e, 0.25f * e);
  }, worldFromIndex(h, 15.5f));
  return buildBrickGrid(field, storage);
}

}  // namespace

TEST_F(GpuTest, HardCaseBrickStructureMatchesReference) {
  BrickGrid grid = structuredGrid(EMBER_STORAGE_FLOAT);
  EXPECT_GT(grid.stats.bricksEmpty, 0u);
  // Constant tiles are stored: their blocks' aprons see the neighbours (bricks
  // without a block are covered by HardCaseVolumeOfConstantTiles' uniform box).
  EXPECT_EQ(grid.stats.bricksConstant, 0u);
  const float h = 1.0f / 32;
  for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)}) {
    // Rays along -z (direction components exactly 0) through voxel centres, including the single voxel.
    expectMatchesReference(grid, orthoAlong({0.0f, 0.0f, 3.0f}, 34, 34 * h, filter),
                           fmt::format("axis rays through voxel centres, {}", filterName(filter)));
    // Along the diagonal through brick and voxel corners (the centre pixel's ray meets (15.5 + k)^3).
    expectMatchesReference(grid, orthoAlong({2.0f, 2.0f, 2.0f}, 33, 40 * h, filter),
                           fmt::format("diagonal rays through corners, {}", filterName(filter)));
    // Camera inside the volume, generic position.
    RenderSettings inside;
    inside.width = inside.height = 16;
    inside.camera.position = {0.11f, -0.07f, 0.13f};
    inside.camera.lookAt = {-0.3f, 0.2f, -0.4f};
    inside.camera.fovDeg = 100;
    inside.filter = filter;
    expectMatchesReference(grid, inside, fmt::format("camera inside, {}", filterName(filter)));
    // Camera exactly on a brick corner, looking exactly along -z (the centre pixel's
    // direction is (0, 0, -1)) and along a generic direction.
    RenderSettings corner = inside;
    corner.width = corner.height = 15;
    corner.camera.position = {0.0f, 0.0f, 0.0f};
    corner.camera.lookAt = {0.0f, 0.0f, -1.0f};
    expectMatchesReference(grid, corner, fmt::format("camera on a brick corner, along -z, {}", filterName(filter)));
    corner.camera.lookAt = {0.5f, -0.3f, 0.2f};
    expectMatchesReference(grid, corner, fmt::format("camera on a brick corner, generic, {}", filterName(filter)));
  }
  // Rays along -z exactly on voxel faces, brick faces and edges, and the volume's
  // faces (grazing the bounds). Trilinear: the field is continuous there.
  expectMatchesReference(grid, orthoAlong({0.0f, 0.0f, 3.0f}, 35, 35 * h, EMBER_FILTER_TRILINEAR),
                         "axis rays on faces and edges, trilinear");
  // Nearest filtering is discontinuous across a face: a ray on it may see either side.
  RenderSettings faces = orthoAlong({0.0f, 0.0f, 3.0f}, 35, 35 * h, EMBER_FILTER_NEAREST);
  std::vector<std::vector<RayReference>> sides;
  for (glm::vec2 o : {glm::vec2(1, 1), glm::vec2(1, -1), glm::vec2(-1, 1), glm::vec2(-1, -1)}) {
    RenderSettings shifted = faces;
    glm::vec3 shift(o * (1e-3f * h), 0.0f);
    shifted.camera.position += shift;
    shifted.camera.lookAt += shift;
    sides.push_back(test::referenceImage(grid, shifted));
  }
  expectMatchesReference(grid, faces, "axis rays on faces and edges, nearest", 1, sides);
}

TEST_F(GpuTest, HardCaseBrickStructureInQuantisedStorage) {
  for (uint32_t storage : {uint32_t(EMBER_STORAGE_U16), uint32_t(EMBER_STORAGE_U8)}) {
    BrickGrid grid = structuredGrid(storage);
    for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)})
      expectMatchesReference(grid, orthoAlong({2.0f, 2.0f, 2.0f}, 33, 40.0f / 32, filter),
                             fmt::format("diagonal rays, {}, {}", storageName(storage), filterName(filter)));
  }
}

// A volume whose bricks are all constant tiles (no voxel storage at all): the
// filtered field between tiles and at their borders comes from headers only.
TEST_F(GpuTest, HardCaseVolumeOfConstantTiles) {
  VolumeField field = makeVolumeField(glm::ivec3(24), [](glm::ivec3 v) {
    glm::ivec3 b = v >> 3;
    float s = float(2.0 + 40.0 * hash01(b, 10)), e = float(3.0 * hash01(b, 11));
    return glm::vec4(s, e, 0.5f * e, 0.25f * e);
  }, worldFromIndex(1.0f / 24, 11.5f));
  // Each tile's block (its voxels and the one-voxel apron) sees its neighbours'
  // values, so every brick is stored; a uniform 40^3 box has 27 inner bricks
  // whose blocks are constant: those store nothing and the shaders select the
  // header's value (lib/brick_grid.glsl).
  VolumeField uniform = makeVolumeField(glm::ivec3(40), [](glm::ivec3) { return glm::vec4(6.0f, 2.0f, 1.0f, 0.5f); },
                                        worldFromIndex(1.0f / 40, 19.5f));
  for (uint32_t storage : {uint32_t(EMBER_STORAGE_FLOAT), uint32_t(EMBER_STORAGE_U8)}) {
    BrickGrid grid = buildBrickGrid(field, storage);
    EXPECT_EQ(grid.stats.bricksConstant, 0u);
    BrickGrid box = buildBrickGrid(uniform, storage);
    EXPECT_EQ(box.stats.bricksConstant, 27u);
    for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)}) {
      expectMatchesReference(grid, orthoAlong({2.0f, 2.0f, 2.0f}, 17, 1.6f, filter),
                             fmt::format("constant tiles, diagonal, {}, {}", storageName(storage), filterName(filter)));
      expectMatchesReference(grid, orthoAlong({0.0f, 0.0f, 3.0f}, 16, 1.2f, filter),
                             fmt::format("constant tiles, axis, {}, {}", storageName(storage), filterName(filter)));
      expectMatchesReference(box, orthoAlong({2.0f, 2.0f, 2.0f}, 17, 1.6f, filter),
                             fmt::format("uniform box with constant bricks, diagonal, {}, {}", storageName(storage),
                                         filterName(filter)));
    }
  }
}

// Emission spread thinly over a large volume: 128^3 voxels (5832 stored bricks
// of 10^3 voxels, 89 MiB), sigma_t about 1e-3 and k_e about 1e-6 per unit.
TEST_F(GpuTest, HardCaseThinEmissionOverALargeVolume) {
  const float h = 4.0f / 128;
  VolumeField field = makeVolumeField(glm::ivec3(128), [](glm::ivec3 v) {
    float s = 1e-3f * (1.0f + 0.5f * std::sin(0.1f * float(v.x + 2 * v.y))), e = 1e-6f * (1.0f + 0.5f * std::cos(0.07f * float(v.z - v.x)));
    return glm::vec4(s, e, 0.5f * e, 0.25f * e);
  }, worldFromIndex(h, 63.5f));
  BrickGrid grid = buildBrickGrid(field, EMBER_STORAGE_FLOAT);
  EXPECT_EQ(grid.stats.bricksWithVoxels, 18u * 18u * 18u) << "the 16^3 bricks and the margin their aprons reach";
  RenderSettings s;
  s.width = s.height = 16;
  s.camera.position = {1.0f, 3.0f, 9.0f};
  s.camera.lookAt = {0.0f, 0.0f, 0.0f};
  s.camera.fovDeg = 30;
  s.filter = EMBER_FILTER_TRILINEAR;
  expectMatchesReference(grid, s, "thin emission, 128^3");
}

namespace {

// Mean and standard error of the image mean over `runs` independent seeds (the
// scattering cases are heavy-tailed: the spread of whole runs is the honest error).
ImageMean runMeans(const BrickGrid& grid, RenderSettings s, uint32_t spp, uint32_t runs, const std::string& what) {
  std::vector<double> means;
  for (uint32_t k = 0; k < runs; ++k) {
    s.seed = 1000 + k;
    Renderer r(test::gpuContext(), grid, s);
    double sec = timeIt([&] { r.renderSamples(0, spp); });
    EXPECT_LT(sec, kRenderSecondsBound) << what;
    expectFinite(r, what);
    means.push_back(test::filmMean(r));
  }
  return test::meanOfRuns(means);
}

const uint32_t kTechniques[] = {EMBER_TECHNIQUE_PT, EMBER_TECHNIQUE_NEE, EMBER_TECHNIQUE_NEE_RR, EMBER_TECHNIQUE_FNEE,
                                EMBER_TECHNIQUE_FNEE_CONNECTED};

// A 16^3 unit box of sigma_t = `sigma` x (0.5..1.5) per voxel and no emission.
BrickGrid scatteringBox(double sigma, uint32_t salt) {
  VolumeField field = makeVolumeField(glm::ivec3(16), [=](glm::ivec3 v) {
    return glm::vec4(float(sigma * (0.5 + hash01(v, salt))), 0.0f, 0.0f, 0.0f);
  }, worldFromIndex(1.0f / 16, 7.5f));
  return buildBrickGrid(field, EMBER_STORAGE_FLOAT);
}

// The white furnace around it: albedo 1, constant environment 1, so L = 1 everywhere.
RenderSettings furnace(uint32_t technique) {
  RenderSettings s;
  s.width = s.height = 8;
  s.camera.position = {0.3f, 0.4f, 2.5f};
  s.camera.lookAt = {0.0f, 0.0f, 0.0f};
  s.camera.fovDeg = 20;
  s.estimator = EMBER_ESTIMATOR_LINE;
  s.technique = technique;
  s.albedo = glm::vec3(1.0f);
  s.maxDepth = 1024;
  s.environment = constantEnvironment(glm::vec3(1.0f));
  return s;
}

}  // namespace

// Albedo 1 in a dense medium (optical depth 24 across) under a constant
// environment of 1: without absorption the radiance is 1 everywhere, however
// long the paths. Russian roulette must neither bias it nor let paths run unbounded.
TEST_F(GpuTest, HardCaseAlbedoOneInADenseMedium) {
  BrickGrid grid = scatteringBox(24.0, 9);
  for (uint32_t technique : kTechniques) {
    RenderSettings s = furnace(technique);
    s.phaseG = 0.3f;
    std::string what = fmt::format("albedo 1, technique {}", technique);
    ImageMean m = runMeans(grid, s, 16, 8, what);
    // Paths longer than max_depth are cut: P(> 1024 events) is below e^-20 at this depth.
    EXPECT_NEAR(m.mean, 1.0, 4.0 * m.standardError + 1024 * kFloatRounding) << what << ": standard error " << m.standardError;
  }
}

// Russian roulette keeps every path's weight at most 1, so the estimate has
// finite variance however dense the medium. At optical depth ~100 with albedo 1
// a phase-sampled path returns the environment (1) or is cut at max_depth (0):
// every sample lies in [0, 1]. A survival probability capped below 1 (0.95, the
// old rule) grew weights as 0.95^-k: single samples above 2000 and an image
// mean of 0.93 with a far too small standard error.
TEST_F(GpuTest, HardCaseRouletteWeightsStayBoundedInAVeryDenseMedium) {
  BrickGrid grid = scatteringBox(100.0, 12);
  RenderSettings s = furnace(EMBER_TECHNIQUE_PT);
  Renderer r(test::gpuContext(), grid, s);
  double sec = timeIt([&] { r.renderSamples(0, 16); });
  EXPECT_LT(sec, kRenderSecondsBound);
  expectFinite(r, "albedo 1, optical depth 100");
  const std::vector<gpu::FilmPixel> filmSums = r.film();
  const gpu::FilmPixel* f = filmSums.data();
  double worst = 0;
  for (uint32_t i = 0; i < s.width * s.height; ++i) worst = std::max(worst, f[i].sum_sq[0] / f[i].samples);
  EXPECT_LE(worst, 1.0 + 1024 * kFloatRounding) << "a pixel's mean square exceeded 1";
  // Every single sample, not only a pixel's mean square (which one large sample among many hides).
  EXPECT_LE(r.totals().largestSample, 1.0 + 1024 * kFloatRounding) << "a sample's weight exceeded 1";
  ImageMean m = imageMean(r);
  EXPECT_LE(m.mean, 1.0 + 4.0 * m.standardError);
  EXPECT_GT(m.mean, 0.5);  // most paths escape before max_depth
}

// Emission concentrated in one voxel of a scattering medium: p_e is a spike,
// MIS weights must stay finite, and every technique must agree (no closed form).
TEST_F(GpuTest, HardCasePeakedEmissionInAScatteringMedium) {
  VolumeField field = makeVolumeField(glm::ivec3(32), [](glm::ivec3 v) {
    float e = v == glm::ivec3(20, 13, 17) ? 2e4f : 0.0f;
    return glm::vec4(3.0f, e, 0.5f * e, 0.25f * e);
  }, worldFromIndex(1.0f / 32, 15.5f));
  BrickGrid grid = buildBrickGrid(field, EMBER_STORAGE_FLOAT);
  std::vector<ImageMean> means;
  for (uint32_t technique : kTechniques) {
    RenderSettings s;
    s.width = s.height = 16;
    s.camera.position = {0.2f, 0.3f, 2.5f};
    s.camera.lookAt = {0.0f, 0.0f, 0.0f};
    s.camera.fovDeg = 30;
    s.estimator = EMBER_ESTIMATOR_LINE;
    s.technique = technique;
    s.albedo = glm::vec3(0.9f);
    s.phaseG = 0.3f;
    s.maxDepth = 32;
    means.push_back(runMeans(grid, s, 16, 8, fmt::format("peaked emission, technique {}", technique)));
  }
  for (size_t i = 1; i < means.size(); ++i) {
    double se = std::hypot(means[i].standardError, means[0].standardError);
    EXPECT_NEAR(means[i].mean, means[0].mean, 4.0 * se) << "technique " << kTechniques[i] << " against pt: standard error " << se;
  }
}

// 1e6 samples per pixel: the film sums in double, so the mean does not drift.
// The exact integrator through pixel centres gives every sample the same float
// value v: in double, k * v is exact for every k <= 1e6 (24 + 20 bits), so the
// mean must be v itself, a float; a float accumulator is off by far more
// (shown below on the host).
TEST_F(GpuTest, HardCaseMillionSamplesPerPixelDoNotDrift) {
  VolumeField field = makeVolumeField(glm::ivec3(16), [](glm::ivec3) { return glm::vec4(3.0f, 2.0f, 1.0f, 0.5f); },
                                      worldFromIndex(1.0f / 16, 7.5f));
  BrickGrid grid = buildBrickGrid(field, EMBER_STORAGE_FLOAT);
  RenderSettings s = orthoAlong({0.0f, 0.0f, 2.0f}, 2, 0.5f, EMBER_FILTER_NEAREST);
  const uint32_t spp = 1000000;
  for (uint32_t e : {uint32_t(EMBER_ESTIMATOR_EXACT), uint32_t(EMBER_ESTIMATOR_POINT)}) {
    s.estimator = e;
    s.pixelJitter = e != EMBER_ESTIMATOR_EXACT;
    Renderer r(test::gpuContext(), grid, s);
    double sec = timeIt([&] {
      for (uint32_t done = 0; done < spp; done += 1u << 17) r.renderSamples(done, std::min(1u << 17, spp - done));
    });
    EXPECT_LT(sec, kRenderSecondsBound) << "1e6 spp, estimator " << e;
    report(fmt::format("1e6 spp, estimator {}: {:.2f} s", e, sec));
    expectFinite(r, "1e6 spp");
    const std::vector<gpu::FilmPixel> filmSums = r.film();
  const gpu::FilmPixel* f = filmSums.data();
    const double exact = 2.0 / 3.0 * -std::expm1(-3.0);
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(f[i].samples, double(spp));
      double mean = f[i].sum[0] / spp;
      if (e == EMBER_ESTIMATOR_EXACT) {
        // Every sample is the same float v, so the mean is exactly v.
        const double v = mean;
        EXPECT_EQ(double(float(mean)), mean) << "pixel " << i << ": the mean is not one float sample value";
        EXPECT_NEAR(mean, exact, 1e-5 * exact) << "pixel " << i;
        // Negative control: summing the same samples in float drifts by more than 1e-5.
        float acc = 0.0f;
        for (uint32_t k = 0; k < spp; ++k) acc += float(v);
        EXPECT_GT(std::fabs(double(acc) / spp - v), 1e-5 * v);
      } else {
        double var = (f[i].sum_sq[0] - spp * mean * mean) / (spp - 1.0);
        EXPECT_GT(var, 0.0);
        EXPECT_NEAR(mean, exact, 4.0 * std::sqrt(var / spp)) << "pixel " << i;
      }
    }
  }
}
