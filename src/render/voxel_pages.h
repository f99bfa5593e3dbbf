// The voxel pool on the device in pages: buffers of 2^shift blocks each, read
// by the shaders through their device addresses (shaders/lib/brick_grid.glsl,
// brick_block_address), so the pool is bounded by memory, not by one binding's
// range (lavapipe: 128 MiB) or one allocation (lavapipe: 2 GiB). A brick's
// header holds its block index; the page is index >> shift. The page table is
// the EMBER_BINDING_BRICK_VOXELS buffer: one uint64 device address per page.
// Where the device can import host memory (lavapipe can), a page is one of the
// pool's segments used in place (volume/block_pool.h): no copy, so the pool is
// in memory once, not twice; otherwise pages are device buffers it is copied into.
#pragma once
#include <cstdint>
#include <vector>

#include "volume/brick_grid.h"
#include "vk/context.h"

namespace ember {

struct VoxelPages {
  // Declared first, destroyed last: host memory must outlive the device memory imported from it.
  std::vector<std::shared_ptr<const uint32_t>> segments;  // kept alive while pages use them in place
  std::vector<vkx::Buffer> pages;
  vkx::Buffer table;        // uint64 device address per page
  uint32_t shift = 0;       // a page holds 1 << shift blocks (FrameConstants.voxel_page_shift)
  bool inPlace = false;     // pages are the pool's segments, imported
};

// The pool's segment shift where `ctx` imports host memory (pages in place),
// else the largest shift whose page one allocation of `ctx` holds for blocks of
// `storage`; `maxPageBlocks` > 0 caps the page at that many blocks (rounded
// down to a power of two: tests use it to spread small volumes over many
// pages), which copies the pool when the cap is below a segment.
uint32_t voxelPageShift(const vkx::Context& ctx, uint32_t storage, uint64_t maxPageBlocks = 0);

// Pages of 1 << shift blocks that the grid's pool fills.
uint64_t voxelPageCount(const BrickGrid& grid, uint32_t shift);

// The brick table on the device (volume/brick_table.h): addressed buffers of
// the headers (up to one allocation, 2 GiB on lavapipe, not one binding's
// 128 MiB) and of the nodes, and the EMBER_BINDING_BRICK_HEADERS buffer holding
// their device addresses (gpu::BrickTableAddresses).
struct DeviceBrickTable {
  vkx::Buffer headers, nodes;
  vkx::Buffer address;
};
DeviceBrickTable uploadBrickTable(const vkx::Context& ctx, const BrickTable& table);

// The grid's blocks as pages of 1 << shift blocks: its segments in place when
// shift is the segment shift and `ctx` imports host memory, else copied.
VoxelPages uploadVoxelPages(const vkx::Context& ctx, const BrickGrid& grid, uint32_t shift);

}  // namespace ember
