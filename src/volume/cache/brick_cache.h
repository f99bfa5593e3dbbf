// Brick cache files: a built brick grid on disk, so the second render of a big
// volume maps its bricks instead of reading the VDB and building them again,
// and so a pool larger than memory can be rendered out of core (the device
// reads the mapped file in place; the operating system pages it in and out).
//
// Layout (docs/design.md, "Brick cache"): a 4 KiB header block, then the voxel
// pool's segments end to end (4 KiB-aligned, so each is imported as a device
// page in place), then the brick headers, the emission table and a JSON record
// of the field's facts (grid names, bounds, load warnings). The key is the
// VDB's content hash and the scene settings that shape bricks
// (brickShapingFields); the header also holds a checksum of itself and the
// facts, and the grid's content hash, which reading recomputes over the whole
// file: a truncated, corrupt or stale cache is reported and rebuilt, never used.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/hasher.h"
#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/bricks/volume_field.h"

namespace ember {

// Bumped whenever the bricks a build makes, or this file layout, change.
inline constexpr uint32_t kBrickCacheFormat = 2;  // 2: the sparse brick table
// A hash of the sources that build bricks (the build's generated
// brick_builder_hash.h): part of the key, so a changed builder never maps a
// cache an older build wrote, whether or not the format number was bumped.
extern const char* const kBrickBuilderHash;

// EMBER_CACHE_DIR, else $XDG_CACHE_HOME/ember/bricks, else ~/.cache/ember/bricks.
std::filesystem::path defaultBrickCacheDir();

// XXH3-64 of a file's bytes, as 16 hex digits (streamed; throws InputError naming it).
std::string fileContentHash(const std::filesystem::path& file);

// The cache key of a volume whose grid names are resolved: the VDB's content
// hash, the settings that shape its bricks and kBrickCacheFormat, as 16 hex digits.
std::string brickCacheKey(const VolumeSpec& volume, const std::string& vdbContentHash);

// Where the cache of `volume` under `key` lives in `dir`: "<vdb stem>-<key>.bricks".
std::filesystem::path brickCachePath(const std::filesystem::path& dir, const VolumeSpec& volume, const std::string& key);

struct CachedBricks {
  BrickGrid grid;            // pool mapped from the file; knownContentHash verified
  VolumeField facts;         // grid names, bounds, temperature range (no bricks)
  std::vector<std::string> warnings;  // what loading the VDB warned about, said again
  bool verifiedFromRecord = false;    // the pool's hash was taken from the record of its build or a full check
};

// The locks of one cache: fcntl record locks (which NFS honours) on two bytes
// of "<cache>.lock" next to it. The build byte, exclusive while one process
// builds the cache: the others wait, then map what it wrote (one build, not
// N). The use byte, shared while a process maps the cache: eviction takes it
// exclusively without waiting and skips a cache it cannot take. One object
// per cache and process (a process's fcntl locks on a file all go at the
// first close of any descriptor of it, so the file is opened once). Where no
// lock file can be made (a read-only folder) it holds nothing and caches work
// as before, unshared.
class BrickCacheLock {
 public:
  explicit BrickCacheLock(const std::filesystem::path& cache);
  ~BrickCacheLock();
  BrickCacheLock(const BrickCacheLock&) = delete;
  BrickCacheLock& operator=(const BrickCacheLock&) = delete;

  bool held() const { return fd_ >= 0; }
  // Shared use: waits while an eviction deletes the cache.
  void shareUse();
  // The build byte, exclusively; `onWait` is called (with the holder's pid,
  // as its host sees it) when another process builds. True when it waited.
  bool beginBuild(const std::function<void(long)>& onWait = {});
  void endBuild();
  // The use byte exclusively, without waiting: false when any process maps the
  // cache (this one included). Released with the object. Where the file
  // system has no record locks (NFS without its lock manager: ENOLCK) it is
  // true, and eviction works as it did before locks.
  bool tryEvict();

 private:
  int fd_ = -1;
  std::string path_;
};

// How readBrickCache checks the pool's content hash. Full: always (the pool
// read once more; `--cache verify`). Recorded: unless "<cache>.verified" says
// this very file (device, inode, size, modification time) passed a full check
// (then its header, indices and checksum are checked, not the pool's bytes).
// Skip: a file this process has just written and hashed.
enum class ContentCheck { Full, Recorded, Skip };

// Where a cache's record of its last full check lives.
std::filesystem::path verifiedRecordPath(const std::filesystem::path& cache);

// fileContentHash(file), from a record in `cacheDir`/vdb-keys when it names
// this very file (device, inode, size, modification time); the hash is
// recorded there after computing it. `fromRecord` says which.
std::string recordedFileContentHash(const std::filesystem::path& file, const std::filesystem::path& cacheDir, bool& fromRecord);

// The cache at `path` if it exists, is whole and holds `key`; otherwise
// nullopt and, in `whyNot`, why ("none", or what is wrong with it). A full
// check that passes is recorded (ContentCheck). `lock`, if given, is held as
// long as the mapping (the pool's pages) lives.
std::optional<CachedBricks> readBrickCache(const std::filesystem::path& path, const std::string& key, std::string& whyNot,
                                           ContentCheck check = ContentCheck::Recorded,
                                           std::shared_ptr<BrickCacheLock> lock = nullptr);

// How much the cache folder may hold: EMBER_CACHE_MAX_GIB, else half of its
// disk's free space plus what its caches hold now (a sequence of frames must
// not fill the disk).
// Throws std::invalid_argument (one line naming the variable) for anything but a finite
// number of GiB in [0, 2^33]; the loader asks before it builds anything.
uint64_t brickCacheCapBytes(const std::filesystem::path& dir);
uint64_t parseCacheMaxGib(const char* text);

// Deletes the least recently used caches in `dir` (by access time, which
// a use renews) other than `keep` and other than those another process maps
// (BrickCacheLock) until the caches hold at most `capBytes`; returns how many
// and their bytes.
std::pair<uint64_t, uint64_t> evictBrickCaches(const std::filesystem::path& dir, const std::filesystem::path& keep,
                                               uint64_t capBytes);

// Marks a cache as just used (its access time), for evictBrickCaches.
void touchBrickCache(const std::filesystem::path& path);

// Writes a cache while the grid is built: the pool goes to the file segment by
// segment (BlockPool's sink), the rest at commit(). Until commit() the file
// is a temporary one next to `path`; an error or destruction without commit()
// removes it, so a full disk or an interrupted build leaves no partial cache.
class BrickCacheWriter {
 public:
  BrickCacheWriter(const std::filesystem::path& path, std::string key);
  ~BrickCacheWriter();
  BrickCacheWriter(const BrickCacheWriter&) = delete;
  BrickCacheWriter& operator=(const BrickCacheWriter&) = delete;

  // The sink for the pool being built (throws OutputError when the disk is full).
  BlockPool::SegmentSink sink();
  // Writes the grid's headers, emission table and facts, then renames the
  // file into place. The pool must have been built through sink() and finished.
  void commit(const BrickGrid& grid, const VolumeField& facts, const std::vector<std::string>& warnings);

 private:
  void write(const void* data, uint64_t bytes);
 public:
  // The written file's device and inode (after commit): what a reader of `path` must find there.
  uint64_t device() const { return device_; }
  uint64_t inode() const { return inode_; }

 private:
  uint64_t device_ = 0, inode_ = 0;
  std::filesystem::path path_, tmp_;
  std::string key_;
  int fd_ = -1;
  uint64_t written_ = 0;
  Hasher poolHash_;  // over the pool as it is written (poolHash of the built grid)
};

}  // namespace ember
