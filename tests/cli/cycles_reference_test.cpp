// Blender's picture (issue 28): the explosion as Blender's fluid cache writes it
// (`mkvol explosion --as blender --res 32`: temperature / 1000), in scenes that say
// only that they come from Blender (volume.convention "blender", a Principled Volume
// with Blackbody Intensity 1), rendered by ember and compared with Cycles' own
// renders of the same scenes stored in tests/data/cycles (Blender 3.4.1, Debian 12,
// scripts/peers/cycles_render.py, 4096 spp, 64x64): the targets. The fire
// (no scattering): luminance mean within 2%, channel means within 3%, 16x16 block
// means within 3% RMS; the smoke (Color 0.8, fnee): block means within 2%.
// Negative control: OpenVDB's voxel placement in the same scene misses by far.
//
// The references: blender -b --factory-startup -t 2 -P scripts/peers/cycles_render.py --
//   tests/data/cycles/fire.json fire-cycles-4096spp.exr --spp 4096 (the VDB beside the JSON).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/exr.h"
#include "support/cli_runner.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;
const fs::path kData = EMBER_TEST_DATA;

struct Agreement {
  double luminance = 0;        // mean luminance, ember / Cycles
  glm::dvec3 channels{0};      // channel means, ember / Cycles
  double blockRms = 0;         // RMS of relative differences of 16x16 block means (blocks above 10% of the mean)
};

double luminance(const glm::vec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

Agreement agree(const Image& a, const Image& b, uint32_t block = 16) {
  Agreement r;
  glm::dvec3 sa(0), sb(0);
  double la = 0, lb = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    sa += glm::dvec3(a.rgb[i]);
    sb += glm::dvec3(b.rgb[i]);
    la += luminance(a.rgb[i]);
    lb += luminance(b.rgb[i]);
  }
  r.luminance = la / lb;
  r.channels = sa / sb;
  const uint32_t bx = a.width / block, by = a.height / block;
  std::vector<double> ma(bx * by, 0.0), mb(bx * by, 0.0);
  for (uint32_t y = 0; y < by * block; ++y)
    for (uint32_t x = 0; x < bx * block; ++x) {
      ma[(y / block) * bx + x / block] += luminance(a.at(x, y));
      mb[(y / block) * bx + x / block] += luminance(b.at(x, y));
    }
  double mean = 0;
  for (double v : mb) mean += v / double(mb.size());
  double sum = 0;
  int used = 0;
  for (size_t k = 0; k < mb.size(); ++k)
    if (mb[k] > 0.1 * mean) {
      sum += std::pow((ma[k] - mb[k]) / mb[k], 2.0);
      ++used;
    }
  r.blockRms = used ? std::sqrt(sum / used) : NAN;
  return r;
}

// Renders tests/data/cycles/NAME.json (copied beside the test VDB) with `edit` applied to its text.
Image render(const std::string& name, const std::string& from = "", const std::string& to = "") {
  const fs::path dir = freshWorkDir("ember_cycles_reference", name + (from.empty() ? "" : "-edited"));
  std::ifstream in(kData / "cycles" / (name + ".json"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (!from.empty()) text.replace(text.find(from), from.size(), to);
  std::ofstream(dir / "scene.json") << text;
  fs::copy_file(kScenes / "explosion-blender32.vdb", dir / "explosion-blender32.vdb", fs::copy_options::overwrite_existing);
  CliResult r = runEmber("render scene.json -o out.exr --quiet --no-preview", dir);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return readExr(dir / "out.exr");
}

}  // namespace

TEST(CyclesReference, BlenderFireMatchesCycles) {
  const Image cycles = readExr(kData / "cycles" / "fire-cycles-4096spp.exr");
  const Agreement a = agree(render("fire"), cycles);
  EXPECT_NEAR(a.luminance, 1.0, 0.02);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.channels[c], 1.0, 0.03) << "channel " << c;
  EXPECT_LE(a.blockRms, 0.03);
  // Negative control: the same VDB at OpenVDB's placement (voxel i at i) is another picture.
  const Agreement wrong = agree(render("fire", "\"convention\": \"blender\",", "\"convention\": \"blender\", \"voxel_placement\": 0,"), cycles);
  EXPECT_GT(wrong.blockRms, 0.1) << "the placement test cannot fail";
}

TEST(CyclesReference, BlenderSmokeMatchesCycles) {
  const Agreement a = agree(render("smoke"), readExr(kData / "cycles" / "smoke-cycles-4096spp.exr"));
  EXPECT_LE(a.blockRms, 0.02);
  EXPECT_NEAR(a.luminance, 1.0, 0.02);
}
