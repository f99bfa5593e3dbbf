#include "volume/volume_loading.h"

#include <fmt/format.h>

#include <chrono>

#include "io/atomic_file.h"
#include "volume/brick_cache.h"
#include "volume/vdb_loader.h"

namespace ember {
namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The field's facts without its bricks (or the grids they stream from).
VolumeField factsOf(VolumeField f) {
  f.bricks.clear();
  f.produceSlab = nullptr;
  return f;
}

}  // namespace

BrickCacheMode parseBrickCacheMode(const std::string& text, const std::string& what) {
  if (text == "auto") return BrickCacheMode::Auto;
  if (text == "on") return BrickCacheMode::On;
  if (text == "off") return BrickCacheMode::Off;
  throw InputError(fmt::format("{} {}: must be auto, on or off", what, text));
}

LoadedVolume loadVolume(const VolumeSpec& volume, const VolumeLoadOptions& options,
                        const std::function<void(const std::string&)>& warn) {
  LoadedVolume out;
  std::error_code ec;
  const uint64_t vdbBytes = std::filesystem::file_size(volume.file, ec);
  const bool useCache = options.cache == BrickCacheMode::On ||
                        (options.cache == BrickCacheMode::Auto && !ec && vdbBytes >= kAutoCacheVdbBytes);
  auto build = [&](const std::function<void(const std::string&)>& w, BlockPool::SegmentSink sink) {
    auto t = std::chrono::steady_clock::now();
    VolumeField field = loadVolumeField(volume, w);
    out.readSeconds = since(t);
    t = std::chrono::steady_clock::now();
    BrickGrid grid = buildBrickGrid(field, volume.storage, 1.0f, std::move(sink));
    out.buildSeconds = since(t);
    out.field = factsOf(std::move(field));  // frees the grids
    return grid;
  };
  if (!useCache) {
    out.grid = build(warn, {});
    out.cache = options.cache == BrickCacheMode::Off
                    ? "off"
                    : fmt::format("off (auto: the VDB is {:.1f} MiB, under {} MiB; --cache on caches it)",
                                  double(vdbBytes) / (1 << 20), kAutoCacheVdbBytes >> 20);
    return out;
  }

  auto t = std::chrono::steady_clock::now();
  const std::string key = brickCacheKey(volume, fileContentHash(volume.file));
  out.hashSeconds = since(t);
  const std::filesystem::path dir = options.cacheDir.empty() ? defaultBrickCacheDir() : options.cacheDir;
  const std::filesystem::path path = brickCachePath(dir, volume, key);
  std::string whyNot;
  t = std::chrono::steady_clock::now();
  if (auto cached = readBrickCache(path, key, whyNot)) {
    out.buildSeconds = since(t);
    for (auto& w : cached->warnings) warn(w);
    out.grid = std::move(cached->grid);
    out.field = std::move(cached->facts);
    out.fromCache = true;
    out.cache = fmt::format("used {}", path.string());
    return out;
  }

  // Build through the cache file: the pool goes to disk as it is built and is
  // then mapped, so a pool larger than memory is built and rendered out of core.
  std::vector<std::string> warnings;
  auto keep = [&](const std::string& m) {
    warnings.push_back(m);
    warn(m);
  };
  try {
    BrickCacheWriter writer(path, key);
    BrickGrid built = build(keep, writer.sink());
    writer.commit(built, out.field, warnings);
    std::string whyNotAgain;
    auto mapped = readBrickCache(path, key, whyNotAgain, /*verifyContent=*/false);
    if (!mapped) throw OutputError(fmt::format("{}: written but not readable back ({})", path.string(), whyNotAgain));
    out.grid = std::move(mapped->grid);
    out.cache = whyNot == "none" ? fmt::format("written {}", path.string())
                                 : fmt::format("rebuilt {} (the old one was {})", path.string(), whyNot);
  } catch (const OutputError& e) {
    // A full disk or an unwritable folder: no cache, and the render goes on from memory.
    warn(fmt::format("brick cache not written ({}); building the bricks in memory", e.what()));
    out.grid = build([](const std::string&) {}, {});
    out.cache = fmt::format("not written ({})", e.what());
  }
  return out;
}

}  // namespace ember
