#include "volume/block_pool.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace ember {

uint64_t BlockPool::append(const uint32_t* words) {
  if (wordsPerBlock_ == 0) throw std::logic_error("BlockPool::append: pool without a block size");
  const uint64_t i = blocks_;
  const uint64_t perSegment = 1ull << kSegmentShift;
  if ((i >> kSegmentShift) == segments_.size())
    segments_.emplace_back(new uint32_t[perSegment * wordsPerBlock_]);  // filled block by block, never read unwritten
  std::memcpy(segments_.back().get() + (i & (perSegment - 1)) * wordsPerBlock_, words, wordsPerBlock_ * 4ull);
  ++blocks_;
  return i;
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

void BlockPool::release() {
  segments_.clear();
  segments_.shrink_to_fit();
  blocks_ = 0;
}

}  // namespace ember
