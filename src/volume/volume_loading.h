// A scene's volume from its VDB to a brick grid, through the brick cache
// (volume/brick_cache.h) when that pays: what render, info, bench and converge
// share. It says what it did (cache used, written, rebuilt and why) and what
// each step cost, for `ember info` and the render log.
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "scene/scene.h"
#include "volume/brick_grid.h"
#include "volume/volume_field.h"

namespace ember {

// auto: cache volumes whose VDB is at least kAutoCacheVdbBytes (building
// smaller ones takes well under a second, less than hashing and mapping
// them would save); on: always; off: never read or write a cache.
enum class BrickCacheMode { Auto, On, Off };
inline constexpr uint64_t kAutoCacheVdbBytes = uint64_t(64) << 20;
// "auto", "on" or "off"; throws InputError naming `what` otherwise.
BrickCacheMode parseBrickCacheMode(const std::string& text, const std::string& what);

struct VolumeLoadOptions {
  BrickCacheMode cache = BrickCacheMode::Auto;
  std::filesystem::path cacheDir;  // empty: defaultBrickCacheDir()
};

struct LoadedVolume {
  VolumeField field;   // the field's facts (grid names, bounds); its bricks are in `grid`
  BrickGrid grid;
  std::string cache;   // what the brick cache did, one phrase ("off", "used <path>", ...)
  bool fromCache = false;
  double hashSeconds = 0;   // hashing the VDB for the cache key
  double readSeconds = 0;   // reading the VDB's grids (0 from the cache)
  double buildSeconds = 0;  // building bricks (from the cache: mapping and verifying it)
};

// `volume`'s grid names resolved (resolveGridNames). Warnings of the VDB load
// go to `warn`, from the cache too (it keeps them).
LoadedVolume loadVolume(const VolumeSpec& volume, const VolumeLoadOptions& options,
                        const std::function<void(const std::string&)>& warn);

}  // namespace ember
