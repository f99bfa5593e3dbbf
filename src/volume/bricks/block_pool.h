// The voxel blocks of a brick grid (brick_grid.h), appended in block-index
// order into segments of a fixed number of blocks, so the pool grows without
// reallocating: a build's peak memory is the pool's size, not twice it (a
// growing std::vector copies itself), and no single allocation must hold a
// multi-GiB pool. Segments are 4 KiB-aligned, and whole segments are 4 KiB
// multiples, so the device can use them in place as its voxel pages
// (render/voxel_pages.h: VK_EXT_external_memory_host) instead of a copy.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace ember {

class BlockPool {
 public:
  // Blocks per segment: 2^12 (62.5 MiB of float blocks, 15.6 MiB of u8 ones;
  // untouched pages of the last segment are never committed).
  static constexpr uint32_t kSegmentShift = 12;
  static constexpr uint64_t kSegmentAlignment = 4096;

  BlockPool() = default;
  explicit BlockPool(uint32_t wordsPerBlock) : wordsPerBlock_(wordsPerBlock) {}

  uint32_t wordsPerBlock() const { return wordsPerBlock_; }
  uint64_t blocks() const { return blocks_; }
  uint64_t bytes() const { return blocks_ * wordsPerBlock_ * 4ull; }
  bool empty() const { return blocks_ == 0; }

  // A pool that lives in a file: each segment, once full, goes to `sink` (its
  // words, its bytes rounded up to kSegmentAlignment, zero-padded) and is freed,
  // so building it holds one segment; finish() sends the last one. Its blocks
  // cannot be read back from this pool (BlockPool::view the file instead).
  // `used`: the bytes its blocks fill; `bytes`: that rounded up, zero-padded.
  using SegmentSink = std::function<void(const uint32_t* words, uint64_t used, uint64_t bytes)>;
  BlockPool(uint32_t wordsPerBlock, SegmentSink sink) : wordsPerBlock_(wordsPerBlock), sink_(std::move(sink)) {}
  void finish();
  // Whether the blocks lie in a mapped file (view), which the OS pages in and out.
  bool fileBacked() const { return fileBacked_; }

  // `blocks` blocks in segments laid end to end from `base` (each full segment
  // 2^kSegmentShift blocks long), in memory that `owner` keeps alive (a mapped file).
  static BlockPool view(uint32_t wordsPerBlock, uint64_t blocks, const uint32_t* base, std::shared_ptr<const void> owner);

  // Appends one block of wordsPerBlock() words; returns its index.
  uint64_t append(const uint32_t* words);
  const uint32_t* block(uint64_t i) const {
    return segments_[size_t(i >> kSegmentShift)].get() + (i & ((1ull << kSegmentShift) - 1)) * wordsPerBlock_;
  }
  // Word w of block i.
  uint32_t word(uint64_t i, uint32_t w) const { return block(i)[w]; }

  // Blocks [first, first + count) as contiguous runs: f(run's first block, blocks in it, its words).
  void forEachRun(uint64_t first, uint64_t count, const std::function<void(uint64_t, uint64_t, const uint32_t*)>& f) const;
  // Segment k: its words, and the bytes it holds rounded up to kSegmentAlignment.
  uint64_t segmentCount() const { return segments_.size(); }
  const std::shared_ptr<const uint32_t>& segment(uint64_t k) const { return segments_[k]; }
  uint64_t segmentBytes(uint64_t k) const;
  // Every word in block order (tests and content hashes of small pools).
  std::vector<uint32_t> words() const;
  // Frees the blocks (the device holds them once uploaded); the pool stays empty.
  void release();

 private:
  uint32_t wordsPerBlock_ = 0;
  uint64_t blocks_ = 0;
  std::vector<std::shared_ptr<const uint32_t>> segments_;  // shared: device pages may use them in place
  uint32_t* last_ = nullptr;                                 // the writable last segment
  SegmentSink sink_;
  bool fileBacked_ = false;
  void spillLast();
};

}  // namespace ember
