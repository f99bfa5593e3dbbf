#include "io/atomic_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>

namespace ember {

std::filesystem::path temporaryPathFor(const std::filesystem::path& target) {
  // Host, pid and 64 random bits: pids alone repeat across containers and across
  // nodes that share a folder over NFS (two writers of one name corrupt each other).
  char host[256] = {0};
  if (::gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0') std::snprintf(host, sizeof(host), "host");
  for (char* c = host; *c; ++c)
    if (!std::isalnum(static_cast<unsigned char>(*c)) && *c != '-') *c = '_';
  std::random_device rd;
  const uint64_t r = (uint64_t(rd()) << 32) ^ uint64_t(rd());
  std::string name = fmt::format(".{}.tmp-{}-{}-{:016x}{}", target.stem().string(), host, ::getpid(), r,
                                 target.extension().string());
  return target.parent_path() / name;
}

void replaceWith(const std::filesystem::path& tmp, const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError(fmt::format("{}: cannot replace the file ({})", target.string(), ec.message()));
  }
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  writeFileAtomically(path, std::vector<std::string_view>{bytes});
}

void writeFileAtomically(const std::filesystem::path& path, const std::vector<std::string_view>& parts) {
  std::filesystem::path tmp = temporaryPathFor(path);
  {
    std::ofstream f(tmp, std::ios::binary);
    for (std::string_view bytes : parts) f.write(bytes.data(), std::streamsize(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw OutputError(path.string() + ": cannot write");
    }
  }
  replaceWith(tmp, path);
}

}  // namespace ember
