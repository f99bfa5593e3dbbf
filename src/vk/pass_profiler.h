// Device time per compute pass, from timestamp queries ("profile before
// optimising"). A timestamp is written after every dispatch of a submit; the
// passes of a submit are serialised by barriers, so the difference to the
// timestamp before is that dispatch's time (its barrier included), and the
// differences of a submit add up to its device time.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vk/context.h"

namespace ember::vkx {

class PassProfiler {
 public:
  struct Entry {
    std::string pass;
    uint64_t dispatches = 0;
    double seconds = 0;
  };

  // `capacity`: timestamps one submit can hold; dispatches beyond it are counted in missed().
  explicit PassProfiler(const Context& ctx, uint32_t capacity = 16384);

  // At the start of a submit's recording: resets the queries and writes the first timestamp.
  void begin(vk::CommandBuffer cb);
  // After a dispatch of pass `pass`.
  void mark(vk::CommandBuffer cb, const std::string& pass);
  // After the submit has finished: adds its differences to the totals.
  void collect();

  // Totals per pass, the most expensive first.
  std::vector<Entry> entries() const;
  double totalSeconds() const;
  uint64_t missed() const { return missed_; }

 private:
  const Context& ctx_;
  vk::raii::QueryPool pool_ = nullptr;
  uint32_t capacity_;
  std::vector<std::string> marks_;  // pass of timestamp k + 1 of the current submit
  std::map<std::string, Entry> totals_;
  uint64_t missed_ = 0;
  double tickSeconds_;
};

}  // namespace ember::vkx
