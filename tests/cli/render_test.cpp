// End-to-end: the default scene rendered by the CLI against a stored
// reference, output metadata, preview, stats, and `compare` / `info`.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "analysis/image_metrics.h"
#include "io/exr.h"
#include "render/render_identity.h"
#include "support/cli_runner.h"
#include "support/exr_attributes.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;
const fs::path kData = EMBER_TEST_DATA;

fs::path workDir(const std::string& name) { return freshWorkDir("ember_render_test", name); }

// `ember render` of the default scene (test copy) with extra arguments, run in `dir`.
CliResult renderDefaultScene(const std::string& args, const fs::path& dir) {
  return runEmber("render '" + (kScenes / "explosion.json").string() + "' " + args, dir);
}

}  // namespace

// Regenerate the reference with scripts/make-test-reference.sh (a deliberate
// commit that says why). Per-pixel z-test: the low-spp render's standard error
// is predicted from the reference's per-sample spread (16384 samples per pixel
// see the rare bright samples that 256 miss: blackbody emission at the cold
// silhouette is heavy-tailed over the pixel footprint), combined with the
// reference's own. At |z| > 4.5 per channel a correct render fails about 2e-5
// of its pixels; the test passes when at least 99.75% pass (Mitsuba's criterion).
TEST(DefaultScene, MatchesStoredReference) {
  fs::path dir = workDir("reference");
  CliResult r = renderDefaultScene("-o low.exr --width 64 --height 64 --spp 256 --seed 77 --error-channels --quiet --estimator line "
                             "--stats-json stats.json",
                         dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::map<std::string, std::string> attr;
  Image low = readExr(dir / "low.exr", &attr);
  std::map<std::string, std::string> refAttr;
  Image ref = readExr(kData / "explosion_64.exr", &refAttr);
  double spread = std::sqrt(std::stod(refAttr["ember:spp"]) / std::stod(attr["ember:spp"]));
  for (size_t i = 0; i < low.stdError.size(); ++i) low.stdError[i] = ref.stdError[i] * float(spread);
  double fail = zTestFailFraction(low, ref, 4.5);
  ImageMetrics m = compareImages(low, ref);
  EXPECT_LE(fail, 0.0025) << "relMSE " << m.relMse << ", means " << m.meanA << " vs " << m.meanB;
  EXPECT_GT(m.meanB, 0.0);

  EXPECT_EQ(attr["ember:spp"], "256");
  EXPECT_EQ(attr["ember:integrator.estimator"], "line");  // the reference's estimator: its spread predicts ours
  EXPECT_EQ(attr.count("ember:integrator.technique"), 0u);  // no scattering: the technique changes no sample
  EXPECT_EQ(attr["ember:integrator.seed"], "77");
  EXPECT_NE(attr["ember:scene"].find("explosion.json"), std::string::npos);
  EXPECT_GT(std::stod(attr["ember:seconds"]), 0.0);
  EXPECT_TRUE(fs::exists(dir / "low.exr.png"));
  auto stats = nlohmann::json::parse(slurp(dir / "stats.json"));
  EXPECT_EQ(stats["spp"], 256);
  EXPECT_GT(stats["samples_per_second"].get<double>(), 0.0);
  EXPECT_FALSE(stats["device"].get<std::string>().empty());
  EXPECT_EQ(stats["cut_walks"], 0);
  EXPECT_EQ(stats["non_finite_samples"], 0);
  EXPECT_GT(stats["largest_sample"].get<double>(), 0.0);
}

// The default estimator (combined, residual form) against the line-estimator
// reference: different estimators, one expectation, each with its own standard
// errors. At the cold silhouette the samples are heavy-tailed (a rare ray
// through a warmer voxel), so standard errors estimated from few samples
// undershoot: measured fail fractions 0.61% at 256 spp, 0.10% at 1024, 0.02%
// at 4096 (falling with spp: tails, not bias). The GPU tests check every
// estimator against exact values.
// The default scene does not scatter, so by default it is integrated exactly:
// only pixel jitter is left, and the image must agree with the stochastic
// line-estimator reference within their standard errors.
TEST(DefaultScene, ExactIntegrationAgreesWithLineReference) {
  fs::path dir = workDir("exact");
  CliResult r = renderDefaultScene("-o exact.exr --width 64 --height 64 --spp 256 --seed 5 --error-channels --quiet --no-preview",
                                   dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::map<std::string, std::string> attr;
  Image exact = readExr(dir / "exact.exr", &attr);
  EXPECT_EQ(attr["ember:integrator.estimator"], "exact");
  EXPECT_LE(zTestFailFraction(exact, readExr(kData / "explosion_64.exr"), 4.5), 0.0025);
}

TEST(DefaultScene, DefaultEstimatorAgreesWithLineReference) {
  fs::path dir = workDir("agree");
  CliResult r = renderDefaultScene("-o combined.exr --width 64 --height 64 --spp 1024 --seed 5 --error-channels --quiet --no-preview "
                                   "--exact off",
                         dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::map<std::string, std::string> attr;
  Image combined = readExr(dir / "combined.exr", &attr);
  EXPECT_EQ(attr["ember:integrator.estimator"], "combined");
  EXPECT_EQ(attr["ember:integrator.combined_weight"], "residual");
  EXPECT_LE(zTestFailFraction(combined, readExr(kData / "explosion_64.exr"), 4.5), 0.0025);
}

// The roofline benchmark runs every bare kernel and the renderer on the scene's
// grid (tiny sizes: this checks that it works, not how fast).
TEST(Bench, ReportsEveryKernelAndTheRenderer) {
  CliResult r = runEmber("bench '" + (kScenes / "explosion.json").string() +
                             "' --lanes 256 --ops 16 --repeats 1 --width 8 --height 8 --spp 1",
                         workDir("bench"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* m : {"brick DDA:", "trilinear 4-channel, bricks:", "trilinear sigma_t, bricks:", "trilinear 4-channel, dense array:",
                        "trilinear sigma_t, dense array:", "delta tracking (no emission):", "renderer (exact, 8x8, 1 spp)",
                        "of the 4-channel lookup rate"})
    EXPECT_NE(r.out.find(m), std::string::npos) << m << " in " << r.out;
}

// --profile times every pass on the device: a scattering nee render lists its
// passes, each with a positive time, and they add up to no more than the render.
TEST(Render, ProfileTimesEveryPass) {
  fs::path dir = workDir("profile");
  writeText(dir / "s.json", "{\"volume\": {\"file\": \"" + (kScenes / "explosion.vdb").string() +
                                "\", \"albedo\": 0.5}, \"environment\": {\"radiance\": 1},"
                                " \"integrator\": {\"technique\": \"nee\", \"max_depth\": 4}}");
  CliResult r = runEmber("render s.json -o s.exr --width 16 --height 16 --spp 2 --quiet --no-preview --profile --stats-json st.json", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("ember: profile:"), std::string::npos) << r.err;
  auto stats = nlohmann::json::parse(slurp(dir / "st.json"));
  double sum = 0;
  for (const char* pass : {"generate_camera_rays", "track_segments", "integrate_next_events", "scatter", "compact_paths", "accumulate_film"}) {
    ASSERT_TRUE(stats["pass_seconds"].contains(pass)) << pass << " in " << stats.dump();
    EXPECT_GT(stats["pass_seconds"][pass].get<double>(), 0.0) << pass;
  }
  for (auto& [name, seconds] : stats["pass_seconds"].items()) sum += seconds.get<double>();
  EXPECT_LE(sum, stats["seconds"].get<double>());
}

TEST(Compare, ReportsMetricsAndGatesOnRelMse) {
  fs::path dir = workDir("compare");
  const fs::path ref = kData / "explosion_64.exr";
  CliResult same = runEmber("compare '" + ref.string() + "' '" + ref.string() + "' --max-relmse 0", dir);
  EXPECT_EQ(same.exitCode, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("RMSE 0"), std::string::npos) << same.out;
  CliResult r = renderDefaultScene("-o noisy.exr --width 64 --height 64 --spp 1 --quiet --no-preview",
                         dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  CliResult diff = runEmber("compare noisy.exr '" + ref.string() + "' --max-relmse 1e-9", dir);
  EXPECT_EQ(diff.exitCode, 1) << diff.out << diff.err;
  EXPECT_NE(diff.out.find("relMSE"), std::string::npos);
  CliResult size = runEmber("compare noisy.exr '" + (kData / "does_not_exist.exr").string() + "'", dir);
  EXPECT_NE(size.exitCode, 0);
  EXPECT_NE(size.err.find("does_not_exist.exr"), std::string::npos) << size.err;
}

TEST(Info, DescribesGridsBricksAndEffects) {
  CliResult r = runEmber("info '" + (kScenes / "explosion.json").string() + "'", workDir("info"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* s : {"device:", "grid \"density\"", "grid \"temperature\"", "bricks:", "with voxels", "empty",
                        "ratio", "max quantisation error", "emission: on", "scattering: off - albedo is 0",
                        "exact integration: on", "environment: off", "chromatic albedo: off"})
    EXPECT_NE(r.out.find(s), std::string::npos) << "missing '" << s << "' in:\n" << r.out;
}

// A scattering scene with nee is told that nee has infinite variance inside
// emitting medium; emission where sigma_t = 0 is listed.
TEST(Info, WarnsAboutNeeInsideEmittersAndListsVacuumEmission) {
  fs::path dir = workDir("info-nee");
  writeText(dir / "nee.json", "{\"volume\": {\"file\": \"" + (kScenes / "explosion.vdb").string() +
                                  "\", \"albedo\": 0.8, \"emission\": {\"temperature_grid\": \"temperature\", "
                                  "\"temperature_offset\": 300, \"scale\": 0.01, \"weighting\": \"none\"}},"
                                  " \"integrator\": {\"technique\": \"nee\"}}");
  CliResult r = runEmber("info nee.json", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* s : {"infinite variance", "use fnee", "emission where sigma_t = 0: on"})
    EXPECT_NE(r.out.find(s), std::string::npos) << "missing '" << s << "' in:\n" << r.out;
}

TEST(Render, KeepsThePreviousImageWhenItCannotStart) {
  fs::path dir = workDir("keep");
  CliResult ok = renderDefaultScene("-o img.exr --width 16 --height 16 --spp 2 --quiet", dir);
  ASSERT_EQ(ok.exitCode, 0) << ok.err;
  auto before = fs::file_size(dir / "img.exr");
  CliResult bad = renderDefaultScene("-o img.exr --spp 0 --quiet", dir);
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_EQ(fs::file_size(dir / "img.exr"), before);
}

TEST(Render, TimeLimitStopsEarlyWithTrueSppInMetadata) {
  fs::path dir = workDir("time");
  CliResult r = renderDefaultScene("-o t.exr --width 32 --height 32 --spp 1000000 --time 1.5 --quiet --no-preview --stats-json s.json",
                         dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  int spp = std::stoi(attributesOf(dir / "t.exr")["ember:spp"]);
  EXPECT_GT(spp, 0);
  EXPECT_LT(spp, 1000000);
  auto stats = nlohmann::json::parse(slurp(dir / "s.json"));
  EXPECT_EQ(stats["spp"].get<int>(), spp);
  EXPECT_LT(stats["seconds"].get<double>(), 10.0);
}

TEST(Render, InterruptWritesTheAccumulatedImage) {
  fs::path dir = workDir("interrupt");
  // Start a long render, interrupt it after 3 s, and collect its exit code.
  std::string cmd = "cd '" + dir.string() + "' && ( '" + EMBER_BINARY + "' render '" +
                    (kScenes / "explosion.json").string() +
                    "' -o i.exr --width 32 --height 32 --spp 10000000 --quiet --no-preview 2>err.txt & pid=$!; sleep 3; "
                    "kill -INT $pid; wait $pid; echo $? > code.txt )";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(std::stoi(slurp(dir / "code.txt")), 130) << slurp(dir / "err.txt");
  int spp = std::stoi(attributesOf(dir / "i.exr")["ember:spp"]);
  EXPECT_GT(spp, 0);
  EXPECT_LT(spp, 10000000);
  EXPECT_NE(slurp(dir / "err.txt").find("interrupted"), std::string::npos);
}

// The on-disk pipeline cache: written after a render, and a corrupt cache file
// is ignored rather than failing the next render.
TEST(Render, PipelineCacheIsWrittenAndSurvivesCorruption) {
  fs::path dir = workDir("pipeline_cache");
  const std::string env = "EMBER_PIPELINE_CACHE_DIR='" + (dir / "cache").string() + "'";
  CliResult first = runEmber("render '" + (kScenes / "explosion.json").string() + "' -o a.exr --width 8 --height 8 --spp 1 --quiet",
                             dir, env);
  ASSERT_EQ(first.exitCode, 0) << first.err;
  std::vector<fs::path> files;
  for (auto& e : fs::directory_iterator(dir / "cache")) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].extension(), ".bin");
  writeText(files[0], "not a pipeline cache");
  CliResult second = runEmber("render '" + (kScenes / "explosion.json").string() + "' -o b.exr --width 8 --height 8 --spp 1 --quiet",
                              dir, env);
  EXPECT_EQ(second.exitCode, 0) << second.err;
}

// --resume: a render continued from its film state equals one uninterrupted
// run with the same seed, bit for bit; other settings are refused.
TEST(Render, ResumedRenderEqualsAnUninterruptedOne) {
  fs::path dir = workDir("resume");
  const std::string scene =
      fmt::format("'{}' --width 12 --height 10 --exact off --quiet --no-preview ", (kScenes / "explosion.json").string());
  ASSERT_EQ(runEmber("render " + scene + "-o a.exr --spp 3", dir).exitCode, 0);
  EXPECT_TRUE(fs::exists(dir / "a.exr.film"));
  CliResult resumed = runEmber("render " + scene + "--resume a.exr --spp 7", dir);
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  ASSERT_EQ(runEmber("render " + scene + "-o b.exr --spp 7", dir).exitCode, 0);
  EXPECT_EQ(attributesOf(dir / "a.exr")["ember:spp"], "7");
  Image a = readExr(dir / "a.exr"), b = readExr(dir / "b.exr");
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  for (size_t i = 0; i < a.rgb.size(); ++i) ASSERT_EQ(a.rgb[i], b.rgb[i]) << "pixel " << i;
  CliResult other = runEmber("render " + scene + "--resume a.exr --spp 9 --seed 4", dir);
  EXPECT_NE(other.exitCode, 0);
  EXPECT_NE(other.err.find("--resume a.exr"), std::string::npos) << other.err;
  CliResult missing = runEmber("render " + scene + "--resume nothing.exr --spp 9", dir);
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.err.find("nothing.exr.film"), std::string::npos) << missing.err;
}

// --resume --spp at, below and above the saved count (issue 12): below is
// refused and changes nothing, at it renders nothing, above continues; the
// sums and the count never disagree, so resume-then-resume still equals an
// uninterrupted render bit for bit.
TEST(Render, ResumeBelowTheSavedSppIsRefused) {
  fs::path dir = workDir("resume-spp");
  const std::string scene =
      fmt::format("'{}' --width 12 --height 10 --exact off --quiet --no-preview ", (kScenes / "explosion.json").string());
  ASSERT_EQ(runEmber("render " + scene + "-o a.exr --spp 8", dir).exitCode, 0);
  const std::string before = slurp(dir / "a.exr.film");
  CliResult below = runEmber("render " + scene + "--resume a.exr --spp 4", dir);
  EXPECT_NE(below.exitCode, 0);
  EXPECT_NE(below.err.find("holds 8 spp"), std::string::npos) << below.err;
  EXPECT_EQ(std::count(below.err.begin(), below.err.end(), '\n'), 1) << below.err;
  EXPECT_EQ(slurp(dir / "a.exr.film"), before);
  CliResult same = runEmber("render " + scene + "--resume a.exr --spp 8", dir);
  EXPECT_EQ(same.exitCode, 0) << same.err;
  EXPECT_EQ(slurp(dir / "a.exr.film"), before);
  ASSERT_EQ(runEmber("render " + scene + "--resume a.exr --spp 10", dir).exitCode, 0);
  ASSERT_EQ(runEmber("render " + scene + "--resume a.exr --spp 12", dir).exitCode, 0);
  ASSERT_EQ(runEmber("render " + scene + "-o b.exr --spp 12", dir).exitCode, 0);
  EXPECT_EQ(attributesOf(dir / "a.exr")["ember:spp"], "12");
  Image a = readExr(dir / "a.exr"), b = readExr(dir / "b.exr");
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  for (size_t i = 0; i < a.rgb.size(); ++i) ASSERT_EQ(a.rgb[i], b.rgb[i]) << "pixel " << i;
}

// --resume refuses another render (issue 12): an edited scene (each class of
// key), a changed VDB, a changed environment map or another film format, each
// with one line that names what differs; nothing is written.
TEST(Render, ResumeRefusesAnotherRender) {
  fs::path dir = workDir("resume-identity");
  ASSERT_EQ(runEmber("mkvol box v.vdb --size 8 --density 2 --emission 1", dir).exitCode, 0);
  Image map;
  map.width = 8;
  map.height = 4;
  map.rgb.assign(32, glm::vec3(0.5f));
  writeExr(dir / "m.exr", map, {}, false);
  const nlohmann::json base = nlohmann::json::parse(R"({
    "camera": {"position": [0.3, 0.2, 2.0], "look_at": [0.25, 0.25, 0.25], "fov_deg": 40},
    "film": {"width": 8, "height": 6},
    "volume": {"file": "v.vdb", "emission": {"grid": "emission", "scale": 1.0}, "albedo": [0.5, 0.5, 0.5]},
    "environment": {"file": "m.exr", "scale": 1.0},
    "integrator": {"technique": "pt", "max_depth": 3, "seed": 1}
  })");
  writeText(dir / "s.json", base.dump());
  const std::string args = " --quiet --no-preview";
  ASSERT_EQ(runEmber("render s.json -o a.exr --spp 2" + args, dir).exitCode, 0);
  std::string film = slurp(dir / "a.exr.film");
  auto refused = [&](const std::string& what, const std::string& key) {
    CliResult r = runEmber("render e.json --resume a.exr --spp 4" + args, dir);
    EXPECT_EQ(r.exitCode, 1) << what;
    EXPECT_EQ(r.errLines().size(), 1u) << what << ": " << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << what << ": " << r.err;
    EXPECT_NE(r.err.find("a.exr"), std::string::npos) << what << ": " << r.err;
    EXPECT_EQ(slurp(dir / "a.exr.film"), film) << what << ": the film must stay as it was";
  };
  const std::vector<std::tuple<std::string, std::string, std::string>> edits = {
      {"camera", "/camera/fov_deg", "camera.fov_deg"},
      {"volume", "/volume/sigma_t_scale", "volume.sigma_t_scale"},
      {"emission", "/volume/emission/scale", "volume.emission.scale"},
      {"integrator", "/integrator/seed", "integrator.seed"},
      {"environment", "/environment/scale", "environment.scale"},
  };
  for (auto& [what, pointer, key] : edits) {
    nlohmann::json edited = base;
    edited[nlohmann::json::json_pointer(pointer)] = 3;
    writeText(dir / "e.json", edited.dump());
    refused(what, key);
  }
  writeText(dir / "e.json", base.dump());
  ASSERT_EQ(runEmber("render e.json --resume a.exr --spp 3" + args, dir).exitCode, 0) << "the same scene resumes";
  ASSERT_EQ(runEmber("render s.json -o a.exr --spp 2" + args, dir).exitCode, 0);  // back to 2 spp
  film = slurp(dir / "a.exr.film");  // the same samples; its rendering time differs

  fs::copy_file(dir / "v.vdb", dir / "v-saved.vdb");
  ASSERT_EQ(runEmber("mkvol box v.vdb --size 8 --density 2.5 --emission 1", dir).exitCode, 0);
  refused("changed VDB", "volume.content");
  fs::rename(dir / "v-saved.vdb", dir / "v.vdb");

  map.rgb[5] = glm::vec3(2.0f);
  writeExr(dir / "m.exr", map, {}, false);
  refused("changed map", "environment.content");
  map.rgb[5] = glm::vec3(0.5f);
  writeExr(dir / "m.exr", map, {}, false);

  // A film of another format version: the same bytes with the version edited.
  const std::string version = fmt::format("film_format={}\n", kFilmFormatVersion);
  std::string other = film;
  const size_t at = other.find(version);
  ASSERT_NE(at, std::string::npos);
  other[at + version.size() - 2] = char(other[at + version.size() - 2] + 1);  // the next format (one digit)
  writeText(dir / "a.exr.film", other);
  CliResult r = runEmber("render e.json --resume a.exr --spp 4" + args, dir);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find(fmt::format("film format {}", kFilmFormatVersion + 1)), std::string::npos) << r.err;
}

// A film the machine's memory cannot hold is refused before anything is
// allocated, with one line stating the figures, and nothing is written. The
// limit is a cgroup's (v1 memory controller), as a container or a farm job sets it.
TEST(Render, FilmAboveTheMemoryLimitIsRefused) {
  const fs::path root = "/sys/fs/cgroup/memory";
  const fs::path group = root / fmt::format("ember-test-{}", ::getpid());
  std::error_code ec;
  if (!fs::create_directory(group, ec) || ec) GTEST_SKIP() << "no writable cgroup v1 memory controller at " << root;
  writeText(group / "memory.limit_in_bytes", std::to_string(1536ull << 20));  // 1.5 GiB
  fs::path dir = workDir("memory-limit");
  const std::string scene = (kScenes / "explosion.json").string();
  // The shell joins the cgroup, then becomes ember.
  const std::string cmd = fmt::format("cd '{}' && sh -c 'echo $$ > {}/cgroup.procs && exec {} render {} -o big.exr --width 7680 "
                                      "--height 4320 --spp 1 --quiet' > out.txt 2> err.txt",
                                      dir.string(), group.string(), EMBER_BINARY, scene);
  const int status = std::system(cmd.c_str());
  const std::string err = slurp(dir / "err.txt");
  fs::remove(group, ec);
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("7680x4320 film needs"), std::string::npos) << err;
  EXPECT_NE(err.find("1.50 GiB"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "big.exr"));
  // A film that fits the limit renders under it.
  ASSERT_TRUE(fs::create_directory(group, ec)) << ec.message();
  writeText(group / "memory.limit_in_bytes", std::to_string(1536ull << 20));
  const std::string ok = fmt::format("cd '{}' && sh -c 'echo $$ > {}/cgroup.procs && exec {} render {} -o hd.exr --width 640 "
                                     "--height 360 --spp 1 --quiet --no-preview' > out.txt 2> err.txt",
                                     dir.string(), group.string(), EMBER_BINARY, scene);
  const int okStatus = std::system(ok.c_str());
  fs::remove(group, ec);
  EXPECT_EQ(WEXITSTATUS(okStatus), 0) << slurp(dir / "err.txt");
  EXPECT_TRUE(fs::exists(dir / "hd.exr"));
}
