// Faults (issue: renders survive faults): signals, a volume too large for the
// device, out of device memory, a lost device, and a full or read-only output
// folder. Each fails on one line that says what happened, with a non-zero exit,
// and never destroys the previous image. Device faults are injected with the
// EMBER_TEST_FAULT hook (src/vk/context.h); full and read-only folders are real
// tmpfs mounts, so those two tests need root with mount rights and skip otherwise.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "io/exr.h"
#include "support/cli_runner.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

fs::path workDir(const std::string& name) { return freshWorkDir("ember_faults_test", name); }

std::string defaultScene() { return fmt::format("'{}'", (kScenes / "explosion.json").string()); }

int sppOf(const fs::path& exr) {
  std::map<std::string, std::string> attr;
  readExr(exr, &attr);
  return std::stoi(attr["ember:spp"]);
}


// No temporary files left next to the output.
size_t temporaries(const fs::path& dir) {
  size_t n = 0;
  for (auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

// A small tmpfs at `dir` (root with mount rights only); unmounted by the destructor.
struct TmpfsMount {
  fs::path dir;
  bool mounted = false;
  TmpfsMount(const fs::path& d, const char* size) : dir(d) {
    fs::create_directories(d);
    mounted = std::system(fmt::format("mount -t tmpfs -o size={} tmpfs '{}' 2>/dev/null", size, d.string()).c_str()) == 0;
  }
  bool remountReadOnly() { return std::system(fmt::format("mount -o remount,ro '{}'", dir.string()).c_str()) == 0; }
  ~TmpfsMount() {
    if (mounted) (void)std::system(fmt::format("umount '{}'", dir.string()).c_str());
  }
};

// `--resume out` of the default scene at `size`^2 up to `spp`: completes with that spp.
void expectResumesTo(const fs::path& dir, const std::string& out, int size, int spp) {
  CliResult r = runEmber(fmt::format("render {} --width {} --height {} --resume {} --spp {} --quiet --no-preview", defaultScene(),
                                     size, size, out, spp),
                         dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(sppOf(dir / out), spp);
}

}  // namespace

// SIGTERM (as sent by a batch scheduler) stops a render like Ctrl-C: the
// accumulated image is written with its true spp, and --resume continues it.
TEST(Faults, SigtermWritesTheAccumulatedImageAndResumes) {
  fs::path dir = workDir("sigterm");
  std::string cmd = fmt::format("cd '{}' && ( '{}' render {} -o t.exr --width 24 --height 24 --spp 10000000 --quiet --no-preview "
                                "2>err.txt & pid=$!; sleep 3; kill -TERM $pid; wait $pid; echo $? > code.txt )",
                                dir.string(), EMBER_BINARY, defaultScene());
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(std::stoi(slurp(dir / "code.txt")), 130) << slurp(dir / "err.txt");
  int spp = sppOf(dir / "t.exr");
  EXPECT_GT(spp, 0);
  expectResumesTo(dir, "t.exr", 24, spp + 2);
}

// A volume whose bricks exceed the device's largest storage buffer binding
// (lavapipe: 128 MiB; it used to be refused) renders: the voxel pool is read by
// device address (render/voxel_pages.h). Spread over pages of 4096 blocks by a
// test hook it renders bit-identically, and u8 storage of the same field too.
TEST(Faults, VolumePastOneStorageBufferRenders) {
  fs::path dir = workDir("too_large");
  ASSERT_EQ(runEmber("mkvol explosion big.vdb --res 360", dir).exitCode, 0);
  std::string scene = slurp(kScenes / "explosion.json");
  scene = std::regex_replace(scene, std::regex("\"file\": *\"[^\"]*\""), "\"file\": \"big.vdb\"");
  writeText(dir / "big.json", scene);
  const std::string args = " --width 8 --height 8 --spp 1 --no-preview";
  // One 2 GiB page the pool is copied into, against the pool's own 62.5 MiB segments used in place.
  CliResult one = runEmber("render big.json -o one.exr" + args, dir, "EMBER_NO_HOST_IMPORT=1");
  ASSERT_EQ(one.exitCode, 0) << one.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(one.err, m, std::regex("voxel pool: ([0-9.]+) MiB of float storage in ([0-9]+) device buffer")))
      << one.err;
  EXPECT_GT(std::stod(m[1].str()), 128.0) << "the test volume must exceed one 128 MiB binding";
  EXPECT_EQ(m[2].str(), "1");
  CliResult many = runEmber("render big.json -o many.exr" + args, dir);
  ASSERT_EQ(many.exitCode, 0) << many.err;
  ASSERT_TRUE(std::regex_search(many.err, m, std::regex("in ([0-9]+) device buffers"))) << many.err;
  EXPECT_GT(std::stoi(m[1].str()), 2);
  Image a = readExr(dir / "one.exr"), b = readExr(dir / "many.exr");
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    EXPECT_EQ(a.rgb[i], b.rgb[i]) << "pixel " << i;
    sum += a.rgb[i].x;
  }
  EXPECT_GT(sum, 0.0);
  writeText(dir / "small.json", std::regex_replace(scene, std::regex("\"storage\": *\"float\""), "\"storage\": \"u8\""));
  CliResult ok = runEmber("render small.json -o small.exr --width 8 --height 8 --spp 1 --quiet --no-preview", dir);
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
}

TEST(Faults, OutOfDeviceMemoryIsReportedWithTheSize) {
  fs::path dir = workDir("oom");
  CliResult r = runEmber(fmt::format("render {} -o o.exr --width 16 --height 16 --spp 2 --quiet", defaultScene()), dir,
                         "EMBER_TEST_FAULT=out-of-device-memory:brickVoxels");
  EXPECT_EQ(r.exitCode, 1);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(r.errLines()[0], std::regex("out of device memory: cannot allocate [0-9.]+ MiB for brickVoxels")))
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.exr"));
}

// A lost device ends the render; the image last written (atomically) stays,
// the message says how many spp it holds, and --resume continues it.
TEST(Faults, LostDeviceKeepsTheLastImageWritten) {
  fs::path dir = workDir("device_lost");
  CliResult r = runEmber(fmt::format("render {} -o l.exr --width 16 --height 16 --spp 100000 --write-every 0.001 --quiet --no-preview",
                                     defaultScene()),
                         dir, "EMBER_TEST_FAULT=device-lost:4");
  EXPECT_EQ(r.exitCode, 1);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("was lost .*l\\.exr keeps the last image written, ([0-9]+) spp: continue it "
                                                      "with --resume l\\.exr")))
      << r.err;
  int spp = std::stoi(m[1]);
  EXPECT_EQ(sppOf(dir / "l.exr"), spp);
  EXPECT_EQ(temporaries(dir), 0u);
  expectResumesTo(dir, "l.exr", 16, spp + 1);
}

TEST(Faults, FullDiskKeepsThePreviousImage) {
  fs::path dir = workDir("full");
  TmpfsMount mount(dir / "disk", "256k");
  if (!mount.mounted) GTEST_SKIP() << "needs root with mount rights for a small tmpfs";
  const std::string args = fmt::format("render {} -o disk/f.exr --spp 2 --quiet", defaultScene());
  ASSERT_EQ(runEmber(args + " --width 16 --height 16", dir).exitCode, 0);
  const std::string before = slurp(dir / "disk/f.exr");
  // Fill the disk, then render a larger image over the previous one.
  (void)std::system(fmt::format("dd if=/dev/zero of='{}' bs=1k count=1024 2>/dev/null", (dir / "disk/fill").string()).c_str());
  CliResult r = runEmber(args + " --width 64 --height 64", dir);
  EXPECT_NE(r.exitCode, 0);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.errLines()[0].find("disk/f.exr"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "disk/f.exr"), before);
  EXPECT_EQ(temporaries(dir / "disk"), 0u);
}

TEST(Faults, ReadOnlyFolderKeepsThePreviousImage) {
  fs::path dir = workDir("read_only");
  TmpfsMount mount(dir / "disk", "4m");
  if (!mount.mounted) GTEST_SKIP() << "needs root with mount rights for a small tmpfs";
  const std::string args = fmt::format("render {} -o disk/r.exr --width 16 --height 16 --spp 2 --quiet", defaultScene());
  ASSERT_EQ(runEmber(args, dir).exitCode, 0);
  const std::string before = slurp(dir / "disk/r.exr");
  ASSERT_TRUE(mount.remountReadOnly());
  CliResult r = runEmber(args, dir);
  EXPECT_NE(r.exitCode, 0);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.errLines()[0].find("disk/r.exr: output folder is not writable"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "disk/r.exr"), before);
}
