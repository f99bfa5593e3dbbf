// The voxel pool on the device in pages: buffers of 2^shift blocks each, read
// by the shaders through their device addresses (shaders/lib/brick_grid.glsl,
// brick_block_address), so the pool is bounded by memory, not by one binding's
// range (lavapipe: 128 MiB) or one allocation (lavapipe: 2 GiB). A brick's
// header holds its block index; the page is index >> shift. The page table is
// the EMBER_BINDING_BRICK_VOXELS buffer: one uint64 device address per page.
// Where the device can import host memory (lavapipe can), a page is one of the
// pool's segments used in place (volume/bricks/block_pool.h): no copy, so the pool is
// in memory once, not twice; otherwise pages are device buffers it is copied into.
#pragma once
#include <cstdint>
#include <vector>

#include "volume/bricks/brick_grid.h"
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

// The one test of whether voxel pages of 1 << shift blocks of `storage` are the
// pool's own segments, imported (in place: no copy, and a pool mapped from a
// brick cache file costs no memory of its own): the shift is the segment's, the
// device is the CPU and imports host memory at an alignment the segments have,
// and a segment fits one allocation. Page shift, upload and memory accounting
// all ask it, so the pool is never copied while counted as in place.
bool voxelPagesInPlace(const vkx::Context& ctx, uint32_t storage, uint32_t shift);

// The pool's segment shift where its pages can be in place (voxelPagesInPlace),
// else the largest shift whose page one allocation of `ctx` holds for blocks of
// `storage`; `maxPageBlocks` > 0 caps the page at that many blocks (rounded
// down to a power of two: tests use it to spread small volumes over many
// pages), which copies the pool when the cap is below a segment.
uint32_t voxelPageShift(const vkx::Context& ctx, uint32_t storage, uint64_t maxPageBlocks = 0);

// Pages of 1 << shift blocks that the grid's pool fills.
uint64_t voxelPageCount(const BrickGrid& grid, uint32_t shift);

// An array on the device in pages of 1 << shift entries, each an addressed
// buffer, and `table`, one uint64 device address per page: the shaders read
// entry i in page i >> shift, so the array is bounded by memory, not by one
// allocation (lavapipe: 2 GiB) or one binding's range (128 MiB).
struct DevicePages {
  std::vector<vkx::Buffer> pages;
  vkx::Buffer table;
  uint32_t shift = 0;
};

// The page shift for `count` entries of `entryBytes`: pages as large as one
// allocation holds (at most 2^31 bytes: the shaders index a page in 32 bits),
// no larger than the array, and at most `maxPageEntries` (> 0; rounded down to
// a power of two: tests spread small tables over many pages).
uint32_t tablePageShift(const vkx::Context& ctx, uint64_t entryBytes, uint64_t count, uint64_t maxPageEntries = 0);

// `count` entries of `entryBytes` from `data` in pages of 1 << shift entries (one empty page when count is 0).
DevicePages uploadPages(const vkx::Context& ctx, const void* data, uint64_t count, uint64_t entryBytes, uint32_t shift,
                        const char* name);

// The brick table on the device (volume/bricks/brick_table.h): the headers and the
// emission alias table (`emission`: over dense bricks, or velocity cells) in
// pages, the nodes (4 bytes per 64 bricks) in one addressed buffer, and the
// EMBER_BINDING_BRICK_HEADERS buffer holding their addresses and page shifts
// (gpu::BrickTableAddresses). The emission pages' table is EMBER_BINDING_EMISSION.
struct DeviceBrickTable {
  DevicePages headers, emission;
  vkx::Buffer nodes;
  vkx::Buffer address;
  // More than one page of either: the frame's EMBER_EFFECT_PAGED_TABLES, without
  // which the shaders read page 0 alone and skip the page table's load.
  bool paged() const { return headers.pages.size() > 1 || emission.pages.size() > 1; }
};
DeviceBrickTable uploadBrickTable(const vkx::Context& ctx, const BrickTable& table, const std::vector<gpu::AliasSlot>& emission,
                                  uint64_t maxPageEntries = 0);

// The grid's blocks as pages of 1 << shift blocks: its segments in place when
// shift is the segment shift and `ctx` imports host memory, else copied.
VoxelPages uploadVoxelPages(const vkx::Context& ctx, const BrickGrid& grid, uint32_t shift);

}  // namespace ember
