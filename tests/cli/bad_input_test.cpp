// Bad input: a clear one-line error naming the file and the field, a non-zero
// exit code, and no output written (not even a temporary file).
#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli_runner.h"

using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

struct BadCase {
  const char* name;
  std::string sceneJson;  // written to <dir>/scene.json; empty = no scene file
  std::string extraArgs;
  std::vector<std::string> mustMention;
};

std::string scene(const std::string& volume, const std::string& rest = "") {
  return R"({"film": {"width": 8, "height": 8}, "volume": )" + volume + rest + "}";
}

const std::string kBox = R"({"file": ")" + (kScenes / "box.vdb").string() + R"(", "emission": {"grid": "emission"}})";

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, FailsWithOneLineNamingFileAndField) {
  const BadCase& c = GetParam();
  fs::path dir = fs::temp_directory_path() / "ember_bad_input" / c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  if (!c.sceneJson.empty()) writeText(dir / "scene.json", c.sceneJson);
  CliResult r = runEmber("render scene.json -o out.exr --quiet " + c.extraArgs, dir);
  EXPECT_NE(r.exitCode, 0) << r.err;
  auto lines = r.errLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("ember: error: ", 0), 0u) << lines[0];
  for (const std::string& m : c.mustMention) EXPECT_NE(lines[0].find(m), std::string::npos) << "missing '" << m << "' in: " << lines[0];
  for (auto& e : fs::directory_iterator(dir)) {
    std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "scene.json" || n == "stdout.txt" || n == "stderr.txt") << "unexpected output " << n;
  }
}

const std::string kNan = R"({"file": ")" + (kScenes / "nan.vdb").string() + R"(", "emission": {"grid": "emission"}})";
const std::string kVec = R"({"file": ")" + (kScenes / "vec.vdb").string() + R"("})";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCase{"missing_scene", "", "", {"scene.json", "not found"}},
        BadCase{"missing_vdb", scene(R"({"file": "missing.vdb"})"), "", {"missing.vdb", "not found"}},
        BadCase{"vdb_is_directory", scene(R"({"file": "."})"), "", {"directory"}},
        BadCase{"malformed_json", R"({"volume": {"file": "x.vdb",)", "", {"scene.json", "malformed JSON"}},
        BadCase{"unknown_estimator", scene(kBox, R"(, "integrator": {"estimator": "pointy"})"), "",
                {"scene.json", "integrator.estimator", "pointy"}},
        BadCase{"unknown_estimator_flag", scene(kBox), "--estimator pointy", {"--estimator", "pointy"}},
        BadCase{"exact_flag_value", scene(kBox), "--exact maybe", {"--exact", "maybe"}},
        BadCase{"unknown_key", scene(kBox, R"(, "integrater": {})"), "", {"scene.json", "integrater"}},
        BadCase{"missing_grid", scene(R"({"file": ")" + (kScenes / "box.vdb").string() + R"(", "density_grid": "smoke"})"),
                "", {"box.vdb", "smoke", "volume.density_grid", "\"density\""}},
        BadCase{"missing_emission_grid", scene(R"({"file": ")" + (kScenes / "box.vdb").string() + R"(", "emission": {"grid": "fire"}})"),
                "", {"box.vdb", "fire", "volume.emission.grid"}},
        BadCase{"vector_grid", scene(kVec), "", {"vec.vdb", "density", "float grid"}},
        BadCase{"nan_voxels", scene(kNan), "", {"nan.vdb", "density", "NaN"}},
        BadCase{"level_set", scene(R"({"file": ")" + (kScenes / "levelset.vdb").string() + R"(", "emission": {"grid": "emission"}})"),
                "", {"levelset.vdb", "density", "level set", "volume.level_set"}},
        BadCase{"level_set_mode", scene(kBox.substr(0, kBox.size() - 1) + R"(, "level_set": "sdf"})"), "",
                {"scene.json", "volume.level_set", "sdf"}},
        BadCase{"zero_film", R"({"film": {"width": 0, "height": 8}, "volume": )" + kBox + "}", "", {"scene.json", "film.width"}},
        BadCase{"huge_film", R"({"film": {"width": 8, "height": 1000000}, "volume": )" + kBox + "}", "",
                {"scene.json", "film.height"}},
        BadCase{"zero_film_flag", scene(kBox), "--width 0", {"film.width"}},
        BadCase{"spp_zero", scene(kBox, R"(, "integrator": {"spp": 0})"), "", {"scene.json", "integrator.spp"}},
        BadCase{"spp_zero_flag", scene(kBox), "--spp 0", {"--spp", "integrator.spp"}},
        BadCase{"output_folder_missing", scene(kBox), "-o nowhere/out.exr", {"nowhere/out.exr", "folder"}},
        BadCase{"renders_black", scene(R"({"file": ")" + (kScenes / "box.vdb").string() + R"("})"), "",
                {"scene.json", "no emission", "no environment"}},
        BadCase{"environment_map_missing", scene(kBox, R"(, "environment": {"file": "sky.exr"})"), "",
                {"scene.json", "environment.file", "sky.exr", "not found"}},
        BadCase{"environment_map_directory", scene(kBox, R"(, "environment": {"file": "."})"), "",
                {"scene.json", "environment.file", "directory"}},
        BadCase{"environment_map_not_an_image", scene(kBox, R"(, "environment": {"file": "scene.json"})"), "",
                {"scene.json", "environment.file", "not a readable image"}},
        BadCase{"environment_radiance_and_file", scene(kBox, R"(, "environment": {"file": "sky.exr", "radiance": 1})"), "",
                {"scene.json", "environment", "exactly one of radiance, file"}},
        BadCase{"environment_negative_scale", scene(kBox, R"(, "environment": {"file": "sky.exr", "scale": -1})"), "",
                {"scene.json", "environment.scale"}},
        BadCase{"unknown_technique", scene(kBox, R"(, "integrator": {"technique": "bdpt"})"), "",
                {"scene.json", "integrator.technique", "bdpt"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(NegativeDensities, ClampedWithOneWarning) {
  fs::path dir = fs::temp_directory_path() / "ember_bad_input" / "negative";
  fs::remove_all(dir);
  fs::create_directories(dir);
  writeText(dir / "scene.json",
            scene(R"({"file": ")" + (kScenes / "negative.vdb").string() + R"(", "emission": {"grid": "emission"}})",
                  R"(, "integrator": {"spp": 2})"));
  CliResult r = runEmber("render scene.json -o out.exr --quiet --no-preview", dir);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  int warnings = 0;
  for (auto& l : r.errLines())
    if (l.find("warning") != std::string::npos) {
      ++warnings;
      EXPECT_NE(l.find("2 negative"), std::string::npos) << l;
      EXPECT_NE(l.find("-0.25"), std::string::npos) << l;
    }
  EXPECT_EQ(warnings, 1) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out.exr"));
}

}  // namespace
