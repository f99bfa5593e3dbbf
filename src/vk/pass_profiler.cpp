#include "vk/pass_profiler.h"

#include <algorithm>

namespace ember::vkx {

PassProfiler::PassProfiler(const Context& ctx, uint32_t capacity)
    : ctx_(ctx), capacity_(capacity), tickSeconds_(double(ctx.properties().limits.timestampPeriod) * 1e-9) {
  if (!ctx.properties().limits.timestampComputeAndGraphics)
    throw std::runtime_error(ctx.deviceName() + " has no timestamps on its compute queue: --profile cannot time passes");
  pool_ = vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo({}, vk::QueryType::eTimestamp, capacity));
}

void PassProfiler::begin(vk::CommandBuffer cb) {
  marks_.clear();
  cb.resetQueryPool(*pool_, 0, capacity_);
  cb.writeTimestamp(vk::PipelineStageFlagBits::eBottomOfPipe, *pool_, 0);
}

void PassProfiler::mark(vk::CommandBuffer cb, const std::string& pass) {
  if (marks_.size() + 1 >= capacity_) {
    ++missed_;
    return;
  }
  marks_.push_back(pass);
  cb.writeTimestamp(vk::PipelineStageFlagBits::eBottomOfPipe, *pool_, uint32_t(marks_.size()));
}

void PassProfiler::collect() {
  if (marks_.empty()) return;
  const uint32_t n = uint32_t(marks_.size()) + 1;
  std::vector<uint64_t> ticks(n);
  const vk::Result r = (*ctx_.device()).getQueryPoolResults(*pool_, 0, n, n * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                                            vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
  if (r != vk::Result::eSuccess) throw std::runtime_error("reading the pass timestamps failed: " + vk::to_string(r));
  for (uint32_t k = 1; k < n; ++k) {
    Entry& e = totals_[marks_[k - 1]];
    e.pass = marks_[k - 1];
    ++e.dispatches;
    e.seconds += double(ticks[k] - ticks[k - 1]) * tickSeconds_;
  }
  marks_.clear();
}

std::vector<PassProfiler::Entry> PassProfiler::entries() const {
  std::vector<Entry> out;
  for (const auto& [name, e] : totals_) out.push_back(e);
  std::sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) { return a.seconds > b.seconds; });
  return out;
}

double PassProfiler::totalSeconds() const {
  double s = 0;
  for (const auto& [name, e] : totals_) s += e.seconds;
  return s;
}

}  // namespace ember::vkx
