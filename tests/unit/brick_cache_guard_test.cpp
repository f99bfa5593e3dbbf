// A mapped brick cache whose file shrinks under the render (truncated, or on NFS
// evicted by another node) must not kill the process with a bare SIGBUS: the
// guard names the cache and exits with EX_TEMPFAIL (75) so a farm requeues the
// task (issue 31, item 7). Negative control: the same read of an intact cache works.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "volume/cache/brick_cache.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/procedural.h"

using namespace ember;
namespace fs = std::filesystem;

namespace {

// A 64^3 varying field, emitting on one side, through a cache file; returns the file.
fs::path writeCache(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "guard.bricks";
  VolumeField field = makeVolumeField(glm::ivec3(64), [](glm::ivec3 v) {
    const float e = v.x > 40 ? 0.25f * float(v.y % 5) : 0.0f;  // emission on one side: an alias table to damage
    return glm::vec4(1.0f + float((v.x * 7 + v.y * 3 + v.z) % 11), e, 0.5f * e, 0.0f);
  });
  BrickCacheWriter writer(path, "guard-key");
  BrickGrid built = buildBrickGrid(field, EMBER_STORAGE_FLOAT, 1.0f, writer.sink());
  writer.commit(built, field, {});
  return path;
}

// Sums every word of the mapped pool (touches every page).
uint64_t touchPool(const CachedBricks& c) {
  uint64_t sum = 0;
  for (uint64_t b = 0; b < c.grid.voxels.blocks(); ++b)
    for (uint32_t w = 0; w < c.grid.voxels.wordsPerBlock(); ++w) sum += c.grid.voxels.word(b, w);
  return sum;
}

}  // namespace

TEST(BrickCacheGuard, ATruncatedMappedCacheIsNamedAndRequeued) {
  const fs::path path = writeCache(fs::temp_directory_path() / "ember_cache_guard");
  std::string whyNot;
  {
    auto intact = readBrickCache(path, "guard-key", whyNot);
    ASSERT_TRUE(intact) << whyNot;
    EXPECT_GT(touchPool(*intact), 0u);  // the control: an intact mapping reads
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        std::string why;
        auto mapped = readBrickCache(path, "guard-key", why);
        if (!mapped) ::_exit(3);
        if (::truncate(path.c_str(), 4096) != 0) ::_exit(4);
        volatile uint64_t sum = touchPool(*mapped);  // volatile: the reads must happen
        ::_exit(sum == 0 ? 5 : 0);  // not reached: the lost pages raise SIGBUS
      },
      ::testing::ExitedWithCode(75), "guard.bricks: the brick cache changed while mapped");
}

namespace {

// FileHeader (brick_cache.cpp) byte offsets the damages below write to.
constexpr long kFormatAt = 8, kStorageAt = 12, kKeyAt = 16, kFileBytesAt = 40, kPoolBlocksAt = 48, kWordsPerBlockAt = 56,
               kHeadersOffsetAt = 72, kHeaderCountAt = 80, kNodesOffsetAt = 88, kNodeCountAt = 96, kEmissionOffsetAt = 104,
               kEmissionCountAt = 112, kFactsOffsetAt = 120, kFactsBytesAt = 128;

uint64_t readU64(const fs::path& p, long at) {
  uint64_t v = 0;
  std::ifstream f(p, std::ios::binary);
  f.seekg(at);
  f.read(reinterpret_cast<char*>(&v), 8);
  return v;
}

template <class T>
void writeAt(const fs::path& p, long at, T v) {
  std::fstream f(p, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(at);
  f.write(reinterpret_cast<const char*>(&v), sizeof(v));
}

void flipByte(const fs::path& p, long at) {
  std::fstream f(p, std::ios::binary | std::ios::in | std::ios::out);
  f.seekg(at);
  char c = 0;
  f.get(c);
  f.seekp(at);
  f.put(char(c ^ 0x5a));
}

}  // namespace

// Crafted and damaged caches (issue 31, items 2 and 3): each is refused with a one-line reason
// (the caller then rebuilds), never read past a buffer or crashed on. The
// sanitized build of these tests (ember_cache_sanitized_tests) runs them under
// AddressSanitizer and UBSan, so a read out of bounds fails there even where
// it happens not to crash.
TEST(BrickCacheGuard, DamagedCachesAreRefusedOnOneLine) {
  const fs::path dir = fs::temp_directory_path() / "ember_cache_damage";
  const fs::path intact = writeCache(dir);
  const uint64_t size = fs::file_size(intact);
  const uint64_t headersOffset = readU64(intact, kHeadersOffsetAt), nodesOffset = readU64(intact, kNodesOffsetAt);
  const uint64_t emissionOffset = readU64(intact, kEmissionOffsetAt), emissionCount = readU64(intact, kEmissionCountAt);
  const uint64_t factsOffset = readU64(intact, kFactsOffsetAt);
  ASSERT_GT(emissionCount, 0u) << "the test field emits, so the alias table has slots to damage";
  ASSERT_EQ(factsOffset + readU64(intact, kFactsBytesAt), size) << "the facts end the file: the offsets above still hold";
  struct Damage {
    const char* name;
    std::function<void(const fs::path&)> apply;
    const char* reason;  // what the one-line refusal says
  };
  const std::vector<Damage> damages = {
      {"an empty file", [](const fs::path& p) { fs::resize_file(p, 0); }, "not a brick cache"},
      {"half a header", [](const fs::path& p) { fs::resize_file(p, 100); }, "not a brick cache"},
      {"another magic", [](const fs::path& p) { flipByte(p, 0); }, "not a brick cache"},
      {"another format", [](const fs::path& p) { writeAt<uint32_t>(p, kFormatAt, 999u); }, "stale (format 999"},
      {"another volume's key (or another builder's)", [](const fs::path& p) { flipByte(p, kKeyAt); }, "stale (another key)"},
      {"truncated in the pool", [&](const fs::path& p) { fs::resize_file(p, size / 2); }, "truncated or corrupt"},
      {"bytes appended", [&](const fs::path& p) { fs::resize_file(p, size + 4096); }, "truncated or corrupt"},
      {"a file size near 2^64", [](const fs::path& p) { writeAt<uint64_t>(p, kFileBytesAt, ~uint64_t(0)); }, "truncated or corrupt"},
      {"an unknown storage", [](const fs::path& p) { writeAt<uint32_t>(p, kStorageAt, 77u); }, "truncated or corrupt"},
      {"words per block that wrap", [](const fs::path& p) { writeAt<uint64_t>(p, kWordsPerBlockAt, uint64_t(1) << 62); },
       "truncated or corrupt"},
      {"no pool blocks", [](const fs::path& p) { writeAt<uint64_t>(p, kPoolBlocksAt, 0u); }, "truncated or corrupt"},
      {"a pool block count whose bytes wrap", [](const fs::path& p) { writeAt<uint64_t>(p, kPoolBlocksAt, uint64_t(1) << 61); },
       "truncated or corrupt"},
      {"a headers offset near 2^64", [](const fs::path& p) { writeAt<uint64_t>(p, kHeadersOffsetAt, ~uint64_t(0) - 7); },
       "truncated or corrupt"},
      {"a header count whose bytes wrap",
       [](const fs::path& p) { writeAt<uint64_t>(p, kHeaderCountAt, (~uint64_t(0) / sizeof(gpu::BrickHeader) + 1) & ~uint64_t(63)); },
       "truncated or corrupt"},
      {"a node count of another table", [](const fs::path& p) { writeAt<uint64_t>(p, kNodeCountAt, 1u << 30); }, "truncated or corrupt"},
      // Issue 31, item 2: offset + length wrapped to a small number, passed, and the facts read crashed.
      {"a facts offset near 2^64", [](const fs::path& p) { writeAt<uint64_t>(p, kFactsOffsetAt, ~uint64_t(0) - 15); },
       "truncated or corrupt"},
      {"an emission count past the facts", [&](const fs::path& p) { writeAt<uint64_t>(p, kEmissionCountAt, emissionCount + 1000000); },
       "truncated or corrupt"},
      {"a flipped header field the bounds allow", [](const fs::path& p) { flipByte(p, 180); }, "corrupt"},
      {"a flipped byte in the facts", [&](const fs::path& p) { flipByte(p, long(factsOffset) + 1); }, "corrupt (header checksum differs)"},
      {"a node pointing past the headers", [&](const fs::path& p) { writeAt<uint32_t>(p, long(nodesOffset), 1u << 30); },
       "corrupt (a brick node points past the headers)"},
      {"a brick header pointing past the pool",
       [&](const fs::path& p) {
         const uint64_t count = readU64(p, kHeaderCountAt), blocks = readU64(p, kPoolBlocksAt);
         for (uint64_t i = 0; i < count; ++i) {
           const long at = long(headersOffset + i * sizeof(gpu::BrickHeader));
           uint32_t block = 0;
           std::ifstream(p, std::ios::binary).seekg(at).read(reinterpret_cast<char*>(&block), 4);
           if (block < blocks) return writeAt<uint32_t>(p, at, uint32_t(blocks) + 1000000u);
         }
       },
       "corrupt (a brick header points at block"},
      {"an alias slot naming a brick outside the table", [&](const fs::path& p) { writeAt<uint32_t>(p, long(emissionOffset), 1u << 31); },
       "corrupt (an emission alias slot names brick"},
      {"a flipped byte in the pool", [](const fs::path& p) { flipByte(p, 4096 + 1000); }, "corrupt (content hash differs)"},
  };
  ASSERT_GE(damages.size(), 12u);
  for (const Damage& d : damages) {
    const fs::path p = dir / "damaged.bricks";
    fs::copy_file(intact, p, fs::copy_options::overwrite_existing);
    d.apply(p);
    std::string whyNot;
    EXPECT_FALSE(readBrickCache(p, "guard-key", whyNot, ContentCheck::Full)) << d.name;
    EXPECT_NE(whyNot.find(d.reason), std::string::npos) << d.name << ": " << whyNot;
    EXPECT_EQ(whyNot.find('\n'), std::string::npos) << d.name << ": " << whyNot;
  }
  // The control: the intact file, copied the same way, reads.
  const fs::path p = dir / "damaged.bricks";
  fs::copy_file(intact, p, fs::copy_options::overwrite_existing);
  std::string whyNot;
  EXPECT_TRUE(readBrickCache(p, "guard-key", whyNot, ContentCheck::Full)) << whyNot;
}

// The brick builder's hash (cmake/brick_builder_hash.cmake, in every cache key):
// it follows the builder's sources' content, so a changed builder is another
// key and never maps an older build's cache, and it does not follow their place.
TEST(BrickCacheKey, TheBuilderHashFollowsTheBuildersSources) {
  EXPECT_EQ(std::string(kBrickBuilderHash).size(), 16u);
  const fs::path dir = fs::temp_directory_path() / "ember_builder_hash";
  fs::remove_all(dir);
  fs::create_directories(dir / "a");
  auto write = [](const fs::path& p, const std::string& text) { std::ofstream(p) << text; };
  auto hashOf = [&](const fs::path& root) {
    const fs::path out = root / "hash.h";
    const std::string cmd = std::string("'") + EMBER_CMAKE_COMMAND + "' -DOUT='" + out.string() + "' -DROOT='" + root.string() +
                            "' -DFILES='" + (root / "grid.cpp").string() + "|" + (root / "pool.cpp").string() + "' -P '" +
                            EMBER_BUILDER_HASH_SCRIPT + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::stringstream s;
    s << std::ifstream(out).rdbuf();
    return s.str();
  };
  write(dir / "a" / "grid.cpp", "int brick() { return 1; }\n");
  write(dir / "a" / "pool.cpp", "int pool() { return 2; }\n");
  const std::string first = hashOf(dir / "a");
  EXPECT_NE(first.find("#define EMBER_BRICK_BUILDER_HASH \""), std::string::npos) << first;
  fs::copy(dir / "a", dir / "b");
  EXPECT_EQ(hashOf(dir / "b"), first) << "another checkout's place, the same sources";
  write(dir / "a" / "pool.cpp", "int pool() { return 3; }\n");
  EXPECT_NE(hashOf(dir / "a"), first) << "a changed source is another builder";
}
