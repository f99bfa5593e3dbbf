// The sparse brick table (volume/bricks/brick_table.h): what it stores and what a
// lookup returns, against the dense table it stands for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <random>

#include "shared/bindings.h"
#include "volume/bricks/brick_grid.h"
#include "volume/bricks/brick_table.h"
#include "volume/vdb/procedural.h"

using namespace ember;

namespace {

bool sameHeader(const gpu::BrickHeader& a, const gpu::BrickHeader& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

// Nodes of 4^3 bricks holding at least one header other than the empty one, by brute force over a dense table.
uint64_t nodesWithContent(glm::uvec3 dims, const std::function<gpu::BrickHeader(glm::ivec3)>& header) {
  const glm::uvec3 nd = gpu::brick_node_dims(dims);
  std::vector<bool> used(size_t(nd.x) * nd.y * nd.z, false);
  for (uint32_t z = 0; z < dims.z; ++z)
    for (uint32_t y = 0; y < dims.y; ++y)
      for (uint32_t x = 0; x < dims.x; ++x)
        if (!sameHeader(header(glm::ivec3(x, y, z)), emptyBrickHeader()))
          used[gpu::brick_node_index(nd, glm::ivec3(x, y, z))] = true;
  return uint64_t(std::count(used.begin(), used.end(), true));
}

}  // namespace

TEST(BrickTable, EveryLookupReturnsTheDenseHeaderAndEmptyNodesShareOne) {
  // Dimensions that are not multiples of the node size, a few distinct headers.
  const glm::uvec3 dims(9, 5, 7);
  std::vector<gpu::BrickHeader> dense(size_t(dims.x) * dims.y * dims.z, emptyBrickHeader());
  std::mt19937 rng(3);
  for (int k = 0; k < 12; ++k) {
    gpu::BrickHeader& h = dense[rng() % dense.size()];
    h.voxel_block = uint32_t(k);
    h.sigma_t_majorant = float(k + 1);
  }
  BrickTable t = BrickTable::fromDense(dims, dense);
  const uint64_t expected = nodesWithContent(dims, [&](glm::ivec3 b) { return dense[b.x + dims.x * (b.y + dims.y * size_t(b.z))]; });
  EXPECT_EQ(t.storedNodes(), expected);
  EXPECT_EQ(t.headers.size(), (expected + 1) * EMBER_BRICK_NODE_BRICKS);
  EXPECT_LT(expected, t.nodes.size()) << "the test needs an empty node";
  for (uint32_t i = 0; i < dense.size(); ++i) {
    const glm::ivec3 b = t.coord(i);
    ASSERT_TRUE(sameHeader(t.at(b), dense[i])) << "brick " << b.x << "," << b.y << "," << b.z;
  }
  for (uint32_t first : t.nodes) {
    ASSERT_EQ(first % EMBER_BRICK_NODE_BRICKS, 0u);
    ASSERT_LE(first + EMBER_BRICK_NODE_BRICKS, t.headers.size());
  }
  for (int k = 0; k < EMBER_BRICK_NODE_BRICKS; ++k) EXPECT_TRUE(sameHeader(t.headers[size_t(k)], emptyBrickHeader()));
  const auto empty = std::find(t.nodes.begin(), t.nodes.end(), 0u);
  ASSERT_NE(empty, t.nodes.end());
  const glm::uvec3 nd = t.nodeDims();
  const uint32_t n = uint32_t(empty - t.nodes.begin());
  const glm::ivec3 inEmpty = glm::ivec3(n % nd.x, (n / nd.x) % nd.y, n / (nd.x * nd.y)) * EMBER_BRICK_NODE_SIZE;
  EXPECT_THROW(t.stored(inEmpty), std::logic_error) << "the shared empty node must not be writable";
}

TEST(BrickTable, AVolumeWithEmptyStretchesStoresOnlyItsNodesWithContent) {
  // Two voxels at opposite corners: the table spans 34x6x6 bricks (9x2x2 nodes), the bricks between them are empty.
  BrickGrid g = buildBrickGrid(makeVolumeField(glm::ivec3(256, 32, 32),
                                               [](glm::ivec3 v) {
                                                 const bool corner = v == glm::ivec3(0) || v == glm::ivec3(255, 31, 31);
                                                 return glm::vec4(corner ? 1.0f : 0.0f);
                                               }),
                               EMBER_STORAGE_FLOAT);
  const uint64_t expected = nodesWithContent(g.table.dims, [&](glm::ivec3 b) { return g.table.at(b); });
  EXPECT_EQ(g.table.storedNodes(), expected);
  EXPECT_LE(expected, 16u);
  EXPECT_EQ(g.table.nodes.size(), 36u);
  EXPECT_LT(g.stats.headerBytes, g.stats.denseHeaderBytes / 2);
  // The emission pdf is written into the stored nodes' headers.
  double total = 0;
  for (auto& s : g.emission) total += double(g.table.at(g.table.coord(s.own)).emission_pdf) * g.brickWorldVolume;
  EXPECT_NEAR(total, 1.0, 1e-5);
}
