// A scene's volume from its VDB to a brick grid, through the brick cache
// (volume/cache/brick_cache.h) when that pays: what render, info, bench and converge
// share. It says what it did (cache used, written, rebuilt and why) and what
// each step cost, for `ember info` and the render log.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/motion/velocity_cells.h"
#include "volume/bricks/volume_field.h"

namespace ember {

// auto: cache volumes whose VDB is at least kAutoCacheVdbBytes (building
// smaller ones takes well under a second, less than hashing and mapping
// them would save); on: always; off: never read or write a cache.
enum class BrickCacheMode { Auto, On, Off, Verify };  // Verify: On, every check in full (no records)
inline constexpr uint64_t kAutoCacheVdbBytes = uint64_t(64) << 20;
// "auto", "on", "off" or "verify"; throws InputError naming `what` otherwise.
BrickCacheMode parseBrickCacheMode(const std::string& text, const std::string& what);

struct VolumeLoadOptions {
  BrickCacheMode cache = BrickCacheMode::Auto;
  std::filesystem::path cacheDir;  // empty: defaultBrickCacheDir()
  glm::vec2 shutter{0.0f};         // camera.shutter: velocity blur is sampled for it (volume/motion/velocity_cells.h)
};

// Velocity blur (volume.motion): the velocity cells for a shutter, read from
// the VDB's velocity grid (a brick cache holds no velocity: it is sampled per
// render's shutter). `cells` is null without a velocity grid or with the shutter at frame time 0.
struct VelocityLoad {
  std::shared_ptr<const VelocityCells> cells;
  std::string grids;      // what was read and why
  double seconds = 0;     // reading the velocity grid and building the cells
};
// latticeRefine: the bricks' lattice is the density grid's refined this many times (VolumeField::temperatureRefine).
VelocityLoad loadVelocity(const VolumeSpec& volume, const BrickGrid& grid, int latticeRefine, glm::vec2 shutter,
                          const std::function<void(const std::string&)>& warn);

struct LoadedVolume {
  VolumeField field;   // the field's facts (grid names, bounds); its bricks are in `grid`
  BrickGrid grid;
  std::string cache;   // what the brick cache did, one phrase ("off", "used <path>", ...)
  bool fromCache = false;
  double hashSeconds = 0;   // hashing the VDB for the cache key
  double readSeconds = 0;   // reading the VDB's grids (0 from the cache)
  double buildSeconds = 0;  // building bricks (from the cache: mapping and verifying it)
  VelocityLoad velocity;     // volume.motion's velocity blur for options.shutter
};

// `volume`'s grid names resolved (resolveGridNames). Warnings of the VDB load
// go to `warn`, from the cache too (it keeps them).
LoadedVolume loadVolume(const VolumeSpec& volume, const VolumeLoadOptions& options,
                        const std::function<void(const std::string&)>& warn);

}  // namespace ember
