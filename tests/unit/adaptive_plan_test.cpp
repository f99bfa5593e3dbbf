// Adaptive sampling's plan (render/adaptive_sampling.h): per tile the count
// that minimises the time sum P_t c_t n_t under the error target
// sum P_t v_t / n_t <= P E^2, within its bounds, on the sample grid.
#include <gtest/gtest.h>

#include <cmath>

#include "render/adaptive_sampling.h"

using namespace ember;

namespace {

double planError(const std::vector<TileNoise>& tiles, const std::vector<uint32_t>& n) {
  double e = 0, p = 0;
  for (size_t i = 0; i < tiles.size(); ++i) e += tiles[i].pixels * tiles[i].v / n[i], p += tiles[i].pixels;
  return std::sqrt(e / p);
}

double planTime(const std::vector<TileNoise>& tiles, const std::vector<uint32_t>& n) {
  double t = 0;
  for (size_t i = 0; i < tiles.size(); ++i) t += tiles[i].pixels * tiles[i].cost * n[i];
  return t;
}

}  // namespace

TEST(AdaptivePlan, SampleGridHasEightCountsAnOctaveAndHoldsItsInput) {
  EXPECT_EQ(roundUpToSampleGrid(1), 1u);
  EXPECT_EQ(roundUpToSampleGrid(15), 15u);
  EXPECT_EQ(roundUpToSampleGrid(16), 16u);
  EXPECT_EQ(roundUpToSampleGrid(17), 18u);
  EXPECT_EQ(roundUpToSampleGrid(33), 36u);
  EXPECT_EQ(roundUpToSampleGrid(1000), 1024u);
  EXPECT_EQ(roundUpToSampleGrid(1025), 1152u);
  for (uint64_t n = 1; n < 100000; n = n * 5 / 4 + 1) {
    const uint32_t g = roundUpToSampleGrid(n);
    EXPECT_GE(g, n);
    EXPECT_LE(g, n + n / 8 + 1) << n;  // at most 12.5% more
    EXPECT_EQ(roundUpToSampleGrid(g), g);
  }
}

TEST(AdaptivePlan, EqualTilesGetTheUniformCount) {
  // v = 0.04 at one sample: 0.01 needs 400 samples (rounded up to the grid: 416).
  std::vector<TileNoise> tiles(10, TileNoise{256, 0.04, 1.0, 16});
  const auto n = planTileSamples(tiles, 0.01, 1u << 20);
  for (uint32_t k : n) EXPECT_EQ(k, 416u);
  EXPECT_LE(planError(tiles, n), 0.01);
}

TEST(AdaptivePlan, CountsFollowTheSquareRootOfNoiseOverCostAndMeetTheTarget) {
  std::vector<TileNoise> tiles{{256, 0.16, 1.0, 1}, {256, 0.01, 1.0, 1}, {256, 0.04, 4.0, 1}, {128, 0.04, 1.0, 1}};
  const auto n = planTileSamples(tiles, 0.02, 1u << 20);
  EXPECT_LE(planError(tiles, n), 0.02);
  // Lagrange: n_t ~ sqrt(v_t / c_t) (within the grid's rounding).
  EXPECT_NEAR(double(n[0]) / n[1], 4.0, 0.5);
  EXPECT_NEAR(double(n[0]) / n[2], 4.0, 0.5);
  EXPECT_NEAR(double(n[0]) / n[3], 2.0, 0.25);
  // It beats the uniform count that meets the same target.
  double mean = 0, pixels = 0;
  for (auto& t : tiles) mean += t.pixels * t.v, pixels += t.pixels;
  const uint32_t u = uint32_t(std::ceil(mean / pixels / (0.02 * 0.02)));
  const std::vector<uint32_t> uniform(tiles.size(), u);
  EXPECT_LE(planError(tiles, uniform), 0.02 * 1.0001);
  EXPECT_LT(planTime(tiles, n), 0.8 * planTime(tiles, uniform));
  // And no other plan meeting the target is faster: moving samples between
  // two tiles at equal error costs time (a local check of the optimum).
  for (size_t i = 0; i < tiles.size(); ++i)
    for (size_t j = 0; j < tiles.size(); ++j) {
      if (i == j) continue;
      std::vector<uint32_t> m = n;
      m[i] = uint32_t(m[i] * 1.25);
      // The fewest samples of j that keep the error at the target.
      const double spare = 0.02 * 0.02 * 896 - (planError(tiles, m) * planError(tiles, m) * 896 - tiles[j].pixels * tiles[j].v / m[j]);
      if (spare <= 0) continue;
      m[j] = uint32_t(std::ceil(tiles[j].pixels * tiles[j].v / spare));
      EXPECT_GE(planTime(tiles, m), planTime(tiles, n) * 0.97) << i << " " << j;
    }
}

TEST(AdaptivePlan, BoundsAreKept) {
  // Noise-free tiles get their least; a tile holding samples keeps them; the cap holds.
  std::vector<TileNoise> tiles{{256, 0.0, 1.0, 16}, {256, 0.04, 1.0, 1000}, {256, 1e6, 1.0, 16}};
  const auto n = planTileSamples(tiles, 0.01, 4096);
  EXPECT_EQ(n[0], 16u);
  EXPECT_GE(n[1], 1000u);
  EXPECT_EQ(n[2], 4096u);
  // Out of reach: every noisy tile at the cap.
  const auto capped = planTileSamples({{256, 1.0, 1.0, 16}, {256, 1.0, 3.0, 16}}, 1e-4, 256);
  EXPECT_EQ(capped[0], 256u);
  EXPECT_EQ(capped[1], 256u);
}
