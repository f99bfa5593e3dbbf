#include "volume/loading/volume_loading.h"

#include <sys/stat.h>

#include <fmt/format.h>

#include <chrono>

#include "io/atomic_file.h"
#include "shared/brick_layout.h"
#include "system/host_resources.h"
#include "volume/cache/brick_cache.h"
#include "volume/vdb/vdb_loader.h"

namespace ember {
namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string formatGiB(double bytes) { return fmt::format("{:.2f} GiB", bytes / double(1ull << 30)); }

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
  if (text == "verify") return BrickCacheMode::Verify;
  throw InputError(fmt::format("{} {}: must be auto, on, off or verify", what, text));
}

// The bricks, from the brick cache or built (through it when that pays).
static LoadedVolume loadBricks(const VolumeSpec& volume, const VolumeLoadOptions& options,
                               const std::function<void(const std::string&)>& warn) {
  LoadedVolume out;
  std::error_code ec;
  const uint64_t vdbBytes = std::filesystem::file_size(volume.file, ec);
  const bool verify = options.cache == BrickCacheMode::Verify;
  const bool useCache = options.cache == BrickCacheMode::On || verify ||
                        (options.cache == BrickCacheMode::Auto && !ec && vdbBytes >= kAutoCacheVdbBytes);
  const std::filesystem::path dir = options.cacheDir.empty() ? defaultBrickCacheDir() : options.cacheDir;
  // Before any brick is built: a pool that fits neither memory nor (cached)
  // the cache's disk is refused on one line, never left to an out-of-memory kill.
  auto checkFits = [&](const VolumeField& field, bool toDisk) {
    const uint64_t need = field.storedBrickBound * uint64_t(gpu::brick_block_words(volume.storage)) * 4ull;
    const uint64_t memory = memoryLeftBytes();
    if (need <= memory) return;
    const std::string what = fmt::format("{}{}: its bricks need up to {} ({} bricks of {} storage)",
                                         volume.sceneFile.empty() ? "" : volume.sceneFile.string() + ": volume.file ",
                                         volume.file.string(),
                                         formatGiB(double(need)), field.storedBrickBound, storageName(volume.storage));
    if (!toDisk)
      throw InputError(fmt::format("{}, more than the {} of memory this process has left; --cache on renders it out of core "
                                   "from a brick cache on disk, or a smaller volume.storage (u16, u8) shrinks it",
                                   what, formatGiB(double(memory))));
    const uint64_t disk = diskFreeBytes(dir);
    if (need > disk)
      throw InputError(fmt::format("{}, more than the {} of memory this process has left and the {} free in the brick cache "
                                   "folder {} (--cache-dir); a smaller volume.storage (u16, u8) shrinks it",
                                   what, formatGiB(double(memory)), formatGiB(double(disk)), dir.string()));
  };
  auto build = [&](const std::function<void(const std::string&)>& w, BlockPool::SegmentSink sink) {
    auto t = std::chrono::steady_clock::now();
    VolumeField field = loadVolumeField(volume, w, FieldReads::OnceAscending);
    out.readSeconds = since(t);
    checkFits(field, bool(sink));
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
  // The VDB's hash from the record of its last hashing when that names this
  // very file (a farm's frames and shards reuse it); `--cache verify` hashes it again.
  bool keyFromRecord = false;
  const std::string key = brickCacheKey(volume, verify ? fileContentHash(volume.file)
                                                       : recordedFileContentHash(volume.file, dir, keyFromRecord));
  const ContentCheck check = verify ? ContentCheck::Full : ContentCheck::Recorded;
  out.hashSeconds = since(t);
  const std::filesystem::path path = brickCachePath(dir, volume, key);
  std::string whyNot;
  t = std::chrono::steady_clock::now();
  // Every process that maps a cache holds its use lock shared while the pages
  // live, and a builder holds its build lock: N renders of one frame build it
  // once (the others wait, then map it), and eviction skips what is in use.
  auto waitFor = [&](long pid) {
    warn(fmt::format("brick cache {}: another process (pid {}) is building it; waiting", path.string(), pid));
  };
  auto lock = std::make_shared<BrickCacheLock>(path);
  lock->shareUse();  // held while the pool's pages live (readBrickCache ties it to the mapping)
  auto fromCache = [&](CachedBricks cached) {
    out.buildSeconds = since(t);
    for (auto& w : cached.warnings) warn(w);
    out.grid = std::move(cached.grid);
    out.field = std::move(cached.facts);
    out.fromCache = true;
    out.cache = fmt::format("used {}{}", path.string(),
                            cached.verifiedFromRecord ? " (its pool's check from the record of its build or last full check)"
                            : verify                  ? " (verified in full)"
                                                      : " (verified in full, recorded)");
    touchBrickCache(path);
    return std::move(out);
  };
  if (auto cached = readBrickCache(path, key, whyNot, check, lock)) return fromCache(std::move(*cached));

  // Build through the cache file: the pool goes to disk as it is built and is
  // then mapped, so a pool larger than memory is built and rendered out of core.
  std::vector<std::string> warnings;
  auto keep = [&](const std::string& m) {
    warnings.push_back(m);
    warn(m);
  };
  const uint64_t cap = brickCacheCapBytes(dir);  // before any work: a bad EMBER_CACHE_MAX_GIB is refused here
  try {
    // Another process may have built it meanwhile. One that waited reads it
    // without the build lock, so N waiters do not check a new pool one at a time.
    std::string whyNow;
    if (lock->beginBuild(waitFor)) {
      lock->endBuild();
      if (auto cached = readBrickCache(path, key, whyNow, check, lock)) return fromCache(std::move(*cached));
      lock->beginBuild(waitFor);
    }
    if (auto cached = readBrickCache(path, key, whyNow, check, lock)) {
      lock->endBuild();
      return fromCache(std::move(*cached));
    }
    BrickCacheWriter writer(path, key);
    BrickGrid built = build(keep, writer.sink());
    writer.commit(built, out.field, warnings);
    lock->endBuild();
    // The file at `path` is the one just written unless a process that takes no
    // lock replaced it: then it is read as any other cache, verified.
    struct stat sb {};
    const bool ours = ::stat(path.c_str(), &sb) == 0 && uint64_t(sb.st_dev) == writer.device() && uint64_t(sb.st_ino) == writer.inode();
    std::string whyNotAgain;
    auto mapped = readBrickCache(path, key, whyNotAgain, ours ? ContentCheck::Skip : ContentCheck::Full, lock);
    if (!mapped) throw OutputError(fmt::format("{}: written but not readable back ({})", path.string(), whyNotAgain));
    out.grid = std::move(mapped->grid);
    out.cache = whyNot == "none" ? fmt::format("written {}", path.string())
                                 : fmt::format("rebuilt {} (the old one was {})", path.string(), whyNot);
    const auto [evicted, freed] = evictBrickCaches(dir, path, cap);
    if (evicted)
      out.cache += fmt::format("; evicted {} least recently used cache{} ({:.2f} GiB) to stay under {:.2f} GiB", evicted,
                               evicted == 1 ? "" : "s", double(freed) / double(1ull << 30),
                               double(cap) / double(1ull << 30));
  } catch (const OutputError& e) {
    lock->endBuild();  // the others try (and may fail) on their own, not after this in-memory build
    // A full disk or an unwritable folder: no cache, and the render goes on from memory.
    warn(fmt::format("brick cache not written ({}); building the bricks in memory", e.what()));
    out.grid = build([](const std::string&) {}, {});
    out.cache = fmt::format("not written ({})", e.what());
  }
  return out;
}

VelocityLoad loadVelocity(const VolumeSpec& volume, const BrickGrid& grid, int latticeRefine, glm::vec2 shutter,
                          const std::function<void(const std::string&)>& warn) {
  VelocityLoad out;
  // Only while the shutter leaves frame time 0 (the VDB's).
  if (shutter == glm::vec2(0.0f)) return out;
  const auto t = std::chrono::steady_clock::now();
  std::optional<VelocitySource> src = loadVelocitySource(volume, grid.originVoxel, latticeRefine, warn);
  if (!src) return out;
  VelocityCellOptions vo;
  vo.shutter = shutter;
  vo.maxSpeed = volume.motion.maxSpeed > 0.0f ? src->indexSpeed(volume.motion.maxSpeed) : 0.0;
  out.cells = std::make_shared<const VelocityCells>(buildVelocityCells(grid, src->sampler, vo));
  out.grids = src->grids + ", " + src->why;
  out.seconds = since(t);
  return out;
}

LoadedVolume loadVolume(const VolumeSpec& volume, const VolumeLoadOptions& options,
                        const std::function<void(const std::string&)>& warn) {
  LoadedVolume out = loadBricks(volume, options, warn);
  out.velocity = loadVelocity(volume, out.grid, out.field.temperatureRefine, options.shutter, warn);
  return out;
}

}  // namespace ember
