// The emission distribution on the GPU: p_e(w) integrates to 1 over the sphere
// (from a point inside and one outside the volume), and bricks drawn from the
// alias table follow the pdf the estimators divide by (chi-square).
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/chi_square.h"
#include "support/gpu_fixture.h"
#include "support/probe.h"
#include "sampling/alias_table.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

BrickGrid emitter() {
  // Uneven emission over a 40^3 volume, non-uniform scale (world != index).
  return buildBrickGrid(makeVolumeField(glm::ivec3(40), [](glm::ivec3 v) {
    glm::vec3 p = glm::vec3(v) - 19.5f;
    float r = glm::length(p);
    float e = r < 18 ? (v.x > 25 ? 50.0f : 1.0f + 0.1f * float(v.y)) : 0.0f;
    return glm::vec4(1.0f, e, 0.5f * e, 0.2f * e);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(0.05f, 0.04f, 0.06f))), EMBER_STORAGE_FLOAT);
}

struct Probe {
  std::vector<float> pdf;
  std::vector<uint32_t> bricks;
};

// Runs emission_probe over (origin, direction, uniform bits) triples.
Probe runProbe(const BrickGrid& grid, const std::vector<glm::vec3>& origins, const std::vector<glm::vec3>& dirs,
               const std::vector<glm::uvec2>& bits) {
  std::vector<gpu::PathState> paths(dirs.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    paths[i].origin = origins[i % origins.size()];
    paths[i].direction = dirs[i];
    paths[i].pixel = bits[i].x;
    paths[i].sample_index = bits[i].y;
  }
  test::runProbe("emission_probe", gpu::FrameConstants{}, &grid, nullptr, paths);
  Probe p;
  for (auto& path : paths) {
    p.pdf.push_back(path.radiance.x);
    p.bricks.push_back(path.steps);
  }
  return p;
}

}  // namespace

// Monte Carlo over uniform directions: mean of 4 pi p_e(w) estimates the
// integral; it must lie within 4 standard errors of 1.
TEST_F(GpuTest, EmissionPdfIntegratesToOneOverTheSphere) {
  BrickGrid grid = emitter();
  const uint32_t n = 1 << 18;
  for (glm::vec3 x : {glm::vec3(0.9f, 0.8f, 1.1f), glm::vec3(-2.0f, 0.5f, 4.0f)}) {  // inside, outside
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<glm::vec3> dirs(n);
    std::vector<glm::uvec2> us(n, glm::uvec2(0u));
    for (auto& d : dirs) {
      float z = 1.0f - 2.0f * u(rng), phi = 2.0f * float(M_PI) * u(rng), s = std::sqrt(std::max(0.0f, 1.0f - z * z));
      d = {s * std::cos(phi), s * std::sin(phi), z};
    }
    Probe p = runProbe(grid, {x}, dirs, us);
    double sum = 0, sq = 0;
    for (float v : p.pdf) {
      double f = 4.0 * M_PI * v;
      sum += f;
      sq += f * f;
    }
    double mean = sum / n, se = std::sqrt((sq / n - mean * mean) / (n - 1));
    EXPECT_NEAR(mean, 1.0, 4.0 * se) << "from (" << x.x << ", " << x.y << ", " << x.z << "), standard error " << se;
  }
}

// Chi-square of bricks drawn by the GPU's alias table against the probabilities
// the estimators divide by (BrickHeader.emission_pdf times the brick volume).
TEST_F(GpuTest, EmissionBricksFollowTheirPdf) {
  BrickGrid grid = emitter();
  const uint32_t n = 1 << 18;
  std::mt19937 rng(11);
  std::vector<glm::vec3> dirs(n, glm::vec3(0, 0, 1));
  std::vector<glm::uvec2> bits(n);
  for (auto& v : bits) v = glm::uvec2(rng(), rng());
  Probe p = runProbe(grid, {glm::vec3(0.0f)}, dirs, bits);
  std::map<uint32_t, double> expected, observed;
  double total = 0;
  for (auto& e : grid.emission) {
    double prob = double(grid.table.at(grid.table.coord(e.own)).emission_pdf) * grid.brickWorldVolume;
    expected[e.own] = prob * n;
    total += prob;
  }
  EXPECT_NEAR(total, 1.0, 1e-5);
  for (uint32_t b : p.bricks) {
    ASSERT_TRUE(expected.count(b)) << "drew brick " << b << " outside the distribution";
    observed[b] += 1;
  }
  std::vector<double> o, e;
  for (auto& [b, count] : expected) {
    e.push_back(count);
    o.push_back(observed[b]);
  }
  test::ChiSquare c = test::chiSquare(o, e);
  EXPECT_TRUE(c.passes()) << c.statistic << " against " << c.limit << " at " << c.degreesOfFreedom << " degrees of freedom";
}

// The same on 2^20 bricks of log-normal power (issue 11: with a float CDF and a
// 24-bit uniform, most of them could never be drawn). The brick table is built
// directly (headers and alias table only: the probe reads nothing else), and
// 2^23 draws of the GPU's sampler are compared with the pdf the estimators
// divide by.
TEST_F(GpuTest, EmissionBricksFollowTheirPdfOnAMillionBricks) {
  BrickGrid grid;
  grid.info.brick_dims = glm::uvec3(128, 128, 64);
  grid.info.brick_count = 1u << 20;
  grid.info.index_from_world = grid.info.world_from_index = glm::mat4(1.0f);
  grid.info.bounds_min = grid.info.bounds_max = glm::vec3(0.0f);  // rays miss it: the probe's p_e is 0
  grid.brickWorldVolume = 1.0f;
  std::vector<gpu::BrickHeader> headers(grid.info.brick_count, gpu::BrickHeader{});
  std::mt19937_64 rng(21);
  std::lognormal_distribution<double> power(0.0, 3.0);
  std::vector<AliasEntry> entries(grid.info.brick_count);
  for (uint32_t i = 0; i < grid.info.brick_count; ++i) entries[i] = {i, power(rng)};
  AliasTable table = buildAliasTable(entries);
  grid.emission = table.slots;
  for (uint32_t i = 0; i < grid.info.brick_count; ++i) headers[i].emission_pdf = float(table.probability[i]);
  grid.table = BrickTable::fromDense(grid.info.brick_dims, headers);
  std::vector<double> observed(grid.info.brick_count, 0.0);
  const uint32_t batch = 1u << 20, batches = 8;
  std::mt19937 bits(12);
  for (uint32_t k = 0; k < batches; ++k) {
    std::vector<glm::uvec2> u(batch);
    for (auto& v : u) v = glm::uvec2(bits(), bits());
    Probe p = runProbe(grid, {glm::vec3(0.0f)}, std::vector<glm::vec3>(batch, glm::vec3(0, 0, 1)), u);
    for (uint32_t b : p.bricks) {
      ASSERT_LT(b, grid.info.brick_count);
      observed[b] += 1;
    }
  }
  std::vector<double> expected(grid.info.brick_count);
  for (uint32_t i = 0; i < grid.info.brick_count; ++i) expected[i] = double(headers[i].emission_pdf) * batch * batches;
  test::ChiSquare c = test::chiSquare(observed, expected);
  EXPECT_TRUE(c.passes()) << c.statistic << " against " << c.limit << " at " << c.degreesOfFreedom << " degrees of freedom";
  // Negative control: a pdf 3% off on alternate bricks (renormalised) must fail.
  double sum = 0;
  for (uint32_t i = 0; i < grid.info.brick_count; ++i) sum += expected[i] *= (i % 2 ? 0.97 : 1.03);
  for (double& e : expected) e *= double(batch) * batches / sum;
  EXPECT_FALSE(test::chiSquare(observed, expected).passes()) << "a 3% error in the pdf went unseen";
}
