// The voxel pool on the device in pages: buffers of 2^shift blocks each, read
// by the shaders through their device addresses (shaders/lib/brick_grid.glsl,
// brick_block_address), so the pool is bounded by memory, not by one binding's
// range (lavapipe: 128 MiB) or one allocation (lavapipe: 2 GiB). A brick's
// header holds its block index; the page is index >> shift. The page table is
// the EMBER_BINDING_BRICK_VOXELS buffer: one uint64 device address per page.
#pragma once
#include <cstdint>
#include <vector>

#include "volume/brick_grid.h"
#include "vk/context.h"

namespace ember {

struct VoxelPages {
  std::vector<vkx::Buffer> pages;
  vkx::Buffer table;        // uint64 device address per page
  uint32_t shift = 0;       // a page holds 1 << shift blocks (FrameConstants.voxel_page_shift)
};

// The largest shift whose page one allocation of `ctx` holds for blocks of
// `storage`; `maxPageBlocks` > 0 caps the page at that many blocks (rounded
// down to a power of two: tests use it to spread small volumes over many pages).
uint32_t voxelPageShift(const vkx::Context& ctx, uint32_t storage, uint64_t maxPageBlocks = 0);

// Pages of 1 << shift blocks that the grid's pool fills.
uint64_t voxelPageCount(const BrickGrid& grid, uint32_t shift);

// Copies the grid's blocks into pages of 1 << shift blocks.
VoxelPages uploadVoxelPages(const vkx::Context& ctx, const BrickGrid& grid, uint32_t shift);

}  // namespace ember
