// Unbiasedness of the segment estimators against exact values (estimators.md,
// "What tests can check"). Each case renders K independent runs (seeds) of a
// small orthographic film in which every pixel sees the same exact radiance;
// the mean of the runs must lie within 4 standard errors (from the runs' own
// spread) of the exact value. A float term covers float32 evaluation (below).
#include <cmath>
#include <functional>
#include <iterator>
#include <numeric>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/segment_estimators.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/procedural.h"
#include "volume/vdb/vdb_loader.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 16;
constexpr uint32_t kSpp = 16;
constexpr int kN = 32;                    // voxels along each axis
constexpr double kH = 1.0 / kN;           // world size of a voxel

struct Profile {                          // per-voxel values along z (the ray axis)
  std::function<double(int)> sigmaT;      // 1/world unit
  std::function<double(int)> kE;          // channel 0 of k_e
};

VolumeField profileField(const Profile& p) {
  return makeVolumeField(glm::ivec3(kN), [&](glm::ivec3 v) {
    double ke = p.kE(v.z);
    return glm::vec4(float(p.sigmaT(v.z)), float(ke), float(0.5 * ke), float(0.25 * ke));
  }, glm::scale(glm::mat4(1.0f), glm::vec3(float(kH))));
}

// Nearest filter: per-voxel closed form, the ray crossing voxels kN-1 .. 0.
double exactNearest(const Profile& p) {
  double L = 0, T = 1;
  for (int k = kN - 1; k >= 0; --k) {
    double s = p.sigmaT(k), e = p.kE(k);
    L += T * (s > 0 ? e / s * -std::expm1(-s * kH) : e * kH);
    T *= std::exp(-s * kH);
  }
  return L;
}

// Trilinear filter: along z the field is linear between voxel centres (zero at
// the centres -1 and kN); composite Simpson in double, far below float error.
double exactTrilinear(const Profile& p) {
  auto val = [&](const std::function<double(int)>& f, int k) { return k < 0 || k >= kN ? 0.0 : f(k); };
  auto lerp = [&](const std::function<double(int)>& f, double z) {
    int k = int(std::floor(z));
    double t = z - k;
    return (1 - t) * val(f, k) + t * val(f, k + 1);
  };
  const int steps = 400;  // per cell, even
  double L = 0, depth = 0;
  for (int cell = kN - 1; cell >= -1; --cell) {   // z from kN down to -1, index units
    double z0 = cell + 1, dz = 1.0 / steps;
    std::vector<double> tau(steps + 1), f(steps + 1);
    for (int i = 0; i <= steps; ++i) {
      double z = z0 - i * dz;
      f[size_t(i)] = lerp(p.kE, z);
    }
    // Optical depth is the integral of a linear function: exact trapezoid.
    for (int i = 0; i <= steps; ++i) {
      if (i > 0) depth += 0.5 * (lerp(p.sigmaT, z0 - (i - 1) * dz) + lerp(p.sigmaT, z0 - i * dz)) * dz * kH;
      tau[size_t(i)] = depth;
    }
    for (int i = 0; i <= steps; ++i) {
      double w = (i == 0 || i == steps) ? 1 : (i % 2 ? 4 : 2);
      L += w * f[size_t(i)] * std::exp(-tau[size_t(i)]) * dz * kH / 3.0;
    }
  }
  return L;
}

RenderSettings orthoSettings(uint32_t estimator, uint32_t filter, uint32_t weight, uint32_t seed,
                             uint32_t residualPoints = EMBER_RESIDUAL_POINTS_AUTO) {
  RenderSettings s;
  s.width = s.height = 16;
  double c = (kN - 1) * 0.5 * kH;  // centre of the box in world space
  s.camera.position = glm::vec3(float(c), float(c), 3.0f);
  s.camera.lookAt = glm::vec3(float(c), float(c), 0.0f);
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = 0.5f;     // rays stay a quarter of the box away from its sides
  s.estimator = estimator;
  s.filter = filter;
  s.combinedWeight = weight;
  s.seed = seed;
  s.residualPoints = residualPoints;
  return s;
}

using RunStats = test::MeanAndError;

RunStats runMany(const BrickGrid& grid, uint32_t estimator, uint32_t filter, uint32_t weight,
                 uint32_t residualPoints = EMBER_RESIDUAL_POINTS_AUTO) {
  std::vector<double> means;
  for (int r = 0; r < kRuns; ++r) {
    Renderer ren(test::gpuContext(), grid, orthoSettings(estimator, filter, weight, 1000u + uint32_t(r), residualPoints));
    ren.renderSamples(0, kSpp);
    EXPECT_EQ(ren.totals().nonFinite, 0u);
    means.push_back(test::filmMean(ren));
  }
  return test::meanOfRuns(means);
}

// float32 evaluation: a sample sums at most ~3 kN pieces, each with a few
// roundings of relative size 2^-24; 16 roundings per piece bound it.
double floatTolerance(double exact) { return 3.0 * kN * 16.0 * std::ldexp(1.0, -24) * std::fabs(exact); }

using Config = test::SegmentEstimator;
const auto& kConfigs = test::kSegmentEstimators;

// The profile as the GPU reads it after quantisation: decoded voxels on the
// ray axis (the field is constant across x and y).
Profile decodedProfile(const BrickGrid& g, const Profile& p) {
  auto at = [&g](int k) { return glm::dvec4(g.voxel(glm::ivec3(kN / 2, kN / 2, k) - g.originVoxel)); };
  (void)p;
  return Profile{[at](int k) { return at(k).x; }, [at](int k) { return at(k).y; }};
}

void expectUnbiased(const Profile& p, uint32_t filter, const std::function<double(const Profile&)>& exactOf,
                    const std::vector<uint32_t>& storages = {EMBER_STORAGE_FLOAT},
                    const std::vector<Config>& configs = {std::begin(kConfigs), std::end(kConfigs)},
                    uint32_t residualPoints = EMBER_RESIDUAL_POINTS_AUTO) {
  for (uint32_t storage : storages) {
    BrickGrid grid = buildBrickGrid(profileField(p), storage);
    double exact = exactOf(decodedProfile(grid, p));
    for (const Config& c : configs) {
      RunStats s = runMany(grid, c.estimator, filter, c.weight, residualPoints);
      double tol = 4.0 * s.standardError + floatTolerance(exact);
      EXPECT_NEAR(s.mean, exact, tol) << c.name << ", storage " << storage << ": standard error " << s.standardError;
    }
  }
}

const Profile kHomogeneous{[](int) { return 2.0; }, [](int) { return 1.0; }};
const Profile kDenseHomogeneous{[](int) { return 40.0; }, [](int) { return 3.0; }};
const Profile kOneAxis{[](int k) { return 0.5 + 3.0 * (1.0 + std::sin(0.7 * k)); },
                       [](int k) { return k % 4 == 0 ? 4.0 : 0.5 + 0.1 * k; }};

// Smoke before fire: the two bricks nearest the camera (voxels 16-31, and for
// trilinear their aprons) hold a varying sigma_t and no emission, so the residual
// estimator estimates its control term there from point pairs (emission.glsl).
const Profile kSmokeBeforeFire{[](int k) { return 1.0 + 4.0 * (1.0 + std::sin(0.9 * k)); },
                               [](int k) { return k >= 12 ? 0.0 : 2.0 + 0.2 * k; }};

// Emission beyond density: an emitting vacuum half (nearest the camera), then sigma_t = 8.
const Profile kEmittingVacuum{[](int k) { return k >= kN / 2 ? 0.0 : 8.0; }, [](int k) { return 1.0 + 0.05 * k; }};
// A small sigma_t in bricks that also hold sigma_t = 0 (dark, so the range starts
// at 0) and 30: u8 rounds it to 0 while its k_e stays positive.
const Profile kQuantisedToVacuum{[](int k) { return k % 8 == 3 ? 2e-3 : (k % 8 == 5 ? 0.0 : 30.0); },
                                 [](int k) { return k % 8 == 5 ? 0.0 : 2.0; }};

}  // namespace

// (u16 is covered by the 3D test, emission_beyond_density_test.cpp.)
TEST_F(GpuTest, EmissionWhereSigmaTIsZeroNearest) {
  expectUnbiased(kEmittingVacuum, EMBER_FILTER_NEAREST, exactNearest, {EMBER_STORAGE_FLOAT, EMBER_STORAGE_U8});
}

TEST_F(GpuTest, EmissionWhereSigmaTIsZeroTrilinear) {
  expectUnbiased(kEmittingVacuum, EMBER_FILTER_TRILINEAR, exactTrilinear, {EMBER_STORAGE_FLOAT});
}

TEST_F(GpuTest, EmissionWhereQuantisationZeroesSigmaT) {
  BrickGrid u8 = buildBrickGrid(profileField(kQuantisedToVacuum), EMBER_STORAGE_U8);
  ASSERT_EQ(decodedProfile(u8, kQuantisedToVacuum).sigmaT(3), 0.0) << "the case needs u8 to round sigma_t to 0";
  ASSERT_TRUE(u8.hasVacuumEmission(EMBER_FILTER_NEAREST));
  expectUnbiased(kQuantisedToVacuum, EMBER_FILTER_NEAREST, exactNearest, {EMBER_STORAGE_U8});
}

// Negative control: without the vacuum flags the point and majorant-weighted
// estimators read the emitting vacuum only through collisions (issue 11: -80%),
// and the test above must see it.
TEST_F(GpuTest, PointTermInEmittingVacuumIsDetected) {
  BrickGrid grid = buildBrickGrid(profileField(kEmittingVacuum), EMBER_STORAGE_FLOAT);
  test::dropVacuumEmissionFlags(grid);
  double exact = exactNearest(decodedProfile(grid, kEmittingVacuum));
  for (const Config& c : {kConfigs[0], kConfigs[2]}) {
    RunStats s = runMany(grid, c.estimator, EMBER_FILTER_NEAREST, c.weight);
    EXPECT_GT(std::fabs(s.mean - exact), 4.0 * s.standardError + floatTolerance(exact)) << c.name;
  }
}

// A walk cut by max_steps is counted (a silent cut biased the sample before),
// and the largest sample is reported.
TEST_F(GpuTest, WalksCutByTheStepLimitAreCounted) {
  // A majorant of 1000 over sigma_t = 0.01: hundreds of null collisions per walk.
  const Profile spiky{[](int k) { return k % 8 == 0 ? 1000.0 : 0.01; }, [](int) { return 1.0; }};
  BrickGrid grid = buildBrickGrid(profileField(spiky), EMBER_STORAGE_FLOAT);
  for (uint32_t maxSteps : {4u, 1u << 26}) {
    RenderSettings s = orthoSettings(EMBER_ESTIMATOR_LINE, EMBER_FILTER_NEAREST, 0, 3);
    s.maxSteps = maxSteps;
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 4);
    FilmTotals t = r.totals();
    if (maxSteps == 4u) EXPECT_GT(t.cutWalks, 0u);
    else EXPECT_EQ(t.cutWalks, 0u);
    // At least the brightest pixel mean, at most what a line sample can be:
    // int_0^1 k_e = 1 along the ray (plus float rounding).
    Image img = r.readImage();
    float brightest = 0;
    for (auto& p : img.rgb) brightest = std::max(brightest, p[0]);
    EXPECT_GE(t.largestSample, brightest);
    EXPECT_LE(t.largestSample, 1.0f + float(floatTolerance(1.0)));
  }
}

TEST_F(GpuTest, HomogeneousBoxMatchesClosedForm) {
  // L = (k_e / sigma_t)(1 - exp(-sigma_t d)) with d = 1.
  double exact = 1.0 / 2.0 * -std::expm1(-2.0);
  EXPECT_NEAR(exactNearest(kHomogeneous), exact, 1e-12);
  expectUnbiased(kHomogeneous, EMBER_FILTER_NEAREST, [exact](const Profile&) { return exact; });
}

TEST_F(GpuTest, DenseHomogeneousBoxMatchesClosedForm) {
  double exact = 3.0 / 40.0 * -std::expm1(-40.0);
  expectUnbiased(kDenseHomogeneous, EMBER_FILTER_NEAREST, [exact](const Profile&) { return exact; });
}

// Quantised storages: the exact value of the decoded voxels, so the GPU's
// decode is checked against the host's.
TEST_F(GpuTest, OneAxisVolumeNearestMatchesPerVoxelSum) {
  expectUnbiased(kOneAxis, EMBER_FILTER_NEAREST, exactNearest,
                 {EMBER_STORAGE_FLOAT, EMBER_STORAGE_U16, EMBER_STORAGE_U8});
}

TEST_F(GpuTest, OneAxisVolumeTrilinearMatchesQuadrature) {
  expectUnbiased(kOneAxis, EMBER_FILTER_TRILINEAR, exactTrilinear, {EMBER_STORAGE_FLOAT, EMBER_STORAGE_U8});
}

// The residual form with every brick integrated from a pair of points
// (integrator.residual_points "everywhere"; the camera segment is exact under
// "auto" without scattering): bricks without emission in front of emitting
// ones, and the varying one-axis profile. The other estimators have no such branch.
TEST_F(GpuTest, ResidualFromPointPairsMatchesExactValues) {
  const std::vector<Config> residual = {kConfigs[4]};
  ASSERT_EQ(residual[0].weight, uint32_t(EMBER_WEIGHT_RESIDUAL));
  const uint32_t points = EMBER_RESIDUAL_POINTS_EVERYWHERE;
  expectUnbiased(kSmokeBeforeFire, EMBER_FILTER_NEAREST, exactNearest, {EMBER_STORAGE_FLOAT}, residual, points);
  expectUnbiased(kSmokeBeforeFire, EMBER_FILTER_TRILINEAR, exactTrilinear, {EMBER_STORAGE_FLOAT, EMBER_STORAGE_U8}, residual,
                 points);
  expectUnbiased(kOneAxis, EMBER_FILTER_NEAREST, exactNearest, {EMBER_STORAGE_U16}, residual, points);
  expectUnbiased(kOneAxis, EMBER_FILTER_TRILINEAR, exactTrilinear, {EMBER_STORAGE_FLOAT}, residual, points);
}

// Negative control: a majorant below sigma_t biases delta tracking, and the
// test above must be able to see it.
TEST_F(GpuTest, MajorantBelowDensityIsDetected) {
  BrickGrid grid = buildBrickGrid(profileField(kHomogeneous), EMBER_STORAGE_FLOAT, 0.5f);
  double exact = 1.0 / 2.0 * -std::expm1(-2.0);
  RunStats s = runMany(grid, EMBER_ESTIMATOR_POINT, EMBER_FILTER_NEAREST, 0);
  EXPECT_GT(std::fabs(s.mean - exact), 4.0 * s.standardError + floatTolerance(exact));
}

// The exact integrator (no scattering): deterministic, so one sample per pixel
// must match the exact value to 1e-5 relative.
namespace {

double exactRender(const BrickGrid& grid, uint32_t filter) {
  Renderer ren(test::gpuContext(), grid, orthoSettings(EMBER_ESTIMATOR_EXACT, filter, 0, 7));
  ren.renderSamples(0, 1);
  EXPECT_EQ(ren.totals().nonFinite, 0u);
  return test::filmMean(ren);
}

// k_e proportional to sigma_t (k_e = c sigma_t everywhere) gives L = c (1 - T)
// for any profile and any filter: an exact value at every density.
Profile proportional(double scale, double c) {
  return Profile{[=](int k) { return scale * (0.5 + 3.0 * (1.0 + std::sin(0.7 * k))); },
                 [=](int k) { return c * scale * (0.5 + 3.0 * (1.0 + std::sin(0.7 * k))); }};
}

}  // namespace

TEST_F(GpuTest, ExactIntegratorMatchesClosedFormsAndQuadrature) {
  struct Case {
    Profile p;
    uint32_t filter;
    std::function<double(const Profile&)> exact;
    const char* name;
  };
  std::vector<Case> cases = {
      {kHomogeneous, EMBER_FILTER_NEAREST, exactNearest, "homogeneous box, nearest"},
      {kDenseHomogeneous, EMBER_FILTER_NEAREST, exactNearest, "dense box, nearest"},
      {kOneAxis, EMBER_FILTER_NEAREST, exactNearest, "one-axis, nearest"},
      {kOneAxis, EMBER_FILTER_TRILINEAR, exactTrilinear, "one-axis, trilinear"},
      {kDenseHomogeneous, EMBER_FILTER_TRILINEAR, exactTrilinear, "dense box, trilinear"},
  };
  for (double scale : {1e-4, 1.0, 100.0, 3e4}) {
    for (uint32_t filter : {uint32_t(EMBER_FILTER_NEAREST), uint32_t(EMBER_FILTER_TRILINEAR)}) {
      // Optical depth of the whole ray: scale * sum_k (0.5 + 3 (1 + sin 0.7k)) / kN.
      cases.push_back({proportional(scale, 0.5), filter,
                       [](const Profile& p) {
                         double tau = 0;
                         for (int k = 0; k < kN; ++k) tau += p.sigmaT(k) * kH;
                         return 0.5 * -std::expm1(-tau);
                       },
                       filter == EMBER_FILTER_NEAREST ? "k_e = sigma_t / 2, nearest" : "k_e = sigma_t / 2, trilinear"});
    }
  }
  for (const Case& c : cases) {
    BrickGrid grid = buildBrickGrid(profileField(c.p), EMBER_STORAGE_FLOAT);
    double exact = c.exact(decodedProfile(grid, c.p));
    double got = exactRender(grid, c.filter);
    EXPECT_NEAR(got, exact, 1e-5 * std::fabs(exact)) << c.name << ", sigma_t(0) = " << c.p.sigmaT(0);
  }
}

// Emission conventions (docs/design.md) on an emission-absorption slab read from
// a VDB: k_e = Le gives L = (Le / sigma_t)(1 - e^{-sigma_t d}); k_e = sigma_a Le
// (albedo 0) gives L = Le (1 - e^{-sigma_t d}). d = 1 (16 voxels of 1/16).
TEST_F(GpuTest, EmissionConventionsOnASlabMatchClosedForms) {
  auto dir = std::filesystem::temp_directory_path() / "ember_gpu_conventions";
  std::filesystem::create_directories(dir);
  BoxParams p;
  p.size = 16;
  p.voxelSize = 1.0f / 16;
  p.density = 0.75f;
  p.emission = 2.0f;
  writeBoxVdb(dir / "slab.vdb", p);
  for (EmissionWeighting w : {EmissionWeighting::None, EmissionWeighting::Absorption}) {
    VolumeSpec spec;
    spec.file = dir / "slab.vdb";
    spec.sigmaTScale = 4.0f;  // sigma_t = 3
    spec.emission.mode = EmissionMode::Grid;
    spec.emission.grid = "emission";
    spec.emission.weighting = w;
    BrickGrid grid = buildBrickGrid(loadVolumeField(spec, [](const std::string&) {}), EMBER_STORAGE_FLOAT);
    RenderSettings s;
    s.width = s.height = 8;
    s.camera.position = {0.47f, 0.47f, 3.0f};
    s.camera.lookAt = {0.47f, 0.47f, 0.0f};
    s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
    s.camera.orthoHeight = 0.5f;
    s.filter = EMBER_FILTER_NEAREST;
    s.estimator = EMBER_ESTIMATOR_EXACT;
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 1);
    const double sigma = 3.0, le = 2.0, opacity = -std::expm1(-sigma * 1.0);
    const double exact = w == EmissionWeighting::None ? le / sigma * opacity : le * opacity;
    const double other = w == EmissionWeighting::None ? le * opacity : le / sigma * opacity;
    EXPECT_NEAR(test::filmMean(r), exact, 1e-5 * exact) << (w == EmissionWeighting::None ? "none" : "absorption");
    // Negative control: the other convention's closed form is far outside that tolerance.
    EXPECT_GT(std::fabs(test::filmMean(r) - other), 1e-5 * other);
  }
}
