// Transform and velocity blur (issue 16, scene/motion.h, volume/motion/velocity_cells.h):
// a homogeneous emitting box that moves or rotates over the shutter (by
// transform keys, or advected by a velocity field), rendered by every estimator and the exact
// integrator, against the time-averaged radiance computed on the host (closed
// form per time, integrated over the shutter and the film). Tolerance: 4
// standard errors of independent runs plus float32 evaluation plus the host
// quadrature's own error (the difference of two resolutions).
#include <cmath>
#include <functional>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/segment_estimators.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/procedural.h"
#include "volume/motion/velocity_cells.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kRuns = 16;
constexpr uint32_t kSpp = 16;
constexpr int kN = 32;                       // voxels per axis: a unit cube centred at the origin
constexpr double kSigma = 2.0, kEmission = 1.0;
constexpr double kHalfFilm = 0.25;           // the film sees x, y in [-0.25, 0.25]

BrickGrid unitBox() {
  const float h = 1.0f / kN;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f + 0.5f * h)) * glm::scale(glm::mat4(1.0f), glm::vec3(h));
  return buildBrickGrid(makeVolumeField(glm::ivec3(kN), [](glm::ivec3) {
    return glm::vec4(float(kSigma), float(kEmission), float(0.5 * kEmission), float(0.25 * kEmission));
  }, m), EMBER_STORAGE_FLOAT);
}

// Radiance of a ray through `chord` world units of the box.
double boxRadiance(double chord) { return kEmission / kSigma * -std::expm1(-kSigma * chord); }

RenderSettings orthoSettings(uint32_t estimator, uint32_t weight, uint32_t seed) {
  RenderSettings s;
  s.width = s.height = 16;
  s.camera.position = glm::vec3(0.0f, 0.0f, 3.0f);
  s.camera.lookAt = glm::vec3(0.0f);
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = float(2 * kHalfFilm);
  s.filter = EMBER_FILTER_NEAREST;  // the box's faces are sharp: closed forms hold exactly
  s.estimator = estimator;
  s.combinedWeight = weight;
  s.seed = seed;
  return s;
}

TransformKey key(float time, glm::vec3 translate, glm::vec3 rotateDeg = glm::vec3(0.0f)) {
  TransformKey k;
  k.time = time;
  k.translate = translate;
  k.rotateDeg = rotateDeg;
  return k;
}

test::MeanAndError runMany(const BrickGrid& grid, uint32_t estimator, uint32_t weight, glm::vec2 shutter,
                           const std::vector<TransformKey>& keys, std::shared_ptr<const VelocityCells> velocity = nullptr,
                           float filmX = 0.0f) {
  std::vector<double> means;
  for (int r = 0; r < kRuns; ++r) {
    RenderSettings s = orthoSettings(estimator, weight, 2000u + uint32_t(r));
    s.camera.position.x = s.camera.lookAt.x = filmX;  // the film sees x in filmX + [-kHalfFilm, kHalfFilm]
    s.camera.shutter = shutter;
    s.transformKeys = keys;
    s.velocity = velocity;
    Renderer ren(test::gpuContext(), grid, s);
    ren.renderSamples(0, kSpp);
    EXPECT_EQ(ren.totals().nonFinite, 0u);
    EXPECT_EQ(ren.totals().aboveMajorant, 0u) << "a velocity-blurred lookup above its cell's majorant";
    means.push_back(test::filmMean(ren));
  }
  return test::meanOfRuns(means);
}

// Midpoint rule over x in the film and t in [0, 1] of radiance(x, t) (the film
// mean: every row sees the same), at n x n points.
double filmTimeAverage(const std::function<double(double, double)>& radiance, int n) {
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      sum += radiance(-kHalfFilm + 2 * kHalfFilm * (i + 0.5) / n, (j + 0.5) / n);
  return sum / (double(n) * n);
}

// Velocity cells of `grid` for a velocity field given at world positions (world units per frame; the box's
// index units are 1/kN world units, so local index velocity = kN * world velocity).
std::shared_ptr<const VelocityCells> velocityCells(const BrickGrid& grid, glm::vec2 shutter,
                                                   const std::function<glm::dvec3(glm::dvec3)>& worldVelocity,
                                                   bool growMargin = true) {
  const glm::dmat4 worldFromLocal(grid.info.world_from_index);
  VelocityCellOptions o;
  o.shutter = shutter;
  o.growMargin = growMargin;
  return std::make_shared<const VelocityCells>(buildVelocityCells(grid, [&](glm::dvec3 local) {
    return double(kN) * worldVelocity(glm::dvec3(worldFromLocal * glm::dvec4(local, 1.0)));
  }, o));
}

// Every estimator and the exact integrator against `exact`, with the keys (or
// the velocity cells) over shutter [0, 1].
void expectUnbiased(const std::vector<TransformKey>& keys, double exact, double quadratureError,
                    const std::function<glm::dvec3(glm::dvec3)>& worldVelocity = {}) {
  const BrickGrid grid = unitBox();
  const double floatTol = 3.0 * kN * 16.0 * std::ldexp(1.0, -24) * exact;
  std::vector<test::SegmentEstimator> configs(std::begin(test::kSegmentEstimators), std::end(test::kSegmentEstimators));
  configs.push_back({EMBER_ESTIMATOR_EXACT, 0, "exact"});
  auto velocity = worldVelocity ? velocityCells(grid, glm::vec2(0.0f, 1.0f), worldVelocity) : nullptr;
  for (const auto& c : configs) {
    test::MeanAndError m = runMany(grid, c.estimator, c.weight, glm::vec2(0.0f, 1.0f), keys, velocity);
    EXPECT_NEAR(m.mean, exact, 4.0 * m.standardError + floatTol + quadratureError)
        << c.name << ": " << m.mean << " +- " << m.standardError << " against " << exact;
  }
}

// The box translated by (vx t, 0, 0): its slab x in [-0.5 + vx t, 0.5 + vx t] passes over the film.
double translatingRadiance(double vx, double x, double t) {
  const double c = vx * t;
  return (x >= c - 0.5 && x < c + 0.5) ? boxRadiance(1.0) : 0.0;
}

// The box rotated by theta about y, seen along z at offset x: the chord of a
// rotated unit square, by slab clipping in the square's frame.
double rotatedChord(double theta, double x) {
  const double c = std::cos(theta), s = std::sin(theta);
  // World (x, z) -> square frame: R(-theta). The ray: (x, z), z from +inf to -inf.
  const double ox = c * x, oz = s * x;     // R(-theta) (x, 0)
  const double dx = -s, dz = c;            // R(-theta) (0, 1)
  double lo = -1e30, hi = 1e30;
  auto slab = [&](double o, double d) {
    if (std::fabs(d) < 1e-15) {
      if (std::fabs(o) > 0.5) lo = 1e30;
      return;
    }
    double a = (-0.5 - o) / d, b = (0.5 - o) / d;
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  };
  slab(ox, dx);
  slab(oz, dz);
  return hi > lo ? hi - lo : 0.0;
}

}  // namespace

TEST_F(GpuTest, TranslatingBoxMatchesClosedForm) {
  // Half the box's width over the shutter: the film's left half is covered for part of it.
  const double vx = 0.5;
  const std::vector<TransformKey> keys{key(0.0f, glm::vec3(0.0f)), key(1.0f, glm::vec3(float(vx), 0.0f, 0.0f))};
  // The film mean in closed form: x uniform in [-h, h] (h = kHalfFilm), t uniform in
  // [0, 1]; the pixel at x is covered while vx t <= x + 0.5, i.e. always for x >= 0
  // (x + 0.5 >= 0.5 = vx), else for the fraction (x + 0.5) / vx of the shutter:
  // (int_{-h}^0 (x + 0.5) / vx dx + h) / 2h = 0.875 here.
  const double h = kHalfFilm;
  const double covered = ((0.5 * h - 0.5 * h * h) / vx + h) / (2 * h);
  const double exact = boxRadiance(1.0) * covered;
  const double quad = filmTimeAverage([&](double x, double t) { return translatingRadiance(vx, x, t); }, 2000);
  ASSERT_NEAR(quad, exact, 1e-3 * exact) << "the closed form and its quadrature disagree";
  expectUnbiased(keys, exact, 0.0);
}

TEST_F(GpuTest, RotatingBoxMatchesQuadrature) {
  // 60 degrees about y over the shutter: each ray's chord changes with time.
  const double turn = glm::radians(60.0);
  const std::vector<TransformKey> keys{key(0.0f, glm::vec3(0.0f)), key(1.0f, glm::vec3(0.0f), glm::vec3(0.0f, 60.0f, 0.0f))};
  auto radiance = [&](double x, double t) { return boxRadiance(rotatedChord(turn * t, x)); };
  const double fine = filmTimeAverage(radiance, 800), coarse = filmTimeAverage(radiance, 400);
  expectUnbiased(keys, fine, 2.0 * std::fabs(fine - coarse));
}

// Negative control: the same box rendered static at the shutter's open (the
// motion ignored) must miss the time average.
TEST_F(GpuTest, TransformBlurTestDetectsIgnoredMotion) {
  const std::vector<TransformKey> keys{key(0.0f, glm::vec3(0.0f)), key(1.0f, glm::vec3(0.5f, 0.0f, 0.0f))};
  const double exact = filmTimeAverage([&](double x, double t) { return translatingRadiance(0.5, x, t); }, 2000);
  test::MeanAndError m = runMany(unitBox(), EMBER_ESTIMATOR_LINE, 0, glm::vec2(0.0f), keys);
  EXPECT_GT(std::fabs(m.mean - exact), 4.0 * m.standardError + 1e-3 * exact) << m.mean << " against " << exact;
}

// No motion: a closed shutter or keys that do not move the volume render the
// very image of the static scene (motion specialised away, the same samples).
TEST_F(GpuTest, MotionlessKeysRenderTheStaticImageBitForBit) {
  const BrickGrid grid = unitBox();
  auto render = [&](glm::vec2 shutter, const std::vector<TransformKey>& keys) {
    RenderSettings s = orthoSettings(EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, 5);
    s.camera.shutter = shutter;
    s.transformKeys = keys;
    Renderer r(test::gpuContext(), grid, s);
    EXPECT_EQ(frameEffects(s, grid) & EMBER_EFFECT_MOTION, 0u);
    r.renderSamples(0, 4);
    return r.readImage().rgb;
  };
  const auto reference = render(glm::vec2(0.0f), {});
  const std::vector<TransformKey> still{key(0.0f, glm::vec3(0.0f)), key(1.0f, glm::vec3(0.0f))};
  const std::vector<TransformKey> moving{key(0.0f, glm::vec3(0.0f)), key(1.0f, glm::vec3(0.5f, 0.0f, 0.0f))};
  EXPECT_EQ(render(glm::vec2(0.0f, 1.0f), still), reference) << "keys that do not move";
  EXPECT_EQ(render(glm::vec2(0.0f, 0.0f), moving), reference) << "a closed shutter";
  EXPECT_EQ(render(glm::vec2(0.0f, 1.0f), {key(0.0f, glm::vec3(0.0f))}), reference) << "one key";
}

// Velocity blur: the box advected by a uniform velocity field (0.5 world units
// per frame along x, everywhere: the field at t is the box moved by v t) must
// give the translating box's closed form, for every estimator and exact.
TEST_F(GpuTest, AdvectedBoxMatchesClosedForm) {
  const double vx = 0.5, h = kHalfFilm;
  const double exact = boxRadiance(1.0) * ((0.5 * h - 0.5 * h * h) / vx + h) / (2 * h);
  expectUnbiased({}, exact, 0.0, [&](glm::dvec3) { return glm::dvec3(vx, 0.0, 0.0); });
}

// A sheared velocity field, v = (w z, 0, 0): each velocity cell (one brick,
// velocity constant in it: the mean at its octant centres, here the value at
// its centre) shifts its slice of the box by w z_c t, so a ray along -z at film
// x crosses covered and empty slices. The reference walks the cells' z slices
// on the host (the box's emission-absorption in closed form per slice) and
// integrates over film and shutter; every estimator and exact must match it.
TEST_F(GpuTest, ShearAdvectedBoxMatchesCellQuadrature) {
  const double w = 1.0;
  const BrickGrid grid = unitBox();
  const glm::dmat4 worldFromLocal(grid.info.world_from_index);
  auto zOf = [&](double local) { return (worldFromLocal * glm::dvec4(0.0, 0.0, local, 1.0)).z; };
  std::vector<std::pair<double, double>> slices;  // (z range inside the box, top first) of each cell layer
  for (int c = int(grid.table.dims.z) + 1; c >= -2; --c) {
    const double z0 = std::max(zOf(8.0 * c - 0.5), -0.5), z1 = std::min(zOf(8.0 * c + 7.5), 0.5);
    if (z1 > z0) slices.push_back({z0, z1});
  }
  auto radiance = [&](double x, double t) {
    double L = 0, T = 1;
    for (auto [z0, z1] : slices) {
      const double shift = w * 0.5 * (z0 + z1) * t;  // the cell's centre (cells lie wholly inside the box's z range)
      if (x - shift < -0.5 || x - shift >= 0.5) continue;
      const double len = z1 - z0;
      L += T * kEmission / kSigma * -std::expm1(-kSigma * len);
      T *= std::exp(-kSigma * len);
    }
    return L;
  };
  ASSERT_EQ(slices.size(), 4u) << "the box's 32 voxels are 4 cell layers";
  const double fine = filmTimeAverage(radiance, 2000), coarse = filmTimeAverage(radiance, 1000);
  expectUnbiased({}, fine, 2.0 * std::fabs(fine - coarse), [&](glm::dvec3 p) { return glm::dvec3(w * p.z, 0.0, 0.0); });
}

// Negative control: the advected box rendered with its velocity ignored misses the time average.
TEST_F(GpuTest, VelocityBlurTestDetectsIgnoredVelocity) {
  const double exact = filmTimeAverage([&](double x, double t) { return translatingRadiance(0.5, x, t); }, 2000);
  test::MeanAndError m = runMany(unitBox(), EMBER_ESTIMATOR_LINE, 0, glm::vec2(0.0f, 1.0f), {});
  EXPECT_GT(std::fabs(m.mean - exact), 4.0 * m.standardError + 1e-3 * exact) << m.mean << " against " << exact;
}

// Negative control of the margin: the box advected 1 world unit (32 voxels)
// along x, seen on a film beyond the brick table's edge (x in [0.65, 1.15]; the
// table ends at 0.75). With the margin grown by the motion radius the film
// matches the quadrature; with cells on the table alone the box is cut at its edge.
TEST_F(GpuTest, VelocityBlurTestDetectsAnUngrownMargin) {
  const BrickGrid grid = unitBox();
  const float filmX = 0.9f;
  const double exact = filmTimeAverage([&](double x, double t) { return translatingRadiance(1.0, x + filmX, t); }, 2000);
  auto v = [](glm::dvec3) { return glm::dvec3(1.0, 0.0, 0.0); };
  const double floatTol = 3.0 * kN * 16.0 * std::ldexp(1.0, -24) * exact;
  test::MeanAndError grown = runMany(grid, EMBER_ESTIMATOR_LINE, 0, glm::vec2(0.0f, 1.0f), {},
                                     velocityCells(grid, glm::vec2(0.0f, 1.0f), v), filmX);
  EXPECT_NEAR(grown.mean, exact, 4.0 * grown.standardError + floatTol) << "margin grown";
  test::MeanAndError cut = runMany(grid, EMBER_ESTIMATOR_LINE, 0, glm::vec2(0.0f, 1.0f), {},
                                   velocityCells(grid, glm::vec2(0.0f, 1.0f), v, false), filmX);
  EXPECT_GT(std::fabs(cut.mean - exact), 4.0 * cut.standardError + 1e-3 * exact) << cut.mean << " against " << exact;
}

// Negative control of the majorant check (lib/tracking.glsl): cells whose
// majorants are halved let lookups read above them, and the render counts
// them (the check the velocity tests above require to stay at zero can fail).
TEST_F(GpuTest, VelocityLookupsAboveTheCellMajorantAreCounted) {
  const BrickGrid grid = unitBox();
  auto cells = std::make_shared<VelocityCells>(*velocityCells(grid, glm::vec2(0.0f, 1.0f), [](glm::dvec3) { return glm::dvec3(0.5, 0.0, 0.0); }));
  for (gpu::VelocityCell& c : cells->cells) {
    c.sigma_t_majorant *= 0.5f;
    c.slice_majorant *= 0.5f;
  }
  RenderSettings s = orthoSettings(EMBER_ESTIMATOR_POINT, 0, 2000u);  // tracking ends every segment
  s.camera.shutter = glm::vec2(0.0f, 1.0f);
  s.velocity = cells;
  Renderer ren(test::gpuContext(), grid, s);
  ren.renderSamples(0, 4);
  EXPECT_GT(ren.totals().aboveMajorant, 0u);
}

// Zero velocity, or a shutter at frame time 0, renders the static image bit for
// bit (velocity specialised away), and velocity blur is named only when it moves lookups.
TEST_F(GpuTest, StillVelocityRendersTheStaticImageBitForBit) {
  const BrickGrid grid = unitBox();
  auto render = [&](glm::vec2 shutter, std::shared_ptr<const VelocityCells> velocity) {
    RenderSettings s = orthoSettings(EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, 5);
    s.camera.shutter = shutter;
    s.velocity = velocity;
    EXPECT_EQ(frameEffects(s, grid) & EMBER_EFFECT_VELOCITY, 0u);
    Renderer r(test::gpuContext(), grid, s);
    r.renderSamples(0, 4);
    return r.readImage().rgb;
  };
  const auto reference = render(glm::vec2(0.0f), nullptr);
  const auto zero = velocityCells(grid, glm::vec2(0.0f, 1.0f), [](glm::dvec3) { return glm::dvec3(0.0); });
  EXPECT_FALSE(zero->moves());
  EXPECT_EQ(render(glm::vec2(0.0f, 1.0f), zero), reference) << "zero velocity";
  const auto closed = velocityCells(grid, glm::vec2(0.0f), [](glm::dvec3) { return glm::dvec3(0.5, 0.0, 0.0); });
  EXPECT_FALSE(closed->moves());
  EXPECT_EQ(render(glm::vec2(0.0f), closed), reference) << "a shutter at frame time 0";
}
