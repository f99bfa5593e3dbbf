// VDB files as simulation tools write them (issue 13): level sets, double
// grids, empty first frames, volumes far from the index origin, duplicate grid
// names. Written by tests/support/make_test_vdbs.cpp.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstring>
#include <filesystem>

#include "io/exr.h"
#include "light/environment_light.h"
#include "render/renderer.h"
#include "support/cli_runner.h"
#include "support/reference_ray.h"
#include "volume/bricks/brick_grid.h"
#include "scene/scene.h"
#include "volume/vdb/vdb_loader.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

VolumeSpec spec(const std::string& file, LevelSetMode levelSet = LevelSetMode::Refuse) {
  VolumeSpec s;
  s.file = kScenes / file;
  s.emission.mode = EmissionMode::Grid;
  s.emission.grid = "emission";
  s.levelSet = levelSet;
  return s;
}

struct Loaded {
  VolumeField field;
  std::vector<std::string> warnings;
};

Loaded load(const VolumeSpec& s) {
  Loaded l;
  l.field = loadVolumeField(s, [&](const std::string& w) { l.warnings.push_back(w); });
  return l;
}

bool mentions(const std::vector<std::string>& lines, const std::string& text) {
  for (auto& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

std::string sceneJson(const std::string& vdb, const std::string& volumeExtra = "") {
  return fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5]}},
    "film": {{"width": 16, "height": 16}},
    "volume": {{"file": "{}", "emission": {{"grid": "emission"}}{}}}}})",
                     (kScenes / vdb).string(), volumeExtra);
}

}  // namespace

// A level set is not a density: refused by default (bad_input_test), and with
// volume.level_set "fog" it becomes OpenVDB's fog volume: 1 inside the
// surface, 0 outside, so the sphere's centre is dense and the box's corners empty.
TEST(VdbInputs, LevelSetBecomesFogWhenAsked) {
  EXPECT_THROW(load(spec("levelset.vdb")), InputError);
  Loaded l = load(spec("levelset.vdb", LevelSetMode::Fog));
  EXPECT_TRUE(mentions(l.warnings, "converted to fog")) << (l.warnings.empty() ? "" : l.warnings[0]);
  BrickGrid g = buildBrickGrid(l.field, EMBER_STORAGE_FLOAT);
  // Voxel size 1/32, centre (0.5, 0.5, 0.5) = index 16; radius 0.3 = 9.6 voxels.
  auto sigmaAt = [&](glm::ivec3 vdbIndex) { return g.voxel(vdbIndex - g.originVoxel).x; };
  EXPECT_FLOAT_EQ(sigmaAt(glm::ivec3(16)), 1.0f) << "the inside is density 1";
  EXPECT_FLOAT_EQ(sigmaAt(glm::ivec3(16 + 5, 16, 16)), 1.0f) << "deeper than the 3-voxel band: 1";
  // 2.6 voxels inside the surface, in the inner band of 3 voxels: the ramp reads 2.6 / 3.
  EXPECT_NEAR(sigmaAt(glm::ivec3(16 + 7, 16, 16)), 2.6f / 3.0f, 1e-3f);
  EXPECT_EQ(sigmaAt(glm::ivec3(16 + 11, 16, 16)), 0.0f) << "outside the surface is empty";
  EXPECT_EQ(sigmaAt(glm::ivec3(16 + 8, 16 + 8, 16 + 8)), 0.0f) << "a corner of the bounds is empty (no haze)";
}

// The expected image of the fog sphere: rendered by the CLI (exact integrator,
// pixel centres) against the double-precision line integral of the same bricks
// (support/reference_ray.h), with the hard-case tolerance. Its centre is dense
// (a shell, as max(phi, 0) made it, would let 0.874 of the light through).
TEST(VdbInputs, LevelSetFogMatchesItsExpectedImage) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "levelset-image");
  writeText(dir / "s.json", fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5],
      "projection": "orthographic", "ortho_height": 1.0}},
    "film": {{"width": 17, "height": 17, "jitter": false}}, "environment": {{"radiance": 1}},
    "volume": {{"file": "{}", "level_set": "fog", "sigma_t_scale": 4, "emission": {{"grid": "emission", "scale": 0.25}}}}}})",
                                        (kScenes / "levelset.vdb").string()));
  CliResult r = runEmber("render s.json -o fog.exr --spp 1 --quiet --no-preview", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Image img = readExr(dir / "fog.exr");
  Scene scene = loadScene(dir / "s.json");
  auto environment = loadEnvironment(scene.path, scene.environment, [](const std::string&) {});
  BrickGrid grid = buildBrickGrid(loadVolumeField(scene.volume, [](const std::string&) {}), scene.volume.storage);
  RenderSettings rs = settingsFromScene(scene, environment);
  const std::vector<test::RayReference> ref = test::referenceImage(grid, rs, 1.0);
  ASSERT_EQ(img.rgb.size(), ref.size());
  double maxRef = 0;
  for (auto& p : ref) maxRef = std::max(maxRef, p.radiance);
  size_t bad = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    if (std::fabs(img.rgb[i].x - ref[i].radiance) > 1e-5 * ref[i].radiance + std::ldexp(maxRef, -23) + ref[i].floatSensitivity) {
      EXPECT_LT(++bad, 4u) << "pixel " << i << ": " << img.rgb[i].x << " against " << ref[i].radiance;
    }
  }
  EXPECT_EQ(bad, 0u);
  // The centre ray crosses the sphere's diameter: optical depth 4 x (2 x 0.20625 of density 1 + the two 3-voxel ramps,
  // 2 x 0.09375 / 2) = 2.025, to a voxel's worth of interpolation at the ramp's ends.
  const test::RayReference& centre = ref[8 * 17 + 8];
  EXPECT_NEAR(centre.opticalDepth, 2.025, 4.0 * 2.0 / 32.0 * 0.25);
  EXPECT_LT(std::exp(-centre.opticalDepth), 0.2) << "the inside is dense, not an empty shell";
}

// Double grids are converted to float and say so; the volume equals the float file's.
TEST(VdbInputs, DoubleGridsLoadAsFloat) {
  Loaded d = load(spec("double.vdb")), f = load(spec("box-075.vdb"));
  EXPECT_TRUE(mentions(d.warnings, "double values: converted to float"));
  BrickGrid gd = buildBrickGrid(d.field, EMBER_STORAGE_FLOAT), gf = buildBrickGrid(f.field, EMBER_STORAGE_FLOAT);
  EXPECT_EQ(gd.voxels.words(), gf.voxels.words());
}

// Index coordinates of 4e7 (past float's 2^24): composed in double, the volume
// lands where box-075.vdb's does, to float rounding of small numbers.
TEST(VdbInputs, FarIndexCoordinatesDoNotShiftTheVolume) {
  BrickGrid far = buildBrickGrid(load(spec("far.vdb")).field, EMBER_STORAGE_FLOAT);
  BrickGrid near = buildBrickGrid(load(spec("box-075.vdb")).field, EMBER_STORAGE_FLOAT);
  EXPECT_EQ(far.originVoxel - near.originVoxel, glm::ivec3(40000000));
  for (const glm::vec3 world : {glm::vec3(0.0f), glm::vec3(0.5f), glm::vec3(1.0f, 0.25f, 0.75f)}) {
    glm::vec3 a = glm::vec3(far.info.index_from_world * glm::vec4(world, 1.0f));
    glm::vec3 b = glm::vec3(near.info.index_from_world * glm::vec4(world, 1.0f));
    EXPECT_NEAR(glm::length(a - b), 0.0f, 1e-4f) << "local index of world (" << world.x << ", " << world.y << ", " << world.z << ")";
  }
  EXPECT_EQ(far.voxels.words(), near.voxels.words());
  // The rendered images agree too.
  fs::path dir = freshWorkDir("ember_vdb_inputs", "far");
  writeText(dir / "far.json", sceneJson("far.vdb"));
  writeText(dir / "near.json", sceneJson("box-075.vdb"));
  ASSERT_EQ(runEmber("render far.json -o far.exr --spp 4 --quiet --no-preview", dir).exitCode, 0);
  ASSERT_EQ(runEmber("render near.json -o near.exr --spp 4 --quiet --no-preview", dir).exitCode, 0);
  Image a = readExr(dir / "far.exr"), b = readExr(dir / "near.exr");
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  double maxDiff = 0, mean = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    maxDiff = std::max(maxDiff, double(glm::length(a.rgb[i] - b.rgb[i])));
    mean += b.rgb[i].x / double(a.rgb.size());
  }
  EXPECT_GT(mean, 0.0);
  EXPECT_LT(maxDiff, 1e-4 * std::max(1.0, mean));
}

// The first frames of a simulation are empty: the render is black with a
// warning and exit 0, and info says "empty" instead of bounds.
TEST(VdbInputs, EmptyGridRendersBlackWithAWarning) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "empty");
  writeText(dir / "s.json", sceneJson("empty.vdb"));
  CliResult r = runEmber("render s.json -o e.exr --spp 2 --quiet --no-preview", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("no active voxels"), std::string::npos) << r.err;
  Image img = readExr(dir / "e.exr");
  for (auto& p : img.rgb) ASSERT_EQ(p, glm::vec3(0.0f));
  CliResult info = runEmber("info s.json", dir);
  EXPECT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("empty"), std::string::npos) << info.out;
  EXPECT_EQ(info.out.find("2147483647"), std::string::npos) << info.out;
}

// Two grids named density: info prints the names the scene can use, "density"
// takes the first with a warning, "density[1]" the second.
TEST(VdbInputs, InfoNamesDuplicateGridsAsTheSceneMustUseThem) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "duplicate");
  writeText(dir / "s.json", sceneJson("duplicate.vdb"));
  CliResult info = runEmber("info s.json", dir);
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("grid \"density[0]\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("grid \"density[1]\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("leaves, bbox [0 0 0]..[15 15 15]; used as volume.density_grid"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("ignored"), std::string::npos) << info.out;
  CliResult first = runEmber("render s.json -o d.exr --spp 1 --quiet --no-preview", dir);
  EXPECT_EQ(first.exitCode, 0) << first.err;
  EXPECT_NE(first.err.find("2 grids are named \"density\"; using the first"), std::string::npos) << first.err;
  writeText(dir / "second.json", sceneJson("duplicate.vdb", R"(, "density_grid": "density[1]")"));
  CliResult second = runEmber("render second.json -o d.exr --spp 1 --quiet --no-preview", dir);
  EXPECT_EQ(second.exitCode, 0) << second.err;
  EXPECT_EQ(second.err.find("warning"), std::string::npos) << second.err;
}

// Emission written at another resolution than density is resampled
// trilinearly onto the density's voxels, and says so: a ramp in world x
// stays that ramp (trilinear interpolation reproduces linear functions).
TEST(VdbInputs, GridsOfOtherResolutionsAreResampled) {
  Loaded l = load(spec("coarse-emission.vdb"));
  EXPECT_TRUE(mentions(l.warnings, "trilinear field is sampled")) << (l.warnings.empty() ? "" : l.warnings[0]);
  BrickGrid g = buildBrickGrid(l.field, EMBER_STORAGE_FLOAT);
  for (int x = 0; x <= 14; ++x) {
    const glm::vec4 v = g.voxel(glm::ivec3(x, 4, 4) - g.originVoxel);
    EXPECT_NEAR(v.y, x / 16.0f, 1e-5f) << "fine voxel " << x << ": world x " << x / 16.0f;
  }
  // A transform that differs by far less than a voxel (5e-9 world units, voxel 1/16) is the same index space.
  Loaded nudged = load(spec("nudged.vdb"));
  EXPECT_FALSE(mentions(nudged.warnings, "another index space"));
}

// A non-zero background is what inactive voxels hold inside the grid's active
// bounds (a stored inactive value is not data); outside the bounds space is
// empty. A warning says so.
TEST(VdbInputs, BackgroundAppliesInsideTheActiveBoundsOnly) {
  Loaded l = load(spec("background.vdb"));
  EXPECT_TRUE(mentions(l.warnings, "background 0.1")) << (l.warnings.empty() ? "" : l.warnings[0]);
  BrickGrid g = buildBrickGrid(l.field, EMBER_STORAGE_FLOAT);
  auto sigmaAt = [&](glm::ivec3 i) { return g.voxel(i - g.originVoxel).x; };
  EXPECT_FLOAT_EQ(sigmaAt(glm::ivec3(1, 1, 1)), 1.0f);
  EXPECT_FLOAT_EQ(sigmaAt(glm::ivec3(5, 5, 5)), 0.1f) << "an inactive voxel inside the bounds reads the background, not 7";
  EXPECT_EQ(sigmaAt(glm::ivec3(13, 13, 13)), 0.0f) << "outside the active bounds space is empty";
  EXPECT_EQ(sigmaAt(glm::ivec3(-3, 2, 2)), 0.0f);
}

// Blender's relative temperature (about 0..2) glows with nothing under the
// defaults: the refusal names the grid's range, the Kelvin it maps to and the
// fix; "convention": "blender" (kelvin = 1000 x grid, as Cycles) renders it.
TEST(VdbInputs, BlenderTemperatureNamesTheCauseAndThePreset) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "blender");
  auto scene = [&](const std::string& emission) {
    return fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5]}},
      "film": {{"width": 16, "height": 16}}, "volume": {{"file": "{}", "emission": {}}}}})",
                       (kScenes / "blender.vdb").string(), emission);
  };
  writeText(dir / "default.json", scene(R"({"temperature_grid": "temperature"})"));
  CliResult dark = runEmber("render default.json -o d.exr --spp 1 --quiet --no-preview", dir);
  EXPECT_EQ(dark.exitCode, 1);
  ASSERT_EQ(dark.errLines().size(), 1u) << dark.err;
  for (const char* m : {"temperature", "1.8", "convention", "blender"})
    EXPECT_NE(dark.err.find(m), std::string::npos) << m << " in " << dark.err;
  EXPECT_FALSE(fs::exists(dir / "d.exr"));
  CliResult info = runEmber("info default.json", dir);
  EXPECT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("warning: nothing emits: temperature grid \"temperature\" reaches at most 1.8"), std::string::npos)
      << info.out;
  writeText(dir / "blender.json", scene(R"({"temperature_grid": "temperature", "convention": "blender"})"));
  CliResult lit = runEmber("render blender.json -o b.exr --spp 1 --quiet --no-preview", dir);
  ASSERT_EQ(lit.exitCode, 0) << lit.err;
  Image img = readExr(dir / "b.exr");
  double sum = 0;
  for (auto& p : img.rgb) sum += p.x;
  EXPECT_GT(sum, 0.0);
  // The presets set defaults; explicit keys win.
  writeText(dir / "pbrt.json", scene(R"({"temperature_grid": "temperature", "convention": "pbrt", "temperature_cutoff": 50})"));
  Scene pbrt = loadScene(dir / "pbrt.json");
  EXPECT_EQ(pbrt.volume.emission.temperatureMapping, TemperatureMapping::OffsetThenScale);
  EXPECT_EQ(pbrt.volume.emission.weighting, EmissionWeighting::Absorption);
  EXPECT_EQ(pbrt.volume.emission.temperatureCutoff, 50.0f);
  EXPECT_EQ(loadScene(dir / "blender.json").volume.emission.temperatureScale, 1000.0f);
}

// A simulation cache as a sequence (fire.####.vdb): --frames renders one image
// per frame, and an empty first frame renders black instead of stopping it.
TEST(VdbInputs, SequenceWithAnEmptyFirstFrameRendersEveryFrame) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "sequence");
  fs::copy_file(kScenes / "empty.vdb", dir / "seq.0001.vdb");
  fs::copy_file(kScenes / "box-075.vdb", dir / "seq.0002.vdb");
  fs::copy_file(kScenes / "box.vdb", dir / "seq.0003.vdb");
  writeText(dir / "s.json", R"({"camera": {"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5]},
    "film": {"width": 16, "height": 16}, "volume": {"file": "seq.####.vdb", "emission": {"grid": "emission"}}})");
  CliResult r = runEmber("render s.json --frames 1-3 -o out.####.exr --spp 1 --quiet --no-preview", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("seq.0001.vdb: grid \"density\" has no active voxels"), std::string::npos) << r.err;
  double sums[3] = {0, 0, 0};
  for (int f = 1; f <= 3; ++f) {
    Image img = readExr(dir / fmt::format("out.{:04d}.exr", f));
    for (auto& p : img.rgb) sums[f - 1] += p.x;
  }
  EXPECT_EQ(sums[0], 0.0);
  EXPECT_GT(sums[1], 0.0);
  // k_e 1 in both: (1 - exp(-sigma d)) / sigma is less at density 1 than at 0.75, so frame 3 is darker.
  EXPECT_LT(sums[2], sums[1]) << "each frame reads its own file";
  // A sequence needs --frames, and several frames need an output pattern: one line each.
  CliResult noFrames = runEmber("render s.json -o x.exr --quiet", dir);
  EXPECT_EQ(noFrames.exitCode, 1);
  EXPECT_EQ(noFrames.errLines().size(), 1u) << noFrames.err;
  EXPECT_NE(noFrames.err.find("--frames"), std::string::npos) << noFrames.err;
  CliResult noPattern = runEmber("render s.json --frames 1-3 -o x.exr --quiet", dir);
  EXPECT_EQ(noPattern.exitCode, 1);
  EXPECT_NE(noPattern.err.find("x.exr: renders frames 1-3"), std::string::npos) << noPattern.err;
  EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

// Velocity grids as tools write them: Blender's fluid cache (velocity, with
// flame, a relative temperature and color_r/g/b) and split float components at
// another resolution (vel.x/.y/.z). Each is found by name, said in info, and
// blurs the image; "none" turns it off, and a named grid that is not there is a
// one-line error naming the file and the key.
TEST(VdbInputs, VelocityGridsAreFoundAsBlenderAndHoudiniWriteThem) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "velocity");
  auto scene = [&](const std::string& vdb, const std::string& volume, const std::string& shutter) {
    return fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5], "shutter": {}}},
      "film": {{"width": 16, "height": 16}}, "volume": {{"file": "{}"{}}}}})",
                       shutter, (kScenes / vdb).string(), volume);
  };
  auto mean = [&](const std::string& exr) {
    double sum = 0;
    Image img = readExr(dir / exr);
    for (auto& p : img.rgb) sum += p.x;
    return sum / double(img.rgb.size());
  };
  const std::string blender = R"(, "emission": {"convention": "blender"}, "motion": {"unit": "frame"})";
  writeText(dir / "blender.json", scene("blender-fluid.vdb", blender, "[0, 0.5]"));
  writeText(dir / "blender-static.json", scene("blender-fluid.vdb", blender, "[0, 0]"));
  CliResult info = runEmber("info blender.json", dir);
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("velocity blur: on - \"velocity\" (vec3s), by name"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("velocity cells:"), std::string::npos) << info.out;
  ASSERT_EQ(runEmber("render blender.json -o b.exr --spp 4 --quiet --no-preview", dir).exitCode, 0);
  ASSERT_EQ(runEmber("render blender-static.json -o bs.exr --spp 4 --quiet --no-preview", dir).exitCode, 0);
  // The box moves 4 voxels (of 16) along +x over the shutter: its image changes.
  EXPECT_GT(std::fabs(mean("b.exr") - mean("bs.exr")), 0.01 * mean("bs.exr"));

  writeText(dir / "split.json", scene("split-velocity.vdb", R"(, "emission": {"grid": "emission"}, "motion": {"unit": "frame"})", "[0, 0.5]"));
  CliResult split = runEmber("info split.json", dir);
  ASSERT_EQ(split.exitCode, 0) << split.err;
  EXPECT_NE(split.out.find("\"vel.x\", \"vel.y\", \"vel.z\" (float components), by name (split components of \"vel\")"),
            std::string::npos) << split.out;
  // 8 world units per frame of a 1/16 voxel: 128 voxels per frame.
  EXPECT_NE(split.out.find("cells up to 128 voxels per frame"), std::string::npos) << split.out;

  writeText(dir / "off.json", scene("blender-fluid.vdb", R"(, "emission": {"convention": "blender"}, "motion": {"velocity_grid": "none"})", "[0, 0.5]"));
  CliResult off = runEmber("info off.json", dir);
  EXPECT_NE(off.out.find("velocity blur: off - volume.motion.velocity_grid is \"none\""), std::string::npos) << off.out;

  writeText(dir / "missing.json", scene("blender-fluid.vdb", R"(, "emission": {}, "motion": {"velocity_grid": "vel"})", "[0, 0.5]"));
  CliResult missing = runEmber("render missing.json -o m.exr --quiet", dir);
  EXPECT_EQ(missing.exitCode, 1);
  ASSERT_EQ(missing.errLines().size(), 1u) << missing.err;
  EXPECT_NE(missing.err.find("missing.json: volume.motion: "), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("no vec3 grid \"vel\""), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "m.exr"));

  // Quantised bricks under velocity blur would decode a voxel on a brick face two ways (issue 30): refused.
  writeText(dir / "u16.json", scene("blender-fluid.vdb", blender + R"(, "storage": "u16")", "[0, 0.5]"));
  CliResult u16 = runEmber("render u16.json -o q.exr --quiet", dir);
  EXPECT_EQ(u16.exitCode, 1);
  ASSERT_EQ(u16.errLines().size(), 1u) << u16.err;
  EXPECT_NE(u16.err.find("u16.json: volume.storage \"u16\" with velocity blur"), std::string::npos) << u16.err;
  EXPECT_FALSE(fs::exists(dir / "q.exr"));
  writeText(dir / "u16-static.json", scene("blender-fluid.vdb", blender + R"(, "storage": "u16")", "[0, 0]"));
  EXPECT_EQ(runEmber("render u16-static.json -o qs.exr --spp 1 --quiet --no-preview", dir).exitCode, 0) << "without blur it renders";
}

// Scenes that name no grid get the ones tools write: density, then temperature
// (or heat) as a blackbody, else flame(s); the image equals the one of a scene
// naming them, and info says which grids are used and why the rest are not.
TEST(VdbInputs, GridsAreFoundByTheNamesToolsWrite) {
  fs::path dir = freshWorkDir("ember_vdb_inputs", "grid-names");
  auto scene = [&](const std::string& vdb, const std::string& volume) {
    return fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5]}},
      "film": {{"width": 16, "height": 16}}, "volume": {{"file": "{}"{}}}}})",
                       (kScenes / vdb).string(), volume);
  };
  writeText(dir / "auto.json", scene("houdini-pyro.vdb", R"(, "emission": {})"));
  writeText(dir / "named.json", scene("houdini-pyro.vdb", R"(, "density_grid": "density", "emission": {"temperature_grid": "temperature"})"));
  CliResult a = runEmber("render auto.json -o auto.exr --spp 2 --no-preview", dir);
  ASSERT_EQ(a.exitCode, 0) << a.err;
  EXPECT_NE(a.err.find("blackbody of temperature grid \"temperature\" (volume.emission names no grid"), std::string::npos) << a.err;
  ASSERT_EQ(runEmber("render named.json -o named.exr --spp 2 --quiet --no-preview", dir).exitCode, 0);
  Image ia = readExr(dir / "auto.exr"), in = readExr(dir / "named.exr");
  ASSERT_EQ(ia.rgb.size(), in.rgb.size());
  EXPECT_EQ(std::memcmp(ia.rgb.data(), in.rgb.data(), ia.rgb.size() * sizeof(glm::vec3)), 0);
  double sum = 0;
  for (auto& p : ia.rgb) sum += p.x;
  EXPECT_GT(sum, 0.0);

  CliResult info = runEmber("info auto.json", dir);
  ASSERT_EQ(info.exitCode, 0) << info.err;
  for (const char* m : {"density grid \"density\" (volume.density_grid names none", "; used as volume.density_grid",
                        "; used as volume.emission.temperature_grid", "grid \"flame\"", "ignored: emission comes from \"temperature\"",
                        "a velocity grid: velocity blur reads it while camera.shutter is open",
                        "velocity blur: off - camera.shutter is at frame time 0"})
    EXPECT_NE(info.out.find(m), std::string::npos) << m << " in " << info.out;
  // An open shutter over Houdini's vel: velocity blur picks it up by name.
  const std::string shuttered = fmt::format(R"({{"camera": {{"position": [0.5, 0.5, 3.0], "look_at": [0.5, 0.5, 0.5],
      "shutter": [-0.25, 0.25]}}, "film": {{"width": 16, "height": 16}},
      "volume": {{"file": "{}", "emission": {{}}, "motion": {{"unit": "frame"}}}}}})", (kScenes / "houdini-pyro.vdb").string());
  writeText(dir / "shutter.json", shuttered);
  CliResult s = runEmber("render shutter.json -o s.exr --spp 2 --no-preview", dir);
  ASSERT_EQ(s.exitCode, 0) << s.err;
  EXPECT_NE(s.err.find("velocity blur: on - \"vel\" (vec3s), by name"), std::string::npos) << s.err;
  EXPECT_NE(std::memcmp(readExr(dir / "s.exr").rgb.data(), ia.rgb.data(), ia.rgb.size() * sizeof(glm::vec3)), 0)
      << "the open shutter advects the box along vel";
  // Without volume.emission the temperature grid is left out, and info says how to use it.
  writeText(dir / "dark.json", scene("houdini-pyro.vdb", R"(}, "environment": {"radiance": 1)"));
  CliResult dark = runEmber("info dark.json", dir);
  ASSERT_EQ(dark.exitCode, 0) << dark.err;
  EXPECT_NE(dark.out.find("ignored: a temperature grid, but the scene has no volume.emission"), std::string::npos) << dark.out;

  // EmberGen's flames (no temperature) is an emission grid; Blender's heat a temperature.
  writeText(dir / "embergen.json", scene("embergen.vdb", R"(, "emission": {})"));
  CliResult e = runEmber("info embergen.json", dir);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  EXPECT_NE(e.out.find("grid \"flames\" (float"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("; used as volume.emission.grid"), std::string::npos) << e.out;
  writeText(dir / "blender.json", scene("blender-heat.vdb", R"(, "emission": {"convention": "blender"})"));
  CliResult b = runEmber("render blender.json -o b.exr --spp 1 --no-preview", dir);
  ASSERT_EQ(b.exitCode, 0) << b.err;
  EXPECT_NE(b.err.find("temperature grid \"heat\""), std::string::npos) << b.err;

  // A file of one other scalar grid: that is the density. Two: a one-line error naming the key.
  writeText(dir / "lone.json", scene("lone-grid.vdb", R"(}, "environment": {"radiance": 1)"));
  CliResult lone = runEmber("render lone.json -o l.exr --spp 1 --no-preview", dir);
  ASSERT_EQ(lone.exitCode, 0) << lone.err;
  EXPECT_NE(lone.err.find("density grid \"cloud\""), std::string::npos) << lone.err;
  writeText(dir / "two.json", scene("two-unnamed.vdb", R"(}, "environment": {"radiance": 1)"));
  CliResult two = runEmber("render two.json -o t.exr --spp 1 --no-preview", dir);
  EXPECT_EQ(two.exitCode, 1);
  ASSERT_EQ(two.errLines().size(), 1u) << two.err;
  for (const char* m : {"two.json", "two-unnamed.vdb", "volume.density_grid", "\"cloud\"", "\"smoke\""})
    EXPECT_NE(two.err.find(m), std::string::npos) << m << " in " << two.err;
  EXPECT_FALSE(fs::exists(dir / "t.exr"));
}
