#include "io/atomic_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <fstream>

namespace ember {

std::filesystem::path temporaryPathFor(const std::filesystem::path& target) {
  std::string name = fmt::format(".{}.tmp-{}{}", target.stem().string(), ::getpid(), target.extension().string());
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
