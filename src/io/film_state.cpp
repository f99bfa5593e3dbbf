#include "io/film_state.h"

#include <fmt/format.h>

#include <cstring>
#include <fstream>

#include "io/atomic_file.h"
#include "scene/scene.h"

namespace ember {

namespace {
constexpr char kMagic[8] = {'E', 'M', 'B', 'F', 'I', 'L', 'M', '1'};
}

std::filesystem::path filmStatePath(const std::filesystem::path& image) { return image.string() + ".film"; }

void writeFilmState(const std::filesystem::path& path, const FilmState& s) {
  uint32_t header[4] = {s.width, s.height, s.spp, uint32_t(s.settings.size())};
  writeFileAtomically(path, {std::string_view(kMagic, sizeof(kMagic)),
                             std::string_view(reinterpret_cast<const char*>(header), sizeof(header)), s.settings,
                             std::string_view(reinterpret_cast<const char*>(s.pixels.data()),
                                              s.pixels.size() * sizeof(gpu::FilmPixel))});
}

FilmState readFilmState(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string() + ": no film state to resume from (written next to every image ember renders)");
  char magic[8];
  uint32_t header[4];
  f.read(magic, sizeof(magic));
  f.read(reinterpret_cast<char*>(header), sizeof(header));
  if (!f || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) throw InputError(path.string() + ": not an ember film state");
  FilmState s;
  s.width = header[0];
  s.height = header[1];
  s.spp = header[2];
  if (header[3] > (1u << 20) || uint64_t(s.width) * s.height > (uint64_t(1) << 28))
    throw InputError(path.string() + ": corrupt film state header");
  s.settings.resize(header[3]);
  f.read(s.settings.data(), std::streamsize(s.settings.size()));
  s.pixels.resize(size_t(s.width) * s.height);
  f.read(reinterpret_cast<char*>(s.pixels.data()), std::streamsize(s.pixels.size() * sizeof(gpu::FilmPixel)));
  if (!f) throw InputError(path.string() + ": truncated film state");
  return s;
}

}  // namespace ember
