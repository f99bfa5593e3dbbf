// The brick table: one header per brick of the volume's box (with one empty
// brick of margin per side), stored sparsely in two levels, as the shaders read
// it (shaders/lib/brick_grid.glsl, brick_at). A node of 4^3 bricks
// (shared/brick_layout.h) holds the index of its first header; a node whose
// bricks are all empty holds 0, and headers 0..63 are empty, shared by every such
// node. A lookup is one more dependent load than a dense table, of a top level
// small enough to stay cached (a 2048^3 box: 65^3 nodes, 1.1 MiB), and an
// explosion's empty corners cost no headers.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "shared/brick_layout.h"
#include "shared/gpu_types.h"

namespace ember {

// The header of a brick whose region reads only zeros: no block, no majorant,
// no emission, empty active boxes (what buildBrickGrid makes for one).
gpu::BrickHeader emptyBrickHeader();

struct BrickTable {
  glm::uvec3 dims{0};                       // bricks per axis
  std::vector<uint32_t> nodes;              // per node (x fastest): its first header; 0: the shared empty node
  std::vector<gpu::BrickHeader> headers;    // node 0's 64 empty headers, then 64 per stored node

  glm::uvec3 nodeDims() const { return gpu::brick_node_dims(dims); }
  uint64_t bricks() const { return uint64_t(dims.x) * dims.y * dims.z; }
  uint64_t storedNodes() const { return headers.size() / EMBER_BRICK_NODE_BRICKS - (headers.empty() ? 0 : 1); }
  uint64_t bytes() const { return nodes.size() * sizeof(uint32_t) + headers.size() * sizeof(gpu::BrickHeader); }
  bool inside(glm::ivec3 b) const {
    return b.x >= 0 && b.y >= 0 && b.z >= 0 && uint32_t(b.x) < dims.x && uint32_t(b.y) < dims.y && uint32_t(b.z) < dims.z;
  }
  glm::ivec3 coord(uint64_t linear) const {  // brick of a dense index (x fastest), as AliasSlot entries number them
    return glm::ivec3(int(linear % dims.x), int((linear / dims.x) % dims.y), int(linear / (uint64_t(dims.x) * dims.y)));
  }
  // Index in `headers` of brick b (inside the table).
  size_t slot(glm::ivec3 b) const { return size_t(nodes[gpu::brick_node_index(nodeDims(), b)]) + gpu::brick_node_slot(b); }
  const gpu::BrickHeader& at(glm::ivec3 b) const { return headers[slot(b)]; }
  // Writable header of a brick of a stored node (an empty node's headers are shared).
  gpu::BrickHeader& stored(glm::ivec3 b);
  // Every brick of a stored node inside the table, with its header.
  void forEachStored(const std::function<void(glm::ivec3, gpu::BrickHeader&)>& f);

  // The sparse table of dense headers (x fastest), e.g. a test's hand-made grid.
  static BrickTable fromDense(glm::uvec3 dims, const std::vector<gpu::BrickHeader>& dense);
};

// Builds a table slab by slab (z order, dims.x * dims.y headers each, x
// fastest): holds one layer of nodes (4 slabs) at a time, so building never
// needs the dense table.
class BrickTableBuilder {
 public:
  explicit BrickTableBuilder(glm::uvec3 dims);
  void addSlab(const gpu::BrickHeader* slab);
  BrickTable finish();

 private:
  void flushLayer();
  BrickTable t_;
  std::vector<gpu::BrickHeader> layer_;  // 4 slabs
  uint32_t slabs_ = 0, layerZ_ = 0;
};

}  // namespace ember
