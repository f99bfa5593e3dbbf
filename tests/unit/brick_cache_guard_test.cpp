// A mapped brick cache whose file shrinks under the render (truncated, or on NFS
// evicted by another node) must not kill the process with a bare SIGBUS: the
// guard names the cache and exits with EX_TEMPFAIL (75) so a farm requeues the
// task (issue 31, item 7). Negative control: the same read of an intact cache works.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "volume/brick_cache.h"
#include "volume/brick_grid.h"
#include "volume/procedural.h"

using namespace ember;
namespace fs = std::filesystem;

namespace {

// A 64^3 varying field through a cache file; returns the file.
fs::path writeCache(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "guard.bricks";
  VolumeField field = makeVolumeField(glm::ivec3(64), [](glm::ivec3 v) {
    return glm::vec4(1.0f + float((v.x * 7 + v.y * 3 + v.z) % 11), 0.0f, 0.0f, 0.0f);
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

// A crafted header whose facts offset lies near 2^64 (offset + length wraps to a
// small number) is refused by the bounds check, before any section is read; it
// used to pass and crash reading the facts (issue 31, item 2).
TEST(BrickCacheGuard, AWrappingSectionOffsetIsRefused) {
  const fs::path path = writeCache(fs::temp_directory_path() / "ember_cache_wrap");
  std::string whyNot;
  ASSERT_TRUE(readBrickCache(path, "guard-key", whyNot)) << whyNot;  // the control
  // FileHeader (brick_cache.cpp): magic 8, format 4, storage 4, key 24, then 11 uint64 up to
  // factsOffset (byte 120) and factsBytes (byte 128).
  constexpr long kFactsOffsetAt = 120, kFactsBytesAt = 128;
  FILE* f = std::fopen(path.c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  uint64_t factsOffset = 0, factsBytes = 0;
  std::fseek(f, kFactsOffsetAt, SEEK_SET);
  ASSERT_EQ(std::fread(&factsOffset, 8, 1, f), 1u);
  std::fseek(f, kFactsBytesAt, SEEK_SET);
  ASSERT_EQ(std::fread(&factsBytes, 8, 1, f), 1u);
  ASSERT_EQ(factsOffset + factsBytes, fs::file_size(path)) << "the facts end the file: the layout above still holds";
  const uint64_t wrapped = ~uint64_t(0) - 15;  // wrapped + factsBytes = factsBytes - 16 <= the file's size
  std::fseek(f, kFactsOffsetAt, SEEK_SET);
  ASSERT_EQ(std::fwrite(&wrapped, 8, 1, f), 1u);
  std::fclose(f);
  EXPECT_FALSE(readBrickCache(path, "guard-key", whyNot));
  EXPECT_NE(whyNot.find("truncated or corrupt"), std::string::npos) << whyNot;
}

// A brick header pointing past the pool is refused before the content hash is
// trusted: the hashes are unkeyed, so a crafted file can carry matching ones
// (issue 31, item 3).
TEST(BrickCacheGuard, AHeaderPointingPastThePoolIsRefused) {
  const fs::path path = writeCache(fs::temp_directory_path() / "ember_cache_header");
  std::string whyNot;
  ASSERT_TRUE(readBrickCache(path, "guard-key", whyNot)) << whyNot;  // the control
  // FileHeader (brick_cache.cpp): poolBlocks at byte 48, headersOffset at 72, headerCount at 80;
  // a BrickHeader starts with voxel_block.
  FILE* f = std::fopen(path.c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  uint64_t poolBlocks = 0, headersOffset = 0, headerCount = 0;
  std::fseek(f, 48, SEEK_SET);
  ASSERT_EQ(std::fread(&poolBlocks, 8, 1, f), 1u);
  std::fseek(f, 72, SEEK_SET);
  ASSERT_EQ(std::fread(&headersOffset, 8, 1, f), 1u);
  ASSERT_EQ(std::fread(&headerCount, 8, 1, f), 1u);
  ASSERT_GT(headerCount, 0u);
  long at = -1;  // the first header that stores a block (the table's first slots may be empty ones)
  for (uint64_t i = 0; i < headerCount && at < 0; ++i) {
    uint32_t block = 0;
    std::fseek(f, long(headersOffset + i * sizeof(gpu::BrickHeader)), SEEK_SET);
    ASSERT_EQ(std::fread(&block, 4, 1, f), 1u);
    if (block < poolBlocks) at = long(headersOffset + i * sizeof(gpu::BrickHeader));
  }
  ASSERT_GE(at, 0) << "the layout above still holds: some brick stores a block";
  const uint32_t past = uint32_t(poolBlocks) + 1000000u;
  std::fseek(f, at, SEEK_SET);
  ASSERT_EQ(std::fwrite(&past, 4, 1, f), 1u);
  std::fclose(f);
  EXPECT_FALSE(readBrickCache(path, "guard-key", whyNot));
  EXPECT_NE(whyNot.find("a brick header points at block"), std::string::npos) << whyNot;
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
