// The process's peak resident memory so far (getrusage: the high-water mark of
// its RSS, which on lavapipe includes every device buffer), for `render` and
// `info` to say what loading a volume cost.
#pragma once
#include <sys/resource.h>

namespace ember::cli {

inline double peakMemoryMiB() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  return double(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

}  // namespace ember::cli
