#include "volume/bricks/block_pool.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>

namespace ember {

uint64_t BlockPool::append(const uint32_t* words) {
  if (wordsPerBlock_ == 0) throw std::logic_error("BlockPool::append: pool without a block size");
  const uint64_t i = blocks_;
  const uint64_t perSegment = 1ull << kSegmentShift;
  if ((i >> kSegmentShift) == segments_.size()) {
    // Filled block by block, never read unwritten; large enough for malloc to map
    // it lazily, so a small pool commits only the pages it writes.
    const uint64_t bytes = perSegment * wordsPerBlock_ * 4ull;
    auto* p = static_cast<uint32_t*>(std::aligned_alloc(kSegmentAlignment, (bytes + kSegmentAlignment - 1) / kSegmentAlignment * kSegmentAlignment));
    if (!p) throw std::bad_alloc();
    segments_.emplace_back(p, [](const uint32_t* q) { std::free(const_cast<uint32_t*>(q)); });
    last_ = p;
  }
  std::memcpy(last_ + (i & (perSegment - 1)) * wordsPerBlock_, words, wordsPerBlock_ * 4ull);
  ++blocks_;
  if (sink_ && (blocks_ & (perSegment - 1)) == 0) spillLast();
  return i;
}

void BlockPool::spillLast() {
  if (!last_) return;
  const uint64_t k = segments_.size() - 1;
  const uint64_t used = std::min<uint64_t>(uint64_t(1) << kSegmentShift, blocks_ - (k << kSegmentShift)) * wordsPerBlock_ * 4ull;
  const uint64_t bytes = segmentBytes(k);
  std::memset(reinterpret_cast<char*>(last_) + used, 0, bytes - used);
  sink_(last_, used, bytes);
  segments_[k].reset();  // freed: the file holds it
  last_ = nullptr;
}

void BlockPool::finish() {
  if (sink_) spillLast();
}

BlockPool BlockPool::view(uint32_t wordsPerBlock, uint64_t blocks, const uint32_t* base, std::shared_ptr<const void> owner) {
  BlockPool p(wordsPerBlock);
  p.blocks_ = blocks;
  p.fileBacked_ = true;
  const uint64_t segmentWords = uint64_t(wordsPerBlock) << kSegmentShift;
  for (uint64_t k = 0; (k << kSegmentShift) < blocks; ++k)
    p.segments_.emplace_back(owner, base + k * segmentWords);  // aliasing: shares the owner's lifetime
  return p;
}

void BlockPool::forEachRun(uint64_t first, uint64_t count,
                           const std::function<void(uint64_t, uint64_t, const uint32_t*)>& f) const {
  if (first + count > blocks_) throw std::logic_error("BlockPool::forEachRun: blocks past the pool's end");
  const uint64_t perSegment = 1ull << kSegmentShift;
  while (count > 0) {
    const uint64_t n = std::min(count, perSegment - (first & (perSegment - 1)));
    f(first, n, block(first));
    first += n;
    count -= n;
  }
}

std::vector<uint32_t> BlockPool::words() const {
  std::vector<uint32_t> out;
  out.reserve(blocks_ * wordsPerBlock_);
  forEachRun(0, blocks_, [&](uint64_t, uint64_t n, const uint32_t* w) { out.insert(out.end(), w, w + n * wordsPerBlock_); });
  return out;
}

uint64_t BlockPool::segmentBytes(uint64_t k) const {
  const uint64_t perSegment = 1ull << kSegmentShift;
  const uint64_t blocks = std::min(perSegment, blocks_ - k * perSegment);
  return (blocks * wordsPerBlock_ * 4ull + kSegmentAlignment - 1) / kSegmentAlignment * kSegmentAlignment;
}

void BlockPool::release() {
  last_ = nullptr;
  segments_.clear();
  segments_.shrink_to_fit();
  blocks_ = 0;
}

}  // namespace ember
