// The brick cache (volume/cache/brick_cache.h): a second render maps the bricks the
// first one wrote and makes the same image; a truncated, corrupt or stale cache
// is said to be so and rebuilt; a full disk leaves no partial cache and the
// render goes on; and a volume whose bricks are twice the memory a render may
// use renders out of core from its cache (a cgroup v1 memory limit; skipped
// where /sys/fs/cgroup/memory is not writable).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include "io/exr.h"
#include "support/cli_runner.h"
#include "volume/cache/brick_cache.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

std::string scene() { return fmt::format("'{}'", (kScenes / "explosion.json").string()); }

// The one cache file in `dir` ("" if none or several), and how many files are there at all.
fs::path onlyCache(const fs::path& dir, size_t* files = nullptr) {
  fs::path found;
  size_t n = 0, caches = 0;
  if (fs::exists(dir))
    for (auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".lock" || e.path().extension() == ".verified") continue;  // a cache's lock and check record
      if (e.path().filename() == "vdb-keys") continue;                                        // the VDBs' hash records
      ++n;
      if (e.path().extension() == ".bricks") found = e.path(), ++caches;
    }
  if (files) *files = n;
  return caches == 1 ? found : fs::path();
}

struct Rendered {
  CliResult r;
  std::string cache;  // stats-json brick_cache
  double loadSeconds = 0;
};

Rendered render(const fs::path& dir, const std::string& out, const std::string& extra = "", const std::string& env = "") {
  Rendered x;
  x.r = runEmber(fmt::format("render {} -o {} --width 24 --height 24 --spp 2 --no-preview --stats-json {}.json --cache-dir cache {}",
                             scene(), out, out, extra),
                 dir, env);
  if (x.r.exitCode == 0) {
    auto j = nlohmann::json::parse(slurp(dir / (out + ".json")));
    x.cache = j.at("brick_cache").get<std::string>();
    x.loadSeconds = j.at("load_seconds").get<double>();
  }
  return x;
}

void expectSameImage(const fs::path& a, const fs::path& b) {
  Image x = readExr(a), y = readExr(b);
  ASSERT_EQ(x.rgb.size(), y.rgb.size());
  size_t differ = 0;
  for (size_t i = 0; i < x.rgb.size(); ++i) differ += x.rgb[i] != y.rgb[i];
  EXPECT_EQ(differ, 0u) << a << " and " << b;
}

void overwrite(const fs::path& file, uint64_t offset, char byte) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(std::streamoff(offset));
  char c = 0;
  f.read(&c, 1);
  f.seekp(std::streamoff(offset));
  c = char(c ^ byte);
  f.write(&c, 1);
}

}  // namespace

TEST(BrickCache, SecondRenderUsesItAndMatches) {
  fs::path dir = freshWorkDir("ember_brick_cache", "reuse");
  Rendered off = render(dir, "off.exr", "--cache off");
  ASSERT_EQ(off.r.exitCode, 0) << off.r.err;
  EXPECT_EQ(off.cache, "off");
  EXPECT_FALSE(fs::exists(dir / "cache"));
  Rendered first = render(dir, "first.exr", "--cache on");
  ASSERT_EQ(first.r.exitCode, 0) << first.r.err;
  EXPECT_EQ(first.cache, "written");
  size_t files = 0;
  const fs::path cache = onlyCache(dir / "cache", &files);
  ASSERT_FALSE(cache.empty()) << "one cache file";
  EXPECT_EQ(files, 1u) << "no temporary left";
  Rendered second = render(dir, "second.exr", "--cache on");
  ASSERT_EQ(second.r.exitCode, 0) << second.r.err;
  EXPECT_EQ(second.cache, "used");
  EXPECT_NE(second.r.err.find("mapped from the brick cache"), std::string::npos) << second.r.err;
  expectSameImage(dir / "off.exr", dir / "first.exr");
  expectSameImage(dir / "off.exr", dir / "second.exr");
  // The cache keys the settings that shape bricks: another sigma_t_scale is another cache.
  std::string text = slurp(kScenes / "explosion.json");
  text = std::regex_replace(text, std::regex("\"sigma_t_scale\": *[0-9.]+"), "\"sigma_t_scale\": 0.5");
  text = std::regex_replace(text, std::regex("\"file\": *\"([^\"]*)\""), "\"file\": \"" + (kScenes / "$1").string() + "\"");
  writeText(dir / "other.json", text);
  CliResult other = runEmber("render other.json -o other.exr --width 24 --height 24 --spp 2 --quiet --no-preview --cache on "
                             "--cache-dir cache",
                             dir);
  ASSERT_EQ(other.exitCode, 0) << other.err;
  size_t caches = 0;
  for (auto& e : fs::directory_iterator(dir / "cache")) caches += e.path().extension() == ".bricks";
  EXPECT_EQ(caches, 2u);
  // Past the folder's cap (EMBER_CACHE_MAX_GIB), the least recently used caches go.
  writeText(dir / "third.json", std::regex_replace(text, std::regex("\"sigma_t_scale\": *[0-9.]+"), "\"sigma_t_scale\": 0.25"));
  CliResult third = runEmber("render third.json -o third.exr --width 24 --height 24 --spp 2 --no-preview --cache on --cache-dir cache",
                             dir, "EMBER_CACHE_MAX_GIB=0.000001");
  ASSERT_EQ(third.exitCode, 0) << third.err;
  EXPECT_NE(third.err.find("evicted 2 least recently used caches"), std::string::npos) << third.err;
  caches = 0;
  for (auto& e : fs::directory_iterator(dir / "cache")) caches += e.path().extension() == ".bricks";
  EXPECT_EQ(caches, 1u) << "the one just written stays";
  // A cap that is not a finite number of GiB is a one-line error before any work, and evicts
  // nothing (atof read "inf", "1e20" and typos as a cap of 0 and emptied the folder).
  writeText(dir / "fourth.json", std::regex_replace(text, std::regex("\"sigma_t_scale\": *[0-9.]+"), "\"sigma_t_scale\": 0.5"));
  for (const char* cap : {"inf", "nan", "1e20", "-1", "12x", "lots"}) {
    CliResult bad = runEmber("render fourth.json -o fourth.exr --width 24 --height 24 --spp 2 --no-preview --quiet --cache on "
                             "--cache-dir cache",
                             dir, std::string("EMBER_CACHE_MAX_GIB=") + cap);
    EXPECT_EQ(bad.exitCode, 1) << cap;
    EXPECT_EQ(bad.errLines().size(), 1u) << cap << ": " << bad.err;
    EXPECT_NE(bad.err.find("EMBER_CACHE_MAX_GIB"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "fourth.exr")) << cap;
  }
  caches = 0;
  for (auto& e : fs::directory_iterator(dir / "cache")) caches += e.path().extension() == ".bricks";
  EXPECT_EQ(caches, 1u) << "bad caps evict nothing and write nothing";
  EXPECT_EQ(parseCacheMaxGib("1.5"), uint64_t(1.5 * double(1ull << 30)));
  EXPECT_EQ(parseCacheMaxGib("0 "), 0u);
}

// Each damage is named, the cache rebuilt, and the image is the same.
TEST(BrickCache, TruncatedCorruptOrStaleIsRebuilt) {
  fs::path dir = freshWorkDir("ember_brick_cache", "damaged");
  ASSERT_EQ(render(dir, "ref.exr", "--cache on").cache, "written");
  const fs::path cache = onlyCache(dir / "cache");
  ASSERT_FALSE(cache.empty());
  const uint64_t size = fs::file_size(cache);
  struct Damage {
    std::string name, said;
    std::function<void()> apply;
  };
  const std::vector<Damage> damages = {
      {"truncated", "truncated or corrupt", [&] { fs::resize_file(cache, size / 2); }},
      {"empty", "not a brick cache", [&] { fs::resize_file(cache, 0); }},
      {"a voxel flipped", "content hash differs", [&] { overwrite(cache, 4096 + 12345, 0x10); }},
      {"a byte of the facts flipped", "header checksum differs", [&] { overwrite(cache, size - 10, 0x01); }},
      {"another key", "stale (another key)", [&] { overwrite(cache, 20, 0x01); }},
      {"another format", "stale (format", [&] { overwrite(cache, 8, 0x02); }},
  };
  for (const Damage& d : damages) {
    d.apply();
    Rendered r = render(dir, "again.exr", "--cache on");
    ASSERT_EQ(r.r.exitCode, 0) << d.name << ": " << r.r.err;
    EXPECT_EQ(r.cache, "rebuilt") << d.name;
    EXPECT_NE(r.r.err.find(d.said), std::string::npos) << d.name << ": " << r.r.err;
    expectSameImage(dir / "ref.exr", dir / "again.exr");
    EXPECT_EQ(fs::file_size(cache), size) << d.name << ": rebuilt whole";
    EXPECT_EQ(render(dir, "used.exr", "--cache on").cache, "used") << d.name;
  }
}

// Renders of one frame started at once on an empty cache folder: one builds
// the cache, the others wait on its lock and map it, and every image is the
// `--cache off` one bit for bit. Again with every process's pid 1 (each in its
// own pid namespace, as containers are): temporaries and locks must not
// depend on the pid being unique.
TEST(BrickCache, ConcurrentRendersBuildOnceEvenWithEqualPids) {
  const fs::path dir = freshWorkDir("ember_brick_cache", "concurrent");
  Rendered ref = render(dir, "ref.exr", "--cache off");
  ASSERT_EQ(ref.r.exitCode, 0) << ref.r.err;
  const bool pidNamespaces = std::system("unshare --pid --fork true 2>/dev/null") == 0;
  for (const bool equalPids : {false, true}) {
    if (equalPids && !pidNamespaces) {
      std::cerr << "no rights to make pid namespaces (needs root): the equal-pid half is skipped\n";
      continue;
    }
    const std::string folder = equalPids ? "cache-pid1" : "cache";
    constexpr int kRenders = 4;
    std::string cmd = fmt::format("cd '{}' && for i in $(seq {}); do {} '{}' render {} -o c{}$i.exr --width 24 --height 24 --spp 2 "
                                  "--no-preview --quiet --stats-json c{}$i.json --cache on --cache-dir {} 2>c{}$i.err & done; wait",
                                  dir.string(), kRenders, equalPids ? "unshare --pid --fork" : "", EMBER_BINARY, scene(), folder,
                                  folder, folder, folder);
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    int written = 0, used = 0;
    for (int i = 1; i <= kRenders; ++i) {
      const std::string name = fmt::format("c{}{}", folder, i);
      const auto j = nlohmann::json::parse(slurp(dir / (name + ".json")));
      const std::string cache = j.at("brick_cache").get<std::string>();
      written += cache.rfind("written", 0) == 0;
      used += cache.rfind("used", 0) == 0;
      expectSameImage(dir / "ref.exr", dir / (name + ".exr"));
    }
    EXPECT_EQ(written, 1) << folder << ": one build";
    EXPECT_EQ(used, kRenders - 1) << folder << ": the others map it";
    size_t files = 0;
    EXPECT_FALSE(onlyCache(dir / folder, &files).empty()) << folder;
    EXPECT_EQ(files, 1u) << folder << ": one cache, no temporaries left";
  }
}

// Sets a file's modification time `seconds` into the past (what a cache or VDB
// written earlier looks like: only settled files get check records).
void ageFile(const fs::path& file, int seconds) {
  struct stat sb {};
  ASSERT_EQ(::stat(file.c_str(), &sb), 0) << file;
  const struct timespec times[2] = {sb.st_atim, {sb.st_mtim.tv_sec - seconds, sb.st_mtim.tv_nsec}};
  ASSERT_EQ(::utimensat(AT_FDCWD, file.c_str(), times, 0), 0) << file;
}

// Reuse is cheap: from its build (the hash of the bytes written) or after one
// full check a cache (and the VDB's hash) is recorded against its device,
// inode, size and modification time, and a
// reuse checks its header and indices but not the pool's bytes. A change in
// place moves the mtime and is caught (rebuilt); damage that keeps the mtime
// is what `--cache verify` is for (every check in full).
TEST(BrickCache, ReuseChecksByRecordAndVerifyChecksInFull) {
  const fs::path dir = freshWorkDir("ember_brick_cache", "records");
  fs::copy_file(kScenes / "explosion.vdb", dir / "explosion.vdb");
  fs::copy_file(kScenes / "explosion.json", dir / "explosion.json");
  ageFile(dir / "explosion.vdb", 10);
  auto run = [&](const std::string& out, const std::string& extra) {
    return runEmber(fmt::format("render explosion.json -o {} --width 24 --height 24 --spp 2 --no-preview --cache-dir cache {}", out,
                                extra),
                    dir);
  };
  CliResult off = run("off.exr", "--cache off");
  ASSERT_EQ(off.exitCode, 0) << off.err;
  CliResult first = run("first.exr", "--cache on");
  ASSERT_EQ(first.exitCode, 0) << first.err;
  EXPECT_NE(first.err.find("brick cache: written"), std::string::npos) << first.err;
  const fs::path cache = onlyCache(dir / "cache");
  ASSERT_FALSE(cache.empty());
  // Its builder recorded the hash of the bytes it wrote: the first reuse reads no pool.
  EXPECT_TRUE(fs::exists(verifiedRecordPath(cache)));
  CliResult reuse = run("reuse.exr", "--cache on");
  EXPECT_NE(reuse.err.find("(its pool's check from the record of its build"), std::string::npos) << reuse.err;
  // A moved mtime is off the record: checked in full, and recorded again.
  ageFile(cache, 10);
  CliResult second = run("second.exr", "--cache on");
  EXPECT_NE(second.err.find("(verified in full, recorded)"), std::string::npos) << second.err;
  EXPECT_TRUE(fs::exists(verifiedRecordPath(cache)));
  CliResult third = run("third.exr", "--cache on");
  EXPECT_NE(third.err.find("from the record of its build or last full check"), std::string::npos) << third.err;
  for (const char* img : {"first.exr", "reuse.exr", "second.exr", "third.exr"}) expectSameImage(dir / "off.exr", dir / img);

  // Damage in place: its mtime moves off the record, so the full check runs and rebuilds.
  const uint64_t poolByte = 4096 + 100;  // inside the pool, past the header block
  overwrite(cache, poolByte, 0x5a);
  CliResult damaged = run("damaged.exr", "--cache on");
  EXPECT_NE(damaged.err.find("brick cache: rebuilt"), std::string::npos) << damaged.err;
  EXPECT_NE(damaged.err.find("content hash differs"), std::string::npos) << damaged.err;
  expectSameImage(dir / "off.exr", dir / "damaged.exr");

  // Damage that keeps the mtime (bit rot) passes a recorded reuse; --cache verify catches it.
  ageFile(cache, 10);
  ASSERT_EQ(run("fourth.exr", "--cache on").exitCode, 0);  // records the rebuilt cache
  struct stat before {};
  ASSERT_EQ(::stat(cache.c_str(), &before), 0);
  overwrite(cache, poolByte, 0x5a);
  const struct timespec keep[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, cache.c_str(), keep, 0), 0);
  CliResult trusted = run("trusted.exr", "--cache on");
  EXPECT_NE(trusted.err.find("from the record"), std::string::npos) << trusted.err;
  CliResult verified = run("verified.exr", "--cache verify");
  EXPECT_NE(verified.err.find("brick cache: rebuilt"), std::string::npos) << verified.err;
  expectSameImage(dir / "off.exr", dir / "verified.exr");
}

// No space for the cache: the render says so on one warning line, renders from
// memory, and leaves neither a cache nor a temporary file. A real full disk: a
// 1 MiB tmpfs (root with mount rights; skipped otherwise). A file-size limit
// (ulimit -f) is no stand-in: lavapipe's memfd-backed allocations obey it too.
TEST(BrickCache, FullDiskLeavesNoPartialCache) {
  fs::path dir = freshWorkDir("ember_brick_cache", "full");
  Rendered ref = render(dir, "ref.exr", "--cache off");
  ASSERT_EQ(ref.r.exitCode, 0) << ref.r.err;
  fs::create_directories(dir / "cache");
  if (std::system(fmt::format("mount -t tmpfs -o size=1m tmpfs '{}' 2>/dev/null", (dir / "cache").string()).c_str()) != 0)
    GTEST_SKIP() << "no rights to mount a tmpfs (needs root)";
  Rendered r = render(dir, "full.exr", "--cache on");
  size_t files = 0;
  onlyCache(dir / "cache", &files);
  (void)std::system(fmt::format("umount '{}'", (dir / "cache").string()).c_str());
  ASSERT_EQ(r.r.exitCode, 0) << r.r.err;
  EXPECT_EQ(r.cache, "not");
  EXPECT_NE(r.r.err.find("warning: brick cache not written"), std::string::npos) << r.r.err;
  EXPECT_NE(r.r.err.find("No space left on device"), std::string::npos) << r.r.err;
  expectSameImage(dir / "ref.exr", dir / "full.exr");
  EXPECT_EQ(files, 0u) << "no cache and no temporary";
}

// Out of core, from the first load: a volume whose bricks are three times the
// memory limit is built into the brick cache and rendered within that limit,
// the same image as without it. Building holds the grids' topology and about
// a layer of their voxels (delayed loading, each layer dropped once its slab is
// made): the control, the same build reading whole grids
// (OPENVDB_DISABLE_DELAYED_LOAD), is killed for memory under the same limit.
TEST(OutOfCore, BricksThreeTimesTheMemoryLimitAreBuiltAndRenderedWithinIt) {
  const fs::path cgroups = "/sys/fs/cgroup/memory";
  const uint64_t limit = uint64_t(320) << 20;
  // A fresh memory group with `limit`; its path, or empty when cgroups v1 cannot be used.
  auto makeGroup = [&](const char* name) {
    const fs::path group = cgroups / fmt::format("ember-{}-{}", name, ::getpid());
    std::error_code ec;
    if (!fs::create_directory(group, ec) || !fs::exists(group / "memory.limit_in_bytes")) return fs::path();
    writeText(group / "memory.limit_in_bytes", std::to_string(limit));
    writeText(group / "memory.memsw.limit_in_bytes", std::to_string(limit));  // no swapping around it, where swap accounting is on
    return group;
  };
  const fs::path group = makeGroup("out-of-core");
  if (group.empty()) GTEST_SKIP() << "cannot create a cgroup v1 memory group under " << cgroups << " (needs root and the memory controller)";
  fs::path dir = freshWorkDir("ember_brick_cache", "out_of_core");
  ASSERT_EQ(runEmber("mkvol explosion big.vdb --res 560", dir).exitCode, 0);
  std::string text = slurp(kScenes / "explosion.json");
  writeText(dir / "big.json", std::regex_replace(text, std::regex("\"file\": *\"[^\"]*\""), "\"file\": \"big.vdb\""));
  const std::string args = "render big.json --width 16 --height 16 --spp 1 --no-preview";
  CliResult free = runEmber(args + " --cache off -o free.exr", dir);  // the bricks in memory, no limit
  ASSERT_EQ(free.exitCode, 0) << free.err;
  auto inGroup = [](const fs::path& g) { return fmt::format("echo $$ > '{}/cgroup.procs' &&", g.string()); };
  CliResult limited = runEmber(args + " --cache on --cache-dir cache -o limited.exr", dir, inGroup(group));
  const std::string failcnt = slurp(group / "memory.failcnt");
  const std::string maxUsage = slurp(group / "memory.max_usage_in_bytes");
  std::error_code ec;
  fs::remove(group, ec);
  ASSERT_EQ(limited.exitCode, 0) << limited.err;
  EXPECT_NE(limited.err.find("brick cache: written"), std::string::npos) << limited.err;
  const fs::path cache = onlyCache(dir / "cache");
  ASSERT_FALSE(cache.empty());
  ASSERT_GE(fs::file_size(cache), 3 * limit) << "the bricks must be at least three times the limit";
  // It reached the limit with bricks three times its size: pages were evicted and read again.
  EXPECT_GE(std::stoull(maxUsage), limit / 10 * 9) << "the render never came near the limit: it did not run out of core";
  std::cerr << "cgroup limit " << (limit >> 20) << " MiB, bricks " << (fs::file_size(cache) >> 20) << " MiB, limit hit "
            << failcnt.substr(0, failcnt.find('\n')) << " times (memory.failcnt), peak usage "
            << (std::stoull(maxUsage) >> 20) << " MiB\n";
  expectSameImage(dir / "free.exr", dir / "limited.exr");

  // The control: whole grids in memory do not fit the limit, so the test can fail.
  const fs::path control = makeGroup("whole-grids");
  ASSERT_FALSE(control.empty());
  CliResult whole = runEmber("info big.json --cache on --cache-dir cache-whole", dir,
                             "export OPENVDB_DISABLE_DELAYED_LOAD=1 && " + inGroup(control));
  fs::remove(control, ec);
  EXPECT_NE(whole.exitCode, 0) << "reading whole grids fit the limit too: it no longer tells streaming apart";
}

// A pool that fits neither the memory the process may use nor the cache's disk
// is refused on one line after the VDB is read and before any brick is built,
// never killed for memory; without the cache, the message offers it.
TEST(OutOfCore, TooLargeForMemoryAndDiskIsRefusedFirst) {
  const fs::path group = fs::path("/sys/fs/cgroup/memory") / fmt::format("ember-too-large-{}", ::getpid());
  std::error_code ec;
  if (!fs::create_directory(group, ec) || !fs::exists(group / "memory.limit_in_bytes"))
    GTEST_SKIP() << "cannot create a cgroup v1 memory group (needs root and the memory controller)";
  fs::path dir = freshWorkDir("ember_brick_cache", "too_large");
  ASSERT_EQ(runEmber("mkvol explosion big.vdb --res 360", dir).exitCode, 0);
  std::string text = slurp(kScenes / "explosion.json");
  writeText(dir / "big.json", std::regex_replace(text, std::regex("\"file\": *\"[^\"]*\""), "\"file\": \"big.vdb\""));
  writeText(group / "memory.limit_in_bytes", std::to_string(uint64_t(200) << 20));  // the bricks need about 290 MiB
  const std::string enter = fmt::format("echo $$ > '{}/cgroup.procs' &&", group.string());
  const std::string args = "render big.json --width 16 --height 16 --spp 1 --quiet --no-preview ";
  CliResult memory = runEmber(args + "--cache off -o a.exr", dir, enter);
  fs::create_directories(dir / "tiny");
  const bool tmpfs = std::system(fmt::format("mount -t tmpfs -o size=1m tmpfs '{}' 2>/dev/null", (dir / "tiny").string()).c_str()) == 0;
  CliResult disk = tmpfs ? runEmber(args + "--cache on --cache-dir tiny -o b.exr", dir, enter) : CliResult{};
  if (tmpfs) (void)std::system(fmt::format("umount '{}'", (dir / "tiny").string()).c_str());
  fs::remove(group, ec);
  EXPECT_EQ(memory.exitCode, 1) << memory.err;
  ASSERT_EQ(memory.errLines().size(), 1u) << memory.err;
  EXPECT_TRUE(std::regex_search(memory.errLines()[0], std::regex("big\\.json: volume\\.file .*big\\.vdb: its bricks need up to [0-9.]+ GiB "
                                                                 ".*more than the [0-9.]+ GiB of memory .*--cache on")))
      << memory.err;
  EXPECT_FALSE(fs::exists(dir / "a.exr"));
  if (!tmpfs) GTEST_SKIP() << "no rights to mount a tmpfs: the full-disk half is skipped";
  EXPECT_EQ(disk.exitCode, 1) << disk.err;
  ASSERT_EQ(disk.errLines().size(), 1u) << disk.err;
  EXPECT_NE(disk.errLines()[0].find("free in the brick cache folder"), std::string::npos) << disk.err;
  EXPECT_FALSE(fs::exists(dir / "b.exr"));
}
