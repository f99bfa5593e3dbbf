#include "volume/cache/brick_cache.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "brick_builder_hash.h"
#include "io/atomic_file.h"
#include "io/hasher.h"
#include "shared/brick_layout.h"
#include "volume/bricks/brick_shaping.h"

namespace ember {
namespace {

constexpr char kMagic[8] = {'E', 'M', 'B', 'R', 'I', 'C', 'K', 'S'};
constexpr uint64_t kHeaderBlock = 4096;

// The file's first block. Plain data, written and read as bytes by the same
// build (kBrickCacheFormat changes with it; kBrickBuilderHash, which hashes this file too, by itself).
struct FileHeader {
  char magic[8];
  uint32_t format;
  uint32_t storage;
  char key[24];                 // brickCacheKey, NUL-terminated
  uint64_t fileBytes;           // the whole file: a truncated one is refused before it is read
  uint64_t poolBlocks, wordsPerBlock, poolBytes;  // pool at kHeaderBlock, poolBytes long (padded segments)
  uint64_t headersOffset, headerCount;  // the brick table's headers (BrickTable.headers)
  uint64_t nodesOffset, nodeCount;      // and nodes
  uint64_t emissionOffset, emissionCount;
  uint64_t factsOffset, factsBytes;
  gpu::BrickGridInfo info;
  glm::ivec3 originVoxel;
  float brickWorldVolume;
  BrickGridStats stats;
  uint64_t contentHash;         // BrickGrid::contentHash of what the file holds
  uint64_t checksum;            // XXH3 of this header (checksum 0) and the facts
};
static_assert(sizeof(FileHeader) <= kHeaderBlock, "the header fits its block");
static_assert(std::is_trivially_copyable_v<FileHeader>, "the header is written as bytes");

uint64_t nodeCount(glm::uvec3 brickDims) {
  const glm::uvec3 n = gpu::brick_node_dims(brickDims);
  return uint64_t(n.x) * n.y * n.z;
}

// Whether offset + count x element <= end, with no step wrapping around 2^64.
bool sectionFits(uint64_t offset, uint64_t count, uint64_t element, uint64_t end) {
  uint64_t bytes = 0, last = 0;
  return !__builtin_mul_overflow(count, element, &bytes) && !__builtin_add_overflow(offset, bytes, &last) && last <= end;
}

uint64_t headerChecksum(FileHeader h, const std::string& facts) {
  h.checksum = 0;
  Hasher c;
  c.addValue(h);
  c.addBytes(facts.data(), facts.size());
  return c.digest();
}

nlohmann::json factsJson(const VolumeField& f, const std::vector<std::string>& warnings) {
  std::vector<double> m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m.push_back(f.worldFromIndex[i][j]);
  auto iv = [](glm::ivec3 v) { return std::vector<int>{v.x, v.y, v.z}; };
  return {{"grid_names", f.gridNames},   {"density_grid", f.densityGrid}, {"emission_grid", f.emissionGrid},
          {"temperature_max", f.temperatureMax}, {"file_bytes", f.fileBytes}, {"voxel_min", iv(f.voxelMin)},
          {"voxel_max", iv(f.voxelMax)}, {"brick_min", iv(f.brickMin)}, {"brick_max", iv(f.brickMax)},
          {"world_from_index", m},       {"warnings", warnings},
          {"temperature_refine", f.temperatureRefine}, {"mapping_error", f.mappingError},
          {"refined_mapping_error", f.refinedMappingError}};
}

void readFacts(const nlohmann::json& j, VolumeField& f, std::vector<std::string>& warnings) {
  f.gridNames = j.at("grid_names").get<std::vector<std::string>>();
  f.densityGrid = j.at("density_grid").get<std::string>();
  f.emissionGrid = j.at("emission_grid").get<std::string>();
  f.temperatureMax = j.at("temperature_max").get<float>();
  f.fileBytes = j.at("file_bytes").get<uint64_t>();
  auto iv = [&](const char* k) {
    auto v = j.at(k).get<std::vector<int>>();
    return glm::ivec3(v.at(0), v.at(1), v.at(2));
  };
  f.voxelMin = iv("voxel_min");
  f.voxelMax = iv("voxel_max");
  f.brickMin = iv("brick_min");
  f.brickMax = iv("brick_max");
  auto m = j.at("world_from_index").get<std::vector<double>>();
  for (int i = 0; i < 4; ++i)
    for (int j2 = 0; j2 < 4; ++j2) f.worldFromIndex[i][j2] = m.at(size_t(4 * i + j2));
  warnings = j.at("warnings").get<std::vector<std::string>>();
  f.temperatureRefine = j.value("temperature_refine", 1);
  f.mappingError = j.value("mapping_error", -1.0);
  f.refinedMappingError = j.value("refined_mapping_error", -1.0);
}

uint64_t alignUp(uint64_t v) { return (v + kHeaderBlock - 1) / kHeaderBlock * kHeaderBlock; }

}  // namespace

namespace {

// A mapped cache whose file shrinks under the render (truncated, or on NFS
// evicted by another node) raises SIGBUS on the next read of a lost page. The
// handler names the cache and exits with EX_TEMPFAIL (75), so a farm requeues
// the task; anything else is SIGBUS's default. The table is read inside the
// handler: fixed slots, atomics, no allocation.
constexpr int kMappedSlots = 32;
struct MappedSlot {
  std::atomic<uintptr_t> base{0};
  std::atomic<uint64_t> size{0};
  char message[600] = {0};
};
MappedSlot gMapped[kMappedSlots];
struct sigaction gPreviousBus {};

void onSigbus(int sig, siginfo_t* info, void* context) {
  const uintptr_t a = reinterpret_cast<uintptr_t>(info ? info->si_addr : nullptr);
  for (MappedSlot& s : gMapped) {
    const uintptr_t b = s.base.load(std::memory_order_acquire);
    if (b != 0 && a >= b && a - b < s.size.load(std::memory_order_relaxed)) {
      ssize_t ignored = ::write(STDERR_FILENO, s.message, std::strlen(s.message));
      (void)ignored;
      ::_exit(75);
    }
  }
  ::sigaction(SIGBUS, &gPreviousBus, nullptr);  // not a cache: what SIGBUS would have done
  (void)sig;
  (void)context;
  ::raise(SIGBUS);
}

// Registers [base, base + size) as the mapping of cache `path`; returns its slot (-1: table full, unguarded).
int guardMapping(const void* base, uint64_t size, const std::filesystem::path& path) {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_sigaction = onSigbus;
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGBUS, &sa, &gPreviousBus);
  });
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  for (int i = 0; i < kMappedSlots; ++i) {
    MappedSlot& s = gMapped[i];
    if (s.base.load() != 0) continue;
    std::snprintf(s.message, sizeof(s.message),
                  "ember: error: %s: the brick cache changed while mapped (truncated, or evicted by another "
                  "process); run again to rebuild it\n",
                  path.c_str());
    s.size.store(size);
    s.base.store(reinterpret_cast<uintptr_t>(base), std::memory_order_release);
    return i;
  }
  return -1;
}

void unguardMapping(int slot) {
  if (slot >= 0) gMapped[slot].base.store(0, std::memory_order_release);
}

}  // namespace

std::filesystem::path defaultBrickCacheDir() {
  if (const char* d = std::getenv("EMBER_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "ember" / "bricks";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "ember" / "bricks";
  return std::filesystem::temp_directory_path() / "ember-bricks";
}

namespace {

// What a record of a check holds about the file it checked: device, inode,
// size and modification time (ns). A file is recorded only when its mtime lies
// kSettledSeconds in the past, so a change in place later, even within the
// file system's timestamp tick of its writing, moves the mtime off the record.
constexpr double kSettledSeconds = 2.0;
std::string fileIdentity(const struct stat& sb) {
  return fmt::format("{} {} {} {}", uint64_t(sb.st_dev), uint64_t(sb.st_ino), uint64_t(sb.st_size),
                     int64_t(sb.st_mtim.tv_sec) * 1000000000 + int64_t(sb.st_mtim.tv_nsec));
}
bool settled(const struct stat& sb) {
  struct timespec now {};
  ::clock_gettime(CLOCK_REALTIME, &now);
  return double(now.tv_sec - sb.st_mtim.tv_sec) + 1e-9 * double(now.tv_nsec - sb.st_mtim.tv_nsec) >= kSettledSeconds;
}
// The value recorded for `sb`'s file in `record`, or "" when there is none or it is of another file (or version).
std::string recorded(const std::filesystem::path& record, const struct stat& sb) {
  std::ifstream f(record);
  std::string identity, value;
  if (!std::getline(f, identity) || !std::getline(f, value) || identity != fileIdentity(sb)) return "";
  return value;
}
void record(const std::filesystem::path& record, const struct stat& sb, const std::string& value) {
  if (!settled(sb)) return;
  try {
    writeFileAtomically(record, fileIdentity(sb) + "\n" + value + "\n");
  } catch (const std::exception&) {
    // A read-only folder: checks are not recorded, and are made again next time.
  }
}

}  // namespace

std::filesystem::path verifiedRecordPath(const std::filesystem::path& cache) { return cache.string() + ".verified"; }

std::string recordedFileContentHash(const std::filesystem::path& file, const std::filesystem::path& cacheDir, bool& fromRecord) {
  fromRecord = false;
  struct stat sb {};
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(file, ec);
  const std::string name = absolute.string();
  const std::filesystem::path rec = cacheDir / "vdb-keys" / (contentHash(name.data(), name.size()) + ".key");
  if (::stat(file.c_str(), &sb) == 0) {
    const std::string v = recorded(rec, sb);
    if (!v.empty()) {
      fromRecord = true;
      return v;
    }
  }
  const std::string h = fileContentHash(file);
  struct stat after {};
  if (::stat(file.c_str(), &after) == 0 && fileIdentity(after) == fileIdentity(sb)) {  // not changed while hashed
    std::filesystem::create_directories(rec.parent_path(), ec);
    record(rec, after, h);
  }
  return h;
}

std::string fileContentHash(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(fmt::format("{}: cannot be read ({})", file.string(), std::strerror(errno)));
  posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);
  Hasher h;
  std::vector<char> buf(size_t(8) << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputError(fmt::format("{}: cannot be read ({})", file.string(), std::strerror(e)));
    }
    if (n == 0) break;
    h.addBytes(buf.data(), size_t(n));
  }
  ::close(fd);
  return h.hex();
}

const char* const kBrickBuilderHash = EMBER_BRICK_BUILDER_HASH;

std::string brickCacheKey(const VolumeSpec& volume, const std::string& vdbContentHash) {
  std::string text = fmt::format("format={}\nbuilder={}\nvdb={}\n", kBrickCacheFormat, kBrickBuilderHash, vdbContentHash);
  for (auto& [k, v] : brickShapingFields(volume)) text += k + "=" + v + "\n";
  return contentHash(text.data(), text.size());
}

std::filesystem::path brickCachePath(const std::filesystem::path& dir, const VolumeSpec& volume, const std::string& key) {
  return dir / (volume.file.stem().string() + "-" + key + ".bricks");
}

namespace {

std::filesystem::path lockPathOf(const std::filesystem::path& cache) { return cache.string() + ".lock"; }

// The lock files this process holds a lock on (fcntl locks are per process:
// a second descriptor of one, once closed, would drop them all).
std::mutex heldLocksMutex;
std::vector<std::string> heldLocks;
bool holdsLock(const std::string& p) {
  std::lock_guard<std::mutex> g(heldLocksMutex);
  return std::find(heldLocks.begin(), heldLocks.end(), p) != heldLocks.end();
}
void registerLock(const std::string& p, bool held) {
  std::lock_guard<std::mutex> g(heldLocksMutex);
  auto it = std::find(heldLocks.begin(), heldLocks.end(), p);
  if (held && it == heldLocks.end()) heldLocks.push_back(p);
  if (!held && it != heldLocks.end()) heldLocks.erase(it);
}

}  // namespace

namespace {
constexpr off_t kBuildByte = 0, kUseByte = 1;

// F_SETLK / F_SETLKW of one byte; false (errno set) when not taken.
bool lockByte(int fd, off_t byte, short type, bool wait) {
  struct flock l {};
  l.l_type = type;
  l.l_whence = SEEK_SET;
  l.l_start = byte;
  l.l_len = 1;
  for (;;) {
    if (::fcntl(fd, wait ? F_SETLKW : F_SETLK, &l) == 0) return true;
    if (errno != EINTR) return false;
  }
}
}  // namespace

BrickCacheLock::BrickCacheLock(const std::filesystem::path& cache) : path_(lockPathOf(cache).string()) {
  if (holdsLock(path_)) return;  // this process has it open already: a second descriptor would drop its locks
  std::error_code ec;
  std::filesystem::create_directories(cache.parent_path(), ec);  // the first render of an empty folder locks too
  // 0666 (less the umask): other users' renders of a shared folder must open it to lock it.
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ >= 0) registerLock(path_, true);
}

BrickCacheLock::~BrickCacheLock() {
  if (fd_ >= 0) {
    ::close(fd_);  // releases every lock it holds
    registerLock(path_, false);
  }
}

void BrickCacheLock::shareUse() {
  if (fd_ >= 0) lockByte(fd_, kUseByte, F_RDLCK, true);
}

// Whether a failed F_SETLK means another process holds the lock (not a file
// system without record locks).
bool heldElsewhere() { return errno == EAGAIN || errno == EACCES; }

bool BrickCacheLock::beginBuild(const std::function<void(long)>& onWait) {
  if (fd_ < 0 || lockByte(fd_, kBuildByte, F_WRLCK, false)) return false;
  if (!heldElsewhere()) return false;  // no record locks here: build unlocked, as before
  if (onWait) {
    struct flock l {};
    l.l_type = F_WRLCK;
    l.l_whence = SEEK_SET;
    l.l_start = kBuildByte;
    l.l_len = 1;
    ::fcntl(fd_, F_GETLK, &l);
    onWait(l.l_type == F_UNLCK ? 0L : long(l.l_pid));
  }
  lockByte(fd_, kBuildByte, F_WRLCK, true);
  return true;
}

void BrickCacheLock::endBuild() {
  if (fd_ >= 0) lockByte(fd_, kBuildByte, F_UNLCK, false);
}

bool BrickCacheLock::tryEvict() {
  if (fd_ < 0) return false;  // this process maps it, or no lock file could be made
  return lockByte(fd_, kUseByte, F_WRLCK, false) || !heldElsewhere();
}

std::optional<CachedBricks> readBrickCache(const std::filesystem::path& path, const std::string& key, std::string& whyNot,
                                           ContentCheck check, std::shared_ptr<BrickCacheLock> lock) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    whyNot = errno == ENOENT ? "none" : fmt::format("unreadable ({})", std::strerror(errno));
    return std::nullopt;
  }
  struct stat sb {};
  FileHeader h{};
  const bool readHeader = ::fstat(fd, &sb) == 0 && ::pread(fd, &h, sizeof(h), 0) == ssize_t(sizeof(h));
  if (!readHeader || std::memcmp(h.magic, kMagic, 8) != 0) {
    ::close(fd);
    whyNot = "not a brick cache (truncated or corrupt header)";
    return std::nullopt;
  }
  if (h.format != kBrickCacheFormat || std::string(h.key, strnlen(h.key, sizeof(h.key))) != key) {
    ::close(fd);
    whyNot = h.format != kBrickCacheFormat ? fmt::format("stale (format {}, this ember writes {})", h.format, kBrickCacheFormat)
                                           : "stale (another key)";
    return std::nullopt;
  }
  const uint64_t size = uint64_t(sb.st_size);
  const uint64_t blockBytes = uint64_t(gpu::brick_block_words(h.storage)) * 4;
  // Every section [offset, offset + count x element) must end by the next one's offset and the file's
  // end, computed without wrapping: a crafted offset near 2^64 must not pass by overflow.
  const bool consistent =
      h.fileBytes == size && h.wordsPerBlock * 4 == blockBytes && h.poolBlocks > 0 &&
      sectionFits(0, h.poolBlocks, blockBytes, h.poolBytes) && sectionFits(kHeaderBlock, h.poolBytes, 1, h.headersOffset) &&
      h.headerCount % EMBER_BRICK_NODE_BRICKS == 0 && h.headerCount > 0 &&
      sectionFits(h.headersOffset, h.headerCount, sizeof(gpu::BrickHeader), h.nodesOffset) &&
      h.nodeCount == nodeCount(h.info.brick_dims) && sectionFits(h.nodesOffset, h.nodeCount, sizeof(uint32_t), h.emissionOffset) &&
      sectionFits(h.emissionOffset, h.emissionCount, sizeof(gpu::AliasSlot), h.factsOffset) &&
      sectionFits(h.factsOffset, h.factsBytes, 1, size) && h.nodesOffset <= size && h.emissionOffset <= size;
  if (!consistent) {
    ::close(fd);
    whyNot = fmt::format("truncated or corrupt ({} bytes; its header says {})", size, h.fileBytes);
    return std::nullopt;
  }
  void* base = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);  // the mapping keeps the file
  if (base == MAP_FAILED) {
    whyNot = fmt::format("cannot be mapped ({})", std::strerror(errno));
    return std::nullopt;
  }
  const int slot = guardMapping(base, size, path);
  std::shared_ptr<const void> mapping(base, [size, slot, lock](const void* p) {
    unguardMapping(slot);
    ::munmap(const_cast<void*>(p), size);
    (void)lock;  // released with the mapping's last user
  });
  const char* bytes = static_cast<const char*>(base);
  const std::string facts(bytes + h.factsOffset, h.factsBytes);
  if (headerChecksum(h, facts) != h.checksum) {
    whyNot = "corrupt (header checksum differs)";
    return std::nullopt;
  }
  CachedBricks c;
  try {
    readFacts(nlohmann::json::parse(facts), c.facts, c.warnings);
  } catch (const std::exception& e) {
    whyNot = fmt::format("corrupt (facts: {})", e.what());
    return std::nullopt;
  }
  BrickGrid& g = c.grid;
  g.info = h.info;
  g.storage = h.storage;
  g.originVoxel = h.originVoxel;
  g.brickWorldVolume = h.brickWorldVolume;
  g.stats = h.stats;
  g.table.dims = h.info.brick_dims;
  g.table.headers.resize(h.headerCount);
  std::memcpy(g.table.headers.data(), bytes + h.headersOffset, h.headerCount * sizeof(gpu::BrickHeader));
  g.table.nodes.resize(h.nodeCount);
  std::memcpy(g.table.nodes.data(), bytes + h.nodesOffset, h.nodeCount * sizeof(uint32_t));
  // A node past the headers would read outside them: checked before anything trusts the hash.
  for (uint32_t first : g.table.nodes)
    if (first % EMBER_BRICK_NODE_BRICKS != 0 || uint64_t(first) + EMBER_BRICK_NODE_BRICKS > h.headerCount) {
      whyNot = "corrupt (a brick node points past the headers)";
      return std::nullopt;
    }
  // Every index the device follows, checked against what it indexes before anything trusts the hash
  // (the hashes are unkeyed: a crafted file can carry matching ones).
  for (const gpu::BrickHeader& bh : g.table.headers)
    if (bh.voxel_block != EMBER_BRICK_NO_VOXELS && uint64_t(bh.voxel_block) >= h.poolBlocks) {
      whyNot = fmt::format("corrupt (a brick header points at block {} of a {}-block pool)", bh.voxel_block, h.poolBlocks);
      return std::nullopt;
    }
  g.emission.resize(h.emissionCount);
  std::memcpy(g.emission.data(), bytes + h.emissionOffset, h.emissionCount * sizeof(gpu::AliasSlot));
  const uint64_t denseBricks = uint64_t(h.info.brick_dims.x) * h.info.brick_dims.y * h.info.brick_dims.z;
  for (const gpu::AliasSlot& a : g.emission)
    if (a.own >= denseBricks || a.alias >= denseBricks) {
      whyNot = fmt::format("corrupt (an emission alias slot names brick {} of {})", std::max(a.own, a.alias), denseBricks);
      return std::nullopt;
    }
  g.voxels = BlockPool::view(uint32_t(h.wordsPerBlock), h.poolBlocks, reinterpret_cast<const uint32_t*>(bytes + kHeaderBlock),
                             mapping);
  // Every byte the device reads, checked: the pool is read once here (from the
  // page cache when the file was just used; out of core, from disk).
  uint64_t content = h.contentHash;
  const std::string hashText = fmt::format("{:016x}", h.contentHash);
  const bool recordedOk = check == ContentCheck::Recorded && recorded(verifiedRecordPath(path), sb) == hashText;
  c.verifiedFromRecord = recordedOk;
  if (check == ContentCheck::Full || (check == ContentCheck::Recorded && !recordedOk)) {
    ::madvise(base, size, MADV_SEQUENTIAL);
    content = g.contentHashWithPool(poolHash(g.voxels));
    ::madvise(base, size, MADV_NORMAL);
  }
  if (content != h.contentHash) {
    whyNot = "corrupt (content hash differs)";
    std::error_code ec;
    std::filesystem::remove(verifiedRecordPath(path), ec);
    return std::nullopt;
  }
  if (check != ContentCheck::Skip && !recordedOk) record(verifiedRecordPath(path), sb, hashText);
  g.knownContentHash = content;
  return c;
}

namespace {
// The caches in `dir`, least recently used (access time, which a use renews) first.
std::vector<std::pair<int64_t, std::filesystem::path>> cachesIn(const std::filesystem::path& dir, uint64_t& total) {
  std::vector<std::pair<int64_t, std::filesystem::path>> out;
  total = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    const auto& p = it->path();
    if (p.extension() != ".bricks" || p.filename().string().front() == '.') continue;  // not temporaries being written
    struct stat sb {};
    if (::stat(p.c_str(), &sb) != 0) continue;
    total += uint64_t(sb.st_size);
    out.emplace_back(int64_t(sb.st_atim.tv_sec) * 1000000000 + int64_t(sb.st_atim.tv_nsec), p);
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

uint64_t parseCacheMaxGib(const char* text) {
  // Strict: atof read "inf" as a huge cap and "1e20" or a typo as 0, which evicted every other cache.
  const std::string s = text;
  char* end = nullptr;
  errno = 0;
  const double gib = std::strtod(s.c_str(), &end);
  while (end && *end != '\0' && std::isspace(static_cast<unsigned char>(*end))) ++end;
  // 2^33 GiB (8 EiB) still fits 64 bits of bytes.
  if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(gib) || gib < 0.0 ||
      gib > double(1ull << 33))
    throw std::invalid_argument(fmt::format("EMBER_CACHE_MAX_GIB = \"{}\": must be a finite number of GiB in [0, 2^33]", s));
  return uint64_t(gib * double(1ull << 30));
}

uint64_t brickCacheCapBytes(const std::filesystem::path& dir) {
  if (const char* g = std::getenv("EMBER_CACHE_MAX_GIB"); g && *g) return parseCacheMaxGib(g);
  uint64_t total = 0;
  cachesIn(dir, total);
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) return UINT64_MAX;
  return (uint64_t(s.f_bavail) * uint64_t(s.f_frsize) + total) / 2;
}

std::pair<uint64_t, uint64_t> evictBrickCaches(const std::filesystem::path& dir, const std::filesystem::path& keep,
                                               uint64_t capBytes) {
  uint64_t total = 0, count = 0, freed = 0;
  for (auto& [time, p] : cachesIn(dir, total)) {
    if (total <= capBytes) break;
    std::error_code ec;
    if (std::filesystem::equivalent(p, keep, ec)) continue;
    // Another process maps it (or builds it): not this one to delete. Held
    // while deleting, so no process maps it in between.
    BrickCacheLock lock(p);
    if (!lock.tryEvict()) continue;
    const uint64_t size = std::filesystem::file_size(p, ec);
    if (!ec && std::filesystem::remove(p, ec)) {
      total -= size, freed += size, ++count;
      std::filesystem::remove(verifiedRecordPath(p), ec);
    }
  }
  return {count, freed};
}

void touchBrickCache(const std::filesystem::path& path) {
  // The access time only: the modification time is part of the record of its check (verifiedRecordPath).
  const struct timespec times[2] = {{0, UTIME_NOW}, {0, UTIME_OMIT}};
  ::utimensat(AT_FDCWD, path.c_str(), times, 0);
}

BrickCacheWriter::BrickCacheWriter(const std::filesystem::path& path, std::string key) : path_(path), key_(std::move(key)) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  tmp_ = temporaryPathFor(path);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);  // never another writer's file
  if (fd_ < 0) throw OutputError(fmt::format("{}: cannot be written ({})", tmp_.string(), std::strerror(errno)));
  const std::vector<char> zero(kHeaderBlock, 0);
  write(zero.data(), zero.size());  // the header block, written last
}

BrickCacheWriter::~BrickCacheWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void BrickCacheWriter::write(const void* data, uint64_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, std::min<uint64_t>(bytes, uint64_t(1) << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw OutputError(fmt::format("{}: cannot be written ({})", tmp_.string(), n < 0 ? std::strerror(errno) : "no space"));
    p += n;
    bytes -= uint64_t(n);
    written_ += uint64_t(n);
  }
}

BlockPool::SegmentSink BrickCacheWriter::sink() {
  return [this](const uint32_t* words, uint64_t used, uint64_t bytes) {
    poolHash_.addBytes(words, used);
    write(words, bytes);
    // Written pages need not stay in memory: out of core, the build's own
    // writes would otherwise fill the page cache (and a memory cgroup) with dirty data.
    const off_t end = off_t(written_);
    ::sync_file_range(fd_, end - off_t(bytes), off_t(bytes), SYNC_FILE_RANGE_WAIT_BEFORE | SYNC_FILE_RANGE_WRITE |
                                                                SYNC_FILE_RANGE_WAIT_AFTER);
    ::posix_fadvise(fd_, end - off_t(bytes), off_t(bytes), POSIX_FADV_DONTNEED);
  };
}

void BrickCacheWriter::commit(const BrickGrid& g, const VolumeField& facts, const std::vector<std::string>& warnings) {
  FileHeader h;
  std::memset(static_cast<void*>(&h), 0, sizeof(h));  // padding too: the checksum covers the header's bytes
  std::memcpy(h.magic, kMagic, 8);
  h.format = kBrickCacheFormat;
  h.storage = g.storage;
  std::snprintf(h.key, sizeof(h.key), "%s", key_.c_str());
  h.poolBlocks = g.voxels.blocks();
  h.wordsPerBlock = g.voxels.wordsPerBlock();
  h.poolBytes = written_ - kHeaderBlock;
  const std::vector<char> zero(kHeaderBlock, 0);
  auto pad = [&] { write(zero.data(), alignUp(written_) - written_); };
  pad();
  h.headersOffset = written_;
  h.headerCount = g.table.headers.size();
  write(g.table.headers.data(), g.table.headers.size() * sizeof(gpu::BrickHeader));
  h.nodesOffset = written_;
  h.nodeCount = g.table.nodes.size();
  write(g.table.nodes.data(), g.table.nodes.size() * sizeof(uint32_t));
  h.emissionOffset = written_;
  h.emissionCount = g.emission.size();
  write(g.emission.data(), g.emission.size() * sizeof(gpu::AliasSlot));
  const std::string factsText = factsJson(facts, warnings).dump();
  h.factsOffset = written_;
  h.factsBytes = factsText.size();
  write(factsText.data(), factsText.size());
  h.fileBytes = written_;
  h.info = g.info;
  h.originVoxel = g.originVoxel;
  h.brickWorldVolume = g.brickWorldVolume;
  h.stats = g.stats;
  h.contentHash = g.contentHashWithPool(poolHash_.digest());
  h.checksum = headerChecksum(h, factsText);
  // Its own check recorded: the content hash is of the very bytes written, so
  // the first reuse need not read the pool again (a 48.6 GB pool took 28 s). The
  // mtime is set back by more than kSettledSeconds first, so any later change in
  // place moves it off the record, however fine the file system's timestamps.
  struct timespec times[2] {};
  ::clock_gettime(CLOCK_REALTIME, &times[1]);
  times[0].tv_nsec = UTIME_OMIT;
  times[1].tv_sec -= time_t(kSettledSeconds) + 1;
  struct stat sb {};
  if (::pwrite(fd_, &h, sizeof(h), 0) != ssize_t(sizeof(h)) || ::fsync(fd_) != 0 || ::futimens(fd_, times) != 0 ||
      ::fstat(fd_, &sb) != 0)
    throw OutputError(fmt::format("{}: cannot be written ({})", tmp_.string(), std::strerror(errno)));
  device_ = uint64_t(sb.st_dev);
  inode_ = uint64_t(sb.st_ino);
  ::close(fd_);
  fd_ = -1;
  replaceWith(tmp_, path_);
  tmp_.clear();
  record(verifiedRecordPath(path_), sb, fmt::format("{:016x}", h.contentHash));
}

}  // namespace ember
