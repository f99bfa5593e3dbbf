#include "system/host_resources.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace ember {

namespace {

// The limit in `file` (a number, or "max" / a huge value for none); 0 for none.
uint64_t readLimit(const std::filesystem::path& file) {
  std::ifstream f(file);
  std::string v;
  if (!(f >> v) || v == "max") return 0;
  try {
    const unsigned long long n = std::stoull(v);
    return n >= (1ull << 62) ? 0 : uint64_t(n);
  } catch (...) {
    return 0;
  }
}

// The tightest limit named `name` from `root` / `path` up to `root`.
uint64_t tightest(const std::filesystem::path& root, std::string path, const char* name) {
  uint64_t best = 0;
  while (true) {
    const uint64_t l = readLimit(root / path.substr(path.empty() || path[0] != '/' ? 0 : 1) / name);
    if (l > 0 && (best == 0 || l < best)) best = l;
    if (path.empty() || path == "/") break;
    path = path.substr(0, path.find_last_of('/'));
  }
  return best;
}

}  // namespace

uint64_t processMemoryLimitBytes() {
  std::ifstream f("/proc/self/cgroup");
  uint64_t best = 0;
  for (std::string line; std::getline(f, line);) {
    // "ID:CONTROLLERS:PATH"; v1 memory controller, or the v2 unified hierarchy ("0::PATH").
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    std::stringstream cs(controllers);
    bool memory = false;
    for (std::string c; std::getline(cs, c, ',');) memory |= c == "memory";
    uint64_t l = 0;
    if (memory) l = tightest("/sys/fs/cgroup/memory", path, "memory.limit_in_bytes");
    else if (controllers.empty() && line.rfind("0::", 0) == 0) l = tightest("/sys/fs/cgroup", path, "memory.max");
    if (l > 0 && (best == 0 || l < best)) best = l;
  }
  return best;
}

uint64_t memoryLeftBytes() {
  uint64_t limit = processMemoryLimitBytes();
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
  const uint64_t ram = pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : 0;
  if (limit == 0 || (ram > 0 && ram < limit)) limit = ram;
  uint64_t resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long size = 0, rss = 0;
    if (std::fscanf(f, "%lu %lu", &size, &rss) == 2) resident = uint64_t(rss) * uint64_t(pageSize);
    std::fclose(f);
  }
  return limit > resident ? limit - resident : 0;
}

uint64_t diskFreeBytes(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::path p = dir;
  while (!p.empty() && !std::filesystem::exists(p, ec)) p = p.parent_path();  // the folder may not exist yet
  struct statvfs s {};
  if (p.empty() || ::statvfs(p.c_str(), &s) != 0) return UINT64_MAX;
  return uint64_t(s.f_bavail) * uint64_t(s.f_frsize);
}

}  // namespace ember
