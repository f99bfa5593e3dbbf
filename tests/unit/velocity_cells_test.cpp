// Velocity blur's cells (volume/motion/velocity_cells.h): the margin covers the motion
// radius, speeds are clamped as asked, and emission sampling p_V can draw every
// cell where the blurred emission can be non-zero at some time in the shutter.
#include <gtest/gtest.h>

#include <cmath>

#include "sampling/alias_table.h"
#include "volume/bricks/brick_grid.h"
#include "volume/motion/velocity_cells.h"

using namespace ember;

namespace {

// An emitting ball of radius 6 voxels in a 40^3 field: few emitting bricks.
BrickGrid emittingBall() {
  return buildBrickGrid(makeVolumeField(glm::ivec3(40), [](glm::ivec3 v) {
    const float r = glm::length(glm::vec3(v) - glm::vec3(19.5f));
    return r < 6.0f ? glm::vec4(2.0f, 1.0f, 0.5f, 0.25f) : glm::vec4(0.0f);
  }), EMBER_STORAGE_FLOAT);
}

// A swirl about the ball's z axis plus a drift along x (local index units per frame).
glm::dvec3 swirl(glm::dvec3 p) {
  const glm::dvec3 q = p - glm::dvec3(27.5);  // local = VDB + 8 (one brick of table margin)
  return glm::dvec3(10.0 - 0.8 * q.y, 0.8 * q.x, 0.0);
}

// Cells where a point of the cell's region, shifted back by v t for some t in the
// shutter, lies in an emitting static brick's region, but p_V is 0 there.
uint64_t undrawableEmittingCells(const BrickGrid& grid, const VelocityCells& cells, glm::vec2 shutter) {
  uint64_t missing = 0;
  const glm::ivec3 dims(cells.dims);
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        const gpu::VelocityCell& cell = cells.cells[size_t(x + dims.x * (y + dims.y * z))];
        if (cell.emission_pdf > 0.0f) continue;
        const glm::ivec3 c = cells.cellMin + glm::ivec3(x, y, z);
        bool emits = false;
        for (int k = 0; k <= 16 && !emits; ++k) {
          const float t = shutter.x + (shutter.y - shutter.x) * float(k) / 16.0f;
          for (int i = 0; i < 64 && !emits; ++i) {
            const glm::vec3 p = glm::vec3(c * 8) - 0.5f + 8.0f * (glm::vec3(i & 3, (i >> 2) & 3, i >> 4) + 0.5f) / 4.0f;
            const glm::vec3 q = p - cell.velocity * t;
            const glm::ivec3 b = glm::ivec3(glm::floor(q + 0.5f)) >> 3;
            emits = grid.table.inside(b) && grid.table.at(b).emission_bound > 0.0f;
          }
        }
        missing += emits;
      }
  return missing;
}

}  // namespace

TEST(VelocityCells, TheMarginCoversTheMotionRadius) {
  const BrickGrid grid = emittingBall();
  VelocityCellOptions o;
  o.shutter = glm::vec2(-0.5f, 0.25f);
  const VelocityCells cells = buildVelocityCells(grid, swirl, o);
  EXPECT_TRUE(cells.moves());
  EXPECT_NEAR(cells.radius, cells.maxSpeed * 0.5, 1e-9);
  EXPECT_EQ(cells.marginBricks, int(std::ceil(cells.radius / 8.0)));
  EXPECT_EQ(cells.dims, grid.table.dims + glm::uvec3(2 * cells.marginBricks));
  // Margin cells never exceed the table's largest speed (the radius holds for them).
  for (const gpu::VelocityCell& c : cells.cells) EXPECT_LE(glm::length(c.velocity), cells.maxSpeed * (1 + 1e-6));
  EXPECT_GT(cells.clampedCells, 0u) << "the swirl grows outward: some margin cells are bounded";
  // The box the cells cover, in local index space.
  EXPECT_EQ(cells.boundsMin(), glm::vec3(-8.0f * cells.marginBricks - 0.5f));
}

TEST(VelocityCells, MaxSpeedClampsAndIsReported) {
  const BrickGrid grid = emittingBall();
  VelocityCellOptions o;
  o.shutter = glm::vec2(0.0f, 1.0f);
  o.maxSpeed = 5.0;
  const VelocityCells cells = buildVelocityCells(grid, swirl, o);
  EXPECT_NEAR(cells.maxSpeed, 5.0, 1e-6);
  EXPECT_GT(cells.rawMaxSpeed, 10.0);
  EXPECT_GT(cells.clampedCells, 0u);
  EXPECT_EQ(cells.marginBricks, 1);  // radius 5 voxels
}

TEST(VelocityCells, StillVelocityOrAClosedShutterAtZeroDoesNotMove) {
  const BrickGrid grid = emittingBall();
  VelocityCellOptions o;
  o.shutter = glm::vec2(0.0f, 1.0f);
  EXPECT_FALSE(buildVelocityCells(grid, [](glm::dvec3) { return glm::dvec3(0.0); }, o).moves());
  o.shutter = glm::vec2(0.0f);
  const VelocityCells closed = buildVelocityCells(grid, swirl, o);
  EXPECT_FALSE(closed.moves());
  EXPECT_EQ(closed.marginBricks, 0);
}

// p_V covers every cell the blurred emission reaches, and is a distribution:
// the alias table realises the cells' probabilities.
TEST(VelocityCells, EveryCellTheBlurredEmissionReachesCanBeDrawn) {
  const BrickGrid grid = emittingBall();
  VelocityCellOptions o;
  o.shutter = glm::vec2(-0.5f, 0.5f);
  const VelocityCells cells = buildVelocityCells(grid, swirl, o);
  EXPECT_EQ(undrawableEmittingCells(grid, cells, o.shutter), 0u);
  uint64_t emitting = 0;
  for (const auto& c : cells.cells) emitting += c.emission_pdf > 0.0f;
  EXPECT_EQ(emitting, cells.emittingCells);
  // More cells than the static emitting bricks: the sweep.
  uint64_t staticEmitting = 0;
  for (const auto& h : grid.table.headers) staticEmitting += h.emission_pdf > 0.0f;
  EXPECT_GT(cells.emittingCells, staticEmitting);
  // Realised probabilities: p_V * brick volume per cell, summing to 1.
  std::vector<uint32_t> indices;
  for (size_t i = 0; i < cells.cells.size(); ++i)
    if (cells.cells[i].emission_pdf > 0.0f) indices.push_back(uint32_t(i));
  const std::vector<double> p = aliasRealisedProbabilities(cells.emission, indices);
  double sum = 0;
  for (size_t k = 0; k < indices.size(); ++k) {
    sum += p[k];
    EXPECT_NEAR(cells.cells[indices[k]].emission_pdf * grid.brickWorldVolume, p[k], 1e-6 * p[k]);
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
}

// Negative control: p_V left on the static bricks misses cells the emission sweeps into.
TEST(VelocityCells, UndilatedEmissionSamplingIsDetected) {
  const BrickGrid grid = emittingBall();
  VelocityCellOptions o;
  o.shutter = glm::vec2(-0.5f, 0.5f);
  o.dilateEmission = false;
  EXPECT_GT(undrawableEmittingCells(grid, buildVelocityCells(grid, swirl, o), o.shutter), 0u);
}
