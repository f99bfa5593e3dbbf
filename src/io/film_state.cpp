#include "io/film_state.h"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"
#include "render/render_identity.h"
#include "scene/scene.h"

namespace ember {

namespace {
// Format 4 (kFilmFormatVersion): double-double sums with replicate 0's, sample ranges, seconds.
constexpr char kMagic[8] = {'E', 'M', 'B', 'F', 'I', 'L', 'M', '4'};
constexpr char kOlderMagic[7] = {'E', 'M', 'B', 'F', 'I', 'L', 'M'};

struct Header {
  uint32_t width, height, spp, settingsBytes, rangeCount, pad;
  double seconds;
};
static_assert(sizeof(Header) == 32);

// The adaptive state's section, after the pixels.
constexpr char kAdaptiveMagic[8] = {'E', 'M', 'B', 'A', 'D', 'A', 'P', 'T'};
struct AdaptiveHeader {
  uint32_t tileSize, refinements, tiles, sections;  // sections: kPlanShape if the plan's noise and cost follow the counts
};
constexpr uint32_t kPlanShape = 1u;
static_assert(sizeof(AdaptiveHeader) == 16);
}  // namespace

std::string describeRanges(const std::vector<SampleRange>& ranges) {
  std::string s;
  for (const SampleRange& r : ranges) s += fmt::format("{}[{}, {})", s.empty() ? "" : " ", r.first, r.end);
  return s.empty() ? "none" : s;
}

std::filesystem::path filmStatePath(const std::filesystem::path& image) { return image.string() + ".film"; }

void writeFilmState(const std::filesystem::path& path, const FilmState& s) {
  const Header h{s.width, s.height, s.spp, uint32_t(s.settings.size()), uint32_t(s.ranges.size()), 0u, s.seconds};
  auto bytes = [](const auto* p, size_t n) { return std::string_view(reinterpret_cast<const char*>(p), n); };
  std::vector<std::string_view> parts{std::string_view(kMagic, sizeof(kMagic)), bytes(&h, sizeof(h)),
                                      bytes(s.ranges.data(), s.ranges.size() * sizeof(SampleRange)), s.settings,
                                      bytes(s.pixels.data(), s.pixels.size() * sizeof(gpu::FilmPixel))};
  const AdaptiveFilm& a = s.adaptive;
  const bool shape = !a.planNoise.empty();
  if (shape && (a.planNoise.size() != a.planned.size() || a.planCost.size() != a.planned.size()))
    throw std::logic_error("writeFilmState: the adaptive plan's shape is of another film");
  const AdaptiveHeader ah{a.tileSize, a.refinements, uint32_t(a.planned.size()), shape ? kPlanShape : 0u};
  if (!a.empty()) {
    parts.insert(parts.end(), {std::string_view(kAdaptiveMagic, sizeof(kAdaptiveMagic)), bytes(&ah, sizeof(ah)),
                               bytes(a.planned.data(), a.planned.size() * 4)});
    if (shape)
      parts.insert(parts.end(), {bytes(a.planNoise.data(), a.planNoise.size() * 4), bytes(a.planCost.data(), a.planCost.size() * 4)});
  }
  writeFileAtomically(path, parts);
}

FilmState readFilmState(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string() + ": no film state (written next to every image ember renders)");
  char magic[8];
  Header h{};
  f.read(magic, sizeof(magic));
  if (f && std::memcmp(magic, kOlderMagic, sizeof(kOlderMagic)) == 0 && magic[7] != kMagic[7])
    throw InputError(fmt::format("{}: a film state of an older ember (its film format predates {}, which this one reads): "
                                 "render it again",
                                 path.string(), kFilmFormatVersion));
  f.read(reinterpret_cast<char*>(&h), sizeof(h));
  if (!f || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) throw InputError(path.string() + ": not an ember film state");
  FilmState s;
  s.width = h.width;
  s.height = h.height;
  s.spp = h.spp;
  s.seconds = h.seconds;
  if (h.settingsBytes > (1u << 20) || uint64_t(s.width) * s.height > (uint64_t(1) << 28) || h.rangeCount > (1u << 16) ||
      !(h.seconds >= 0.0))
    throw InputError(path.string() + ": corrupt film state header");
  s.ranges.resize(h.rangeCount);
  f.read(reinterpret_cast<char*>(s.ranges.data()), std::streamsize(s.ranges.size() * sizeof(SampleRange)));
  uint64_t total = 0;
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    const SampleRange& r = s.ranges[i];
    if (r.end <= r.first || (i > 0 && r.first < s.ranges[i - 1].end))
      throw InputError(fmt::format("{}: corrupt film state (sample ranges {})", path.string(), describeRanges(s.ranges)));
    total += r.count();
  }
  if (f && total != s.spp) throw InputError(fmt::format("{}: corrupt film state (ranges hold {} spp, its header says {})",
                                                         path.string(), total, s.spp));
  s.settings.resize(h.settingsBytes);
  f.read(s.settings.data(), std::streamsize(s.settings.size()));
  s.pixels.resize(size_t(s.width) * s.height);
  f.read(reinterpret_cast<char*>(s.pixels.data()), std::streamsize(s.pixels.size() * sizeof(gpu::FilmPixel)));
  if (!f) throw InputError(path.string() + ": truncated film state");
  if (f.peek() != std::char_traits<char>::eof()) {
    char am[8];
    AdaptiveHeader ah{};
    f.read(am, sizeof(am));
    f.read(reinterpret_cast<char*>(&ah), sizeof(ah));
    if (!f || std::memcmp(am, kAdaptiveMagic, sizeof(am)) != 0) throw InputError(path.string() + ": corrupt film state (bytes past its end)");
    const uint64_t tilesX = ah.tileSize ? (uint64_t(s.width) + ah.tileSize - 1) / ah.tileSize : 0;
    const uint64_t tilesY = ah.tileSize ? (uint64_t(s.height) + ah.tileSize - 1) / ah.tileSize : 0;
    if (ah.tileSize == 0 || ah.tiles != tilesX * tilesY) throw InputError(path.string() + ": corrupt film state (adaptive tiles)");
    AdaptiveFilm& a = s.adaptive;
    a.tileSize = ah.tileSize;
    a.refinements = ah.refinements;
    a.planned.resize(ah.tiles);
    f.read(reinterpret_cast<char*>(a.planned.data()), std::streamsize(a.planned.size() * 4));
    if (ah.sections & ~kPlanShape) throw InputError(path.string() + ": corrupt film state (adaptive sections)");
    if (ah.sections & kPlanShape) {
      a.planNoise.resize(ah.tiles);
      a.planCost.resize(ah.tiles);
      f.read(reinterpret_cast<char*>(a.planNoise.data()), std::streamsize(a.planNoise.size() * 4));
      f.read(reinterpret_cast<char*>(a.planCost.data()), std::streamsize(a.planCost.size() * 4));
    }
    if (!f) throw InputError(path.string() + ": truncated film state (adaptive section)");
    for (size_t t = 0; t < a.planNoise.size(); ++t)
      if (!(a.planNoise[t] >= 0.0f && a.planNoise[t] < 1e30f) || !(a.planCost[t] > 0.0f && a.planCost[t] < 1e30f))
        throw InputError(path.string() + ": corrupt film state (the adaptive plan's noise)");
    // Every pixel of a tile holds one count, and no count reaches past the sample indices a render uses.
    std::vector<double> tileCount(ah.tiles, -1.0);
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        const double n = s.pixels[size_t(y) * s.width + x].samples;
        double& c = tileCount[(y / a.tileSize) * tilesX + x / a.tileSize];
        if (c >= 0.0 && c != n) throw InputError(path.string() + ": corrupt film state (a tile's pixels hold different counts)");
        c = n;
      }
    for (uint32_t t = 0; t < ah.tiles; ++t)
      if (a.planned[t] > (1u << 31) || !(tileCount[t] <= double(1u << 31)))
        throw InputError(path.string() + ": corrupt film state (adaptive counts)");
  }
  if (f.peek() != std::char_traits<char>::eof()) throw InputError(path.string() + ": corrupt film state (bytes past its end)");
  return s;
}

}  // namespace ember
