// The voxel blocks of a brick grid (brick_grid.h), appended in block-index
// order into segments of a fixed number of blocks, so the pool grows without
// reallocating: a build's peak memory is the pool's size, not twice it (a
// growing std::vector copies itself), and no single allocation must hold a
// multi-GiB pool.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace ember {

class BlockPool {
 public:
  // Blocks per segment: 2^10 (16 MB of float blocks, 4 MB of u8 ones).
  static constexpr uint32_t kSegmentShift = 10;

  BlockPool() = default;
  explicit BlockPool(uint32_t wordsPerBlock) : wordsPerBlock_(wordsPerBlock) {}

  uint32_t wordsPerBlock() const { return wordsPerBlock_; }
  uint64_t blocks() const { return blocks_; }
  uint64_t bytes() const { return blocks_ * wordsPerBlock_ * 4ull; }
  bool empty() const { return blocks_ == 0; }

  // Appends one block of wordsPerBlock() words; returns its index.
  uint64_t append(const uint32_t* words);
  const uint32_t* block(uint64_t i) const {
    return segments_[i >> kSegmentShift].get() + (i & ((1ull << kSegmentShift) - 1)) * wordsPerBlock_;
  }
  // Word w of block i.
  uint32_t word(uint64_t i, uint32_t w) const { return block(i)[w]; }

  // Blocks [first, first + count) as contiguous runs: f(run's first block, blocks in it, its words).
  void forEachRun(uint64_t first, uint64_t count, const std::function<void(uint64_t, uint64_t, const uint32_t*)>& f) const;
  // Every word in block order (tests and content hashes of small pools).
  std::vector<uint32_t> words() const;
  // Frees the blocks (the device holds them once uploaded); the pool stays empty.
  void release();

 private:
  uint32_t wordsPerBlock_ = 0;
  uint64_t blocks_ = 0;
  std::vector<std::unique_ptr<uint32_t[]>> segments_;
};

}  // namespace ember
