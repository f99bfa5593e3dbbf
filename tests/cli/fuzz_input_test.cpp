// Fuzz-style bad input (issue: renders survive bad input). Generates many
// malformed inputs from one valid scene that uses every section: each leaf
// and object replaced by values of wrong types, huge, negative and non-finite-
// looking numbers and unknown strings; keys deleted; unknown keys added; the
// JSON text truncated; volume and environment paths pointing at missing files,
// directories, empty files and files of the other kind; the VDB and the EXR
// truncated and with bytes overwritten. Each input runs `ember info` (it loads
// the scene, the volume and the environment as `render` does) under a 60 s
// timeout. An outcome is clean when it exits 0, or exits 1 with exactly one
// "ember: error:" line that names the scene or the file at fault. Crashes
// (signals), hangs (timeout), other exit codes and messy messages fail. The
// counts are printed and recorded in docs/reliability.md.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "io/exr.h"
#include "support/cli_runner.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

fs::path workDir(const std::string& name) { return freshWorkDir("ember_fuzz_test", name); }

struct Tally {
  int tried = 0, accepted = 0, refused = 0;
  std::vector<std::string> failures;
  void print(const char* what) const {
    std::cout << fmt::format("[ fuzz     ] {}: {} inputs, {} accepted, {} refused cleanly, {} failed\n", what, tried, accepted,
                             refused, failures.size());
  }
};

// Runs `ember info` on `scene`; `culprits` are the file names a clean error may name.
void check(const fs::path& dir, const fs::path& scene, const std::vector<std::string>& culprits, const std::string& what,
           Tally& t) {
  ++t.tried;
  CliResult r = runEmber(fmt::format("info '{}'", scene.string()), dir, "EMBER_VALIDATION=0 timeout -s KILL 60");
  if (r.exitCode == 0) {
    ++t.accepted;
    return;
  }
  std::vector<std::string> lines = r.errLines();
  bool named = false;
  if (lines.size() == 1)
    for (const std::string& c : culprits) named = named || lines[0].find(c) != std::string::npos;
  if (r.exitCode == 1 && lines.size() == 1 && lines[0].rfind("ember: error: ", 0) == 0 && named) {
    ++t.refused;
    return;
  }
  t.failures.push_back(fmt::format("{}: exit {}, stderr: {}", what, r.exitCode, r.err.substr(0, 400)));
}

// A 16x8 lat-long sky (bright top row) for the environment map.
void writeSky(const fs::path& p) {
  Image img;
  img.width = 16;
  img.height = 8;
  img.rgb.assign(16 * 8, glm::vec3(0.2f));
  for (uint32_t x = 0; x < 16; ++x) img.at(x, 0) = glm::vec3(4.0f);
  writeExr(p, img, {}, false);
}

// A valid scene with every section; file paths absolute.
json baseScene(const fs::path& vdb, const fs::path& sky) {
  return json::parse(fmt::format(R"({{
    "camera": {{"position": [0.0, 0.3, 3.3], "look_at": [0.0, 0.0, 0.0], "up": [0, 1, 0], "fov_deg": 35,
                "projection": "perspective", "ortho_height": 2}},
    "film": {{"width": 32, "height": 24, "jitter": true}},
    "volume": {{"file": "{}", "density_grid": "density", "sigma_t_scale": 1.5, "albedo": [0.5, 0.6, 0.7], "phase_g": 0.2,
                "emission": {{"temperature_grid": "temperature", "reference_kelvin": 1500, "scale": 0.01,
                              "temperature_scale": 1, "temperature_offset": 0}},
                "filter": "trilinear", "storage": "u16",
                "transform": {{"scale": 1.0, "rotate_deg": [0, 10, 0], "translate": [0, 0, 0]}}}},
    "environment": {{"file": "{}", "scale": [1, 1, 1], "rotate_deg": [0, 90, 0]}},
    "integrator": {{"estimator": "combined", "combined_weight": "residual", "technique": "fnee", "max_depth": 16,
                    "spp": 64, "seed": 1, "exact": true}}
  }})", vdb.string(), sky.string()));
}

const json kWrongValues[] = {nullptr, true, "bogus", -1, 0, 3.5, 1e308, -1e308, 1e39, 4294967296.0,
                             json::array(), json::array({"a", "b", "c"}), json::object({{"x", 1}})};

// A small explosion VDB (density and temperature grids) so that accepted inputs load fast.
fs::path smallVdb(const fs::path& dir) {
  fs::path p = dir / "small.vdb";
  CliResult r = runEmber(fmt::format("mkvol explosion '{}' --res 24", p.string()), dir);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return p;
}

}  // namespace

// Four shards, so that ctest runs them in parallel with the rest.
class FuzzScenes : public ::testing::TestWithParam<int> {};

TEST_P(FuzzScenes, MalformedValuesFailCleanly) {
  const int shard = GetParam(), shards = 4;
  fs::path dir = workDir(fmt::format("scenes{}", shard));
  const fs::path vdb = smallVdb(dir), sky = dir / "sky.exr";
  writeSky(sky);
  const json base = baseScene(vdb, sky);
  const std::vector<std::string> culprits = {"scene.json"};
  Tally t;
  int n = 0;
  auto run = [&](const json& j, const std::string& what) {
    fs::path scene = dir / fmt::format("{:04d}", n++) / "scene.json";
    fs::create_directories(scene.parent_path());
    writeText(scene, j.dump(2));
    check(scene.parent_path(), scene, culprits, what, t);
  };
  run(base, "the valid base scene");
  ASSERT_EQ(t.accepted, 1) << t.failures[0];
  // Every leaf and every object replaced by wrong values, then deleted.
  json flat = base.flatten();
  std::vector<std::string> pointers;
  for (auto& [p, v] : flat.items())  // of an array, its first element only
    if (p.find_first_of("123456789", p.find_last_of('/')) == std::string::npos) pointers.push_back(p);
  for (auto& [k, v] : base.items()) pointers.push_back("/" + k);
  for (auto& [k, v] : base.items())
    if (v.is_object())
      for (auto& [k2, v2] : v.items())
        if (v2.is_object() || v2.is_array()) pointers.push_back("/" + k + "/" + k2);
  for (size_t i = 0; i < pointers.size(); ++i) {
    if (int(i % shards) != shard) continue;
    const std::string& p = pointers[i];
    for (const json& w : kWrongValues) {
      json j = base;
      j[json::json_pointer(p)] = w;
      run(j, fmt::format("{} = {}", p, w.dump()));
    }
    json j = base;
    json::json_pointer ptr(p);
    if (j.contains(ptr.parent_pointer()) && j[ptr.parent_pointer()].is_object()) {
      j[ptr.parent_pointer()].erase(ptr.back());
      run(j, fmt::format("{} deleted", p));
    }
  }
  // Unknown keys in every object; the whole file of the wrong type (shard 0).
  std::vector<const char*> objects = {"", "/camera", "/film", "/volume", "/volume/emission", "/environment", "/integrator"};
  if (shard != 0) objects.clear();
  for (const char* p : objects) {
    json j = base;
    j[json::json_pointer(p)]["colour_temprature"] = 1;
    run(j, fmt::format("unknown key in '{}'", p));
  }
  if (shard == 0)
    for (const json& w : kWrongValues) run(w, fmt::format("the whole scene = {}", w.dump()));
  t.print(fmt::format("scene values, shard {} of {}", shard + 1, shards).c_str());
  EXPECT_EQ(t.failures.size(), 0u) << [&] {
    std::string s;
    for (size_t i = 0; i < std::min<size_t>(t.failures.size(), 12); ++i) s += t.failures[i] + "\n";
    return s;
  }();
  EXPECT_GT(t.refused, 100);
}

INSTANTIATE_TEST_SUITE_P(Shards, FuzzScenes, ::testing::Range(0, 4));

TEST(Fuzz, TruncatedAndGarbledSceneTextFailsCleanly) {
  fs::path dir = workDir("text");
  const fs::path sky = dir / "sky.exr";
  writeSky(sky);
  const std::string text = baseScene(smallVdb(dir), sky).dump(2);
  Tally t;
  std::mt19937 rng(5);
  int n = 0;
  auto run = [&](const std::string& s, const std::string& what) {
    fs::path scene = dir / fmt::format("{:04d}", n++) / "scene.json";
    fs::create_directories(scene.parent_path());
    writeText(scene, s);
    check(scene.parent_path(), scene, {"scene.json"}, what, t);
  };
  for (size_t cut = 0; cut < text.size(); cut += text.size() / 40 + 1) run(text.substr(0, cut), fmt::format("cut at {}", cut));
  for (int k = 0; k < 40; ++k) {
    std::string s = text;
    for (int b = 0; b < 3; ++b) s[rng() % s.size()] = char(rng() % 256);
    run(s, fmt::format("3 random bytes, try {}", k));
  }
  run(std::string("\xEF\xBB\xBF") + text, "UTF-8 byte-order mark");
  run(std::string(1 << 20, '['), "1 MiB of '['");
  t.print("scene text");
  EXPECT_EQ(t.failures.size(), 0u) << (t.failures.empty() ? "" : t.failures[0]);
}

TEST(Fuzz, MissingAndCorruptVolumeAndEnvironmentFilesFailCleanly) {
  fs::path dir = workDir("files");
  const fs::path goodVdb = smallVdb(dir), sky = dir / "sky.exr";
  writeSky(sky);
  const std::string vdbBytes = slurp(goodVdb), exrBytes = slurp(sky);
  std::mt19937 rng(7);
  Tally t;
  int n = 0;
  // A scene whose volume (or environment) file holds `bytes` (or is `path` itself when bytes is empty).
  auto run = [&](const std::string& field, const std::string& bytes, const fs::path& path, const std::string& what) {
    fs::path d = dir / fmt::format("{:04d}", n++);
    fs::create_directories(d);
    fs::path file = path.empty() ? d / (field == "volume" ? "bad.vdb" : "bad.exr") : path;
    if (path.empty()) {
      std::ofstream f(file, std::ios::binary);
      f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    json j = baseScene(goodVdb, sky);
    j[field]["file"] = file.string();
    writeText(d / "scene.json", j.dump(2));
    check(d, d / "scene.json", {"scene.json", file.filename().string()}, what, t);
  };
  for (const std::string field : {"volume", "environment"}) {
    const std::string& good = field == "volume" ? vdbBytes : exrBytes;
    run(field, "", dir / "does-not-exist", field + ": missing file");
    run(field, "", dir, field + ": a directory");
    run(field, "", "/dev/null", field + ": /dev/null");
    run(field, std::string(), fs::path(), field + ": empty file");
    run(field, field == "volume" ? exrBytes : vdbBytes, fs::path(), field + ": a file of the other kind");
    run(field, "not a file format at all\n", fs::path(), field + ": text");
    for (double frac : {0.001, 0.01, 0.1, 0.3, 0.5, 0.9, 0.999})
      run(field, good.substr(0, size_t(frac * double(good.size()))), fs::path(), fmt::format("{}: truncated to {}", field, frac));
    for (int k = 0; k < 12; ++k) {
      std::string s = good;
      // Overwrite a run of bytes: headers (first 1%) half of the time, data otherwise.
      size_t span = k % 2 ? s.size() / 100 + 1 : s.size();
      size_t at = rng() % span, len = 1 + rng() % 64;
      for (size_t i = at; i < std::min(s.size(), at + len); ++i) s[i] = char(rng() % 256);
      run(field, s, fs::path(), fmt::format("{}: {} bytes overwritten at {}", field, len, at));
    }
  }
  t.print("volume and environment files");
  EXPECT_EQ(t.failures.size(), 0u) << [&] {
    std::string s;
    for (size_t i = 0; i < std::min<size_t>(t.failures.size(), 12); ++i) s += t.failures[i] + "\n";
    return s;
  }();
}
