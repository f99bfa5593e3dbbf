#include "render/voxel_pages.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "shared/brick_layout.h"

namespace ember {

bool voxelPagesInPlace(const vkx::Context& ctx, uint32_t storage, uint32_t shift) {
  const uint64_t segmentBytes = (uint64_t(gpu::brick_block_words(storage)) * 4) << BlockPool::kSegmentShift;
  return shift == BlockPool::kSegmentShift && ctx.isCpuDevice() && ctx.canImportHostMemory() &&
         BlockPool::kSegmentAlignment % ctx.hostImportAlignment() == 0 && segmentBytes <= ctx.maxAddressedBufferBytes();
}

uint32_t voxelPageShift(const vkx::Context& ctx, uint32_t storage, uint64_t maxPageBlocks) {
  const uint64_t blockBytes = uint64_t(gpu::brick_block_words(storage)) * 4;
  // At most 2^31 bytes a page: the shader computes a block's place in its page in 32 bits.
  uint64_t blocks = std::min<uint64_t>(ctx.maxAddressedBufferBytes(), uint64_t(1) << 31) / blockBytes;
  if (voxelPagesInPlace(ctx, storage, BlockPool::kSegmentShift)) blocks = uint64_t(1) << BlockPool::kSegmentShift;
  if (maxPageBlocks > 0) blocks = std::min(blocks, maxPageBlocks);
  if (blocks == 0) throw std::runtime_error(ctx.deviceName() + ": one voxel block does not fit an allocation");
  uint32_t shift = 0;
  while (shift < 31 && (uint64_t(2) << shift) <= blocks) ++shift;
  return shift;
}

uint64_t voxelPageCount(const BrickGrid& grid, uint32_t shift) {
  const uint64_t blocks = grid.voxels.blocks();
  return (blocks + (uint64_t(1) << shift) - 1) >> shift;
}

uint32_t tablePageShift(const vkx::Context& ctx, uint64_t entryBytes, uint64_t count, uint64_t maxPageEntries) {
  // At most 2^31 bytes a page, as for voxel pages; no larger than the table needs.
  uint64_t entries = std::min<uint64_t>(ctx.maxAddressedBufferBytes(), uint64_t(1) << 31) / entryBytes;
  if (maxPageEntries > 0) entries = std::min(entries, maxPageEntries);
  if (entries == 0) throw std::runtime_error(ctx.deviceName() + ": one table entry does not fit an allocation");
  uint32_t shift = 0;
  while (shift < 31 && (uint64_t(2) << shift) <= entries && (uint64_t(1) << shift) < count) ++shift;
  return shift;
}

DevicePages uploadPages(const vkx::Context& ctx, const void* data, uint64_t count, uint64_t entryBytes, uint32_t shift,
                        const char* name) {
  DevicePages p;
  p.shift = shift;
  const uint64_t perPage = uint64_t(1) << shift;
  std::vector<uint64_t> addresses;
  for (uint64_t first = 0; first < std::max<uint64_t>(count, 1); first += perPage) {
    const uint64_t n = std::min(perPage, count - std::min(count, first));
    vkx::Buffer page = ctx.createAddressedBuffer(std::max<uint64_t>(n * entryBytes, 4), name);
    if (n > 0) std::memcpy(page.mapped, static_cast<const char*>(data) + first * entryBytes, n * entryBytes);
    addresses.push_back(page.address);
    p.pages.push_back(std::move(page));
  }
  p.table = ctx.createAddressedBuffer(addresses.size() * sizeof(uint64_t), name);
  std::memcpy(p.table.mapped, addresses.data(), addresses.size() * sizeof(uint64_t));
  return p;
}

DeviceBrickTable uploadBrickTable(const vkx::Context& ctx, const BrickTable& table, const std::vector<gpu::AliasSlot>& emission,
                                  uint64_t maxPageEntries) {
  DeviceBrickTable t;
  const uint64_t headerBytes = sizeof(gpu::BrickHeader), slotBytes = sizeof(gpu::AliasSlot);
  t.headers = uploadPages(ctx, table.headers.data(), table.headers.size(), headerBytes,
                          tablePageShift(ctx, headerBytes, table.headers.size(), maxPageEntries), "brickHeaders");
  t.emission = uploadPages(ctx, emission.data(), emission.size(), slotBytes,
                           tablePageShift(ctx, slotBytes, emission.size(), maxPageEntries), "emissionAlias");
  t.nodes = ctx.createAddressedBuffer(std::max<uint64_t>(table.nodes.size() * sizeof(uint32_t), 4), "brickNodes");
  if (!table.nodes.empty()) std::memcpy(t.nodes.mapped, table.nodes.data(), table.nodes.size() * sizeof(uint32_t));
  const gpu::BrickTableAddresses a{t.headers.pages[0].address, t.nodes.address,     t.headers.table.address,
                                   t.emission.pages[0].address, t.headers.shift, t.emission.shift};
  t.address = ctx.createStorageBuffer(sizeof(a), "brickTableAddresses");
  std::memcpy(t.address.mapped, &a, sizeof(a));
  return t;
}

VoxelPages uploadVoxelPages(const vkx::Context& ctx, const BrickGrid& grid, uint32_t shift) {
  VoxelPages v;
  v.shift = shift;
  const uint64_t blockWords = gpu::brick_block_words(grid.storage);
  const uint64_t blocks = grid.voxels.blocks();  // a built pool always holds block 0
  if (blocks > 0 && grid.voxels.wordsPerBlock() != blockWords)
    throw std::logic_error("uploadVoxelPages: pool blocks of another storage");
  const uint64_t perPage = uint64_t(1) << shift;
  std::vector<uint64_t> addresses;
  if (blocks == 0) {
    // A grid assembled without a pool (tests of the headers alone): one zero
    // block, as shaders read block 0 for constant bricks.
    vkx::Buffer page = ctx.createAddressedBuffer(blockWords * 4, "brickVoxels");
    addresses.push_back(page.address);
    v.pages.push_back(std::move(page));
  }
  v.inPlace = voxelPagesInPlace(ctx, grid.storage, shift);
  for (uint64_t k = 0; v.inPlace && k < grid.voxels.segmentCount(); ++k) {
    // Named as one buffer: the out-of-memory fault test injects its failure by this name.
    vkx::Buffer page = ctx.importHostBuffer(grid.voxels.segment(k).get(), grid.voxels.segmentBytes(k), "brickVoxels");
    addresses.push_back(page.address);
    v.pages.push_back(std::move(page));
    v.segments.push_back(grid.voxels.segment(k));
  }
  for (uint64_t first = 0; !v.inPlace && first < blocks; first += perPage) {
    const uint64_t n = std::min(perPage, blocks - first);
    // Named as one buffer: the out-of-memory fault test injects its failure by this name.
    vkx::Buffer page = ctx.createAddressedBuffer(n * blockWords * 4, "brickVoxels");
    grid.voxels.forEachRun(first, n, [&](uint64_t b, uint64_t runBlocks, const uint32_t* words) {
      std::memcpy(static_cast<char*>(page.mapped) + (b - first) * blockWords * 4, words, runBlocks * blockWords * 4);
    });
    addresses.push_back(page.address);
    v.pages.push_back(std::move(page));
  }
  v.table = ctx.createStorageBuffer(addresses.size() * sizeof(uint64_t), "voxelPageTable");
  std::memcpy(v.table.mapped, addresses.data(), addresses.size() * sizeof(uint64_t));
  return v;
}

}  // namespace ember
