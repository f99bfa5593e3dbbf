#include "volume/bricks/brick_table.h"

#include <cstring>
#include <stdexcept>

#include "shared/bindings.h"

namespace ember {
namespace {

bool isEmpty(const gpu::BrickHeader& h, const gpu::BrickHeader& empty) { return std::memcmp(&h, &empty, sizeof(h)) == 0; }

}  // namespace

gpu::BrickHeader emptyBrickHeader() {
  const uint32_t none = gpu::brick_active_box_pack(glm::uvec3(16), glm::uvec3(0));
  return gpu::BrickHeader{EMBER_BRICK_NO_VOXELS, 0.0f, 0.0f, 0.0f, glm::vec4(0.0f), glm::vec4(0.0f), glm::uvec2(none)};
}

gpu::BrickHeader& BrickTable::stored(glm::ivec3 b) {
  const uint32_t first = nodes[gpu::brick_node_index(nodeDims(), b)];
  if (first == 0) throw std::logic_error("BrickTable::stored: brick of an empty node");
  return headers[size_t(first) + gpu::brick_node_slot(b)];
}

void BrickTable::forEachStored(const std::function<void(glm::ivec3, gpu::BrickHeader&)>& f) {
  const glm::uvec3 nd = nodeDims();
  for (uint32_t nz = 0; nz < nd.z; ++nz)
    for (uint32_t ny = 0; ny < nd.y; ++ny)
      for (uint32_t nx = 0; nx < nd.x; ++nx) {
        const uint32_t first = nodes[nx + nd.x * (ny + nd.y * nz)];
        if (first == 0) continue;
        for (int k = 0; k < EMBER_BRICK_NODE_BRICKS; ++k) {
          const glm::ivec3 b = glm::ivec3(nx, ny, nz) * EMBER_BRICK_NODE_SIZE +
                               glm::ivec3(k % EMBER_BRICK_NODE_SIZE, (k / EMBER_BRICK_NODE_SIZE) % EMBER_BRICK_NODE_SIZE,
                                          k / (EMBER_BRICK_NODE_SIZE * EMBER_BRICK_NODE_SIZE));
          if (inside(b)) f(b, headers[size_t(first) + size_t(k)]);
        }
      }
}

BrickTable BrickTable::fromDense(glm::uvec3 dims, const std::vector<gpu::BrickHeader>& dense) {
  if (dense.size() != uint64_t(dims.x) * dims.y * dims.z) throw std::logic_error("BrickTable::fromDense: size differs from dims");
  BrickTableBuilder b(dims);
  for (uint32_t z = 0; z < dims.z; ++z) b.addSlab(dense.data() + size_t(z) * dims.x * dims.y);
  return b.finish();
}

BrickTableBuilder::BrickTableBuilder(glm::uvec3 dims) {
  t_.dims = dims;
  const glm::uvec3 nd = t_.nodeDims();
  t_.nodes.assign(size_t(nd.x) * nd.y * nd.z, 0u);
  t_.headers.assign(EMBER_BRICK_NODE_BRICKS, emptyBrickHeader());
  layer_.assign(size_t(dims.x) * dims.y * EMBER_BRICK_NODE_SIZE, emptyBrickHeader());
}

void BrickTableBuilder::addSlab(const gpu::BrickHeader* slab) {
  const size_t n = size_t(t_.dims.x) * t_.dims.y;
  std::memcpy(layer_.data() + n * slabs_, slab, n * sizeof(gpu::BrickHeader));
  if (++slabs_ == EMBER_BRICK_NODE_SIZE) flushLayer();
}

void BrickTableBuilder::flushLayer() {
  if (slabs_ == 0) return;
  const gpu::BrickHeader empty = emptyBrickHeader();
  const glm::uvec3 nd = t_.nodeDims(), d = t_.dims;
  const size_t slab = size_t(d.x) * d.y;
  // Slabs past the table's top hold empty headers (the padding a node never reads).
  for (uint32_t k = slabs_; k < EMBER_BRICK_NODE_SIZE; ++k) std::fill_n(layer_.begin() + ptrdiff_t(k * slab), slab, empty);
  gpu::BrickHeader node[EMBER_BRICK_NODE_BRICKS];
  for (uint32_t ny = 0; ny < nd.y; ++ny)
    for (uint32_t nx = 0; nx < nd.x; ++nx) {
      bool any = false;
      for (int k = 0; k < EMBER_BRICK_NODE_BRICKS; ++k) {
        const glm::uvec3 m(k % EMBER_BRICK_NODE_SIZE, (k / EMBER_BRICK_NODE_SIZE) % EMBER_BRICK_NODE_SIZE,
                           k / (EMBER_BRICK_NODE_SIZE * EMBER_BRICK_NODE_SIZE));
        const glm::uvec3 b = glm::uvec3(nx, ny, 0) * uint32_t(EMBER_BRICK_NODE_SIZE) + m;
        node[k] = b.x < d.x && b.y < d.y ? layer_[b.x + d.x * (b.y + size_t(d.y) * m.z)] : empty;
        any = any || !isEmpty(node[k], empty);
      }
      if (!any) continue;
      if (t_.headers.size() + EMBER_BRICK_NODE_BRICKS > uint64_t(UINT32_MAX))
        throw std::runtime_error("brick table: more than 2^32 headers");
      t_.nodes[nx + nd.x * (ny + size_t(nd.y) * layerZ_)] = uint32_t(t_.headers.size());
      t_.headers.insert(t_.headers.end(), node, node + EMBER_BRICK_NODE_BRICKS);
    }
  slabs_ = 0;
  ++layerZ_;
}

BrickTable BrickTableBuilder::finish() {
  flushLayer();
  return std::move(t_);
}

}  // namespace ember
