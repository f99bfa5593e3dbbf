#include "render/voxel_pages.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "shared/brick_layout.h"

namespace ember {

uint32_t voxelPageShift(const vkx::Context& ctx, uint32_t storage, uint64_t maxPageBlocks) {
  const uint64_t blockBytes = uint64_t(gpu::brick_block_words(storage)) * 4;
  // At most 2^31 bytes a page: the shader computes a block's place in its page in 32 bits.
  uint64_t blocks = std::min<uint64_t>(ctx.maxAddressedBufferBytes(), uint64_t(1) << 31) / blockBytes;
  if (ctx.canImportHostMemory() && ctx.hostImportAlignment() <= BlockPool::kSegmentAlignment &&
      (uint64_t(1) << BlockPool::kSegmentShift) <= blocks)
    blocks = uint64_t(1) << BlockPool::kSegmentShift;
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

DeviceBrickTable uploadBrickTable(const vkx::Context& ctx, const BrickTable& table) {
  DeviceBrickTable t;
  auto upload = [&](const void* data, uint64_t bytes, const char* name) {
    vkx::Buffer b = ctx.createAddressedBuffer(std::max<uint64_t>(bytes, 4), name);
    if (bytes > 0) std::memcpy(b.mapped, data, bytes);
    return b;
  };
  t.headers = upload(table.headers.data(), table.headers.size() * sizeof(gpu::BrickHeader), "brickHeaders");
  t.nodes = upload(table.nodes.data(), table.nodes.size() * sizeof(uint32_t), "brickNodes");
  const gpu::BrickTableAddresses a{t.headers.address, t.nodes.address};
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
  v.inPlace = shift == BlockPool::kSegmentShift && ctx.canImportHostMemory() &&
              BlockPool::kSegmentAlignment % ctx.hostImportAlignment() == 0;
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
