// Adaptive sampling (issue 18, render/adaptive_sampling.h): `render --adaptive
// --target-error E` spends its samples on the tiles where they lower the
// error most per second. Against references: its estimate at the stop is
// honest (0.5x..2x of the true error), the mean of independent adaptive renders
// is within the target of the truth (its bias is below the target; a biased
// render is seen to fail the same check), an interrupted adaptive render
// resumes to the same image bit for bit, and mistakes are one-line errors.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "analysis/image_error.h"
#include "io/exr.h"
#include "io/film_state.h"
#include "support/accuracy_scene.h"
#include "support/cli_runner.h"
#include "support/exr_attributes.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

std::string scene(uint32_t size, double albedo, double emissionScale) { return accuracyScene(size, albedo, emissionScale); }

struct Stop {
  double estimated = 0, bound = 0, trueError = 0, meanSpp = 0, seconds = 0, planSpeedup = 0;
  uint32_t minSpp = 0, maxSpp = 0, refinements = 0;
  bool met = false, uniform = false, pilotSkipped = false;
  Image image;
};

Stop renderAdaptively(const fs::path& dir, const std::string& sceneFile, const std::string& args, double target,
                      const Image& reference, const std::string& name) {
  CliResult r = runEmber(fmt::format("render {} {} --adaptive --target-error {} -o {}.exr --stats-json {}.json --quiet --no-preview",
                                     sceneFile, args, target, name, name),
                         dir);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(slurp(dir / (name + ".json")));
  Stop s;
  s.met = j["target_met"].get<bool>();
  s.estimated = j["estimated_error"].get<double>();
  s.bound = j["estimated_error_bound"].get<double>();
  s.uniform = j["adaptive"]["uniform"].get<bool>();
  s.pilotSkipped = j["adaptive"]["pilot_skipped"].get<bool>() || j["adaptive"]["pilot_spp"].get<uint32_t>() == 0;
  s.planSpeedup = j["adaptive"]["plan_speedup"].get<double>();
  s.meanSpp = j["adaptive"]["mean_spp"].get<double>();
  s.minSpp = j["adaptive"]["min_spp"].get<uint32_t>();
  s.maxSpp = j["adaptive"]["max_spp"].get<uint32_t>();
  s.refinements = j["adaptive"]["refinements"].get<uint32_t>();
  s.seconds = j["seconds"].get<double>();
  s.image = readExr(dir / (name + ".exr"));
  s.trueError = relativeError(s.image, reference);
  return s;
}

void expectHonest(const Stop& s, double target, const std::string& what) {
  std::cerr << fmt::format("{}: {:.1f} spp (mean; {} to {}), {} stages after the first, plan speed-up {:.2f}{}{}, estimated {:.4g}, "
                           "true {:.4g} (ratio {:.2f})\n",
                           what, s.meanSpp, s.minSpp, s.maxSpp, s.refinements, s.planSpeedup, s.uniform ? " (uniform)" : "", s.pilotSkipped ? " (no pilot)" : "",
                           s.estimated, s.trueError, s.estimated / s.trueError);
  EXPECT_TRUE(s.met) << what;
  EXPECT_LE(s.estimated, s.bound) << what;
  EXPECT_LE(s.bound, target) << what;
  EXPECT_GE(s.minSpp, 16u) << what;
  // The noise is uneven, so should the samples be, unless the plan with its pilot would not beat one count for all.
  if (s.uniform) {
    if (!s.pilotSkipped) EXPECT_LT(s.planSpeedup, 1.0) << what;
    EXPECT_EQ(s.maxSpp, s.minSpp) << what;
  } else {
    EXPECT_GT(s.maxSpp, s.minSpp) << what;
  }
  const double ratio = s.estimated / s.trueError;
  EXPECT_GE(ratio, 0.5) << what << ": estimated " << s.estimated << ", true " << s.trueError;
  EXPECT_LE(ratio, 2.0) << what << ": estimated " << s.estimated << ", true " << s.trueError;
}

// The mean of images (equal weights).
Image meanOf(const std::vector<Image>& images) {
  Image m = images.front();
  for (size_t i = 1; i < images.size(); ++i)
    for (size_t p = 0; p < m.rgb.size(); ++p) m.rgb[p] += images[i].rgb[p];
  for (auto& c : m.rgb) c /= float(images.size());
  m.stdError.clear();
  return m;
}

}  // namespace

TEST(Adaptive, EstimateIsHonestForEstimatorsAndTechniques) {
  const fs::path dir = freshWorkDir("ember_adaptive", "honest");
  writeText(dir / "s.json", scene(32, 0.0, 0.006));
  ASSERT_EQ(runEmber("render s.json --spp 1 -o ref.exr --quiet --no-preview", dir).exitCode, 0);  // exact, noise-free
  const Image reference = readExr(dir / "ref.exr");
  for (auto [est, target] : {std::pair{"line", 0.02}, std::pair{"combined", 0.004}}) {
    const Stop s = renderAdaptively(dir, "s.json", fmt::format("--exact off --estimator {} --adaptive-tile 8", est), target,
                                    reference, est);
    expectHonest(s, target, est);
  }
  writeText(dir / "scatter.json", scene(16, 0.8, 0.006));
  ASSERT_EQ(runEmber("render scatter.json --technique fnee --spp 4096 --seed 99 -o scatter-ref.exr --quiet --no-preview", dir)
                .exitCode, 0);
  const Image scatterReference = readExr(dir / "scatter-ref.exr");
  for (const char* t : {"nee", "fnee"}) {
    const Stop s = renderAdaptively(dir, "scatter.json", fmt::format("--technique {} --adaptive-tile 4", t), 0.05,
                                    scatterReference, t);
    expectHonest(s, 0.05, t);
  }
  const auto attr = attributesOf(dir / "fnee.exr");
  EXPECT_EQ(attr.count("ember:adaptive_tile"), 1u);
  EXPECT_EQ(attr.count("ember:estimated_error"), 1u);
}

// The bias at the stop: the mean of K independent adaptive renders (seeds)
// against the exact image (or a long render's). Unbiased, its error is the
// single renders' over sqrt(K); what is left above that is bias, and it must
// be under the target. The same check on a render with 20% too much emission
// fails (it can fail). The scattering case takes several stages (asserted),
// so what depends on the samples (each stage's scale, one number for the
// film, as a uniform stop's count) is inside what is measured.
TEST(Adaptive, BiasAtTheStopIsBelowTheTarget) {
  const fs::path dir = freshWorkDir("ember_adaptive", "bias");
  writeText(dir / "s.json", scene(32, 0.0, 0.006));
  writeText(dir / "biased.json", scene(32, 0.0, 0.0072));
  writeText(dir / "scatter.json", scene(16, 0.8, 0.006));
  ASSERT_EQ(runEmber("render s.json --spp 1 -o ref.exr --quiet --no-preview", dir).exitCode, 0);
  ASSERT_EQ(runEmber("render scatter.json --technique fnee --spp 4096 --seed 99 -o scatter-ref.exr --quiet --no-preview", dir)
                .exitCode, 0);
  const Image exact = readExr(dir / "ref.exr"), scatterReference = readExr(dir / "scatter-ref.exr");
  const double target = 0.05;
  uint32_t replans = 0;
  auto biasOf = [&](const std::string& file, const std::string& args, const Image& reference, int renders,
                    const std::string& what) {
    std::vector<Image> images;
    for (int k = 0; k < renders; ++k) {
      const Stop s = renderAdaptively(dir, file, fmt::format("{} --seed {}", args, 100 + k), target, reference,
                                      fmt::format("{}{}", what, k));
      EXPECT_TRUE(s.met);
      replans += s.refinements;
      images.push_back(s.image);
    }
    const Image mean = meanOf(images);
    const double ofMean = relativeError(mean, reference);
    // The mean's noise, from the spread of the renders about it (in the norm's units).
    const double f = errorFloor(reference);
    double spread = 0;
    for (size_t p = 0; p < mean.rgb.size(); ++p) {
      const double y = std::max(errorLuminance(reference.rgb[p]), 0.0) + f, m = errorLuminance(mean.rgb[p]);
      for (const Image& i : images) spread += std::pow((errorLuminance(i.rgb[p]) - m) / y, 2.0);
    }
    const double noise = std::sqrt(spread / double(renders * (renders - 1)) / double(mean.rgb.size()));
    const double bias = std::sqrt(std::max(0.0, ofMean * ofMean - noise * noise));
    std::cerr << fmt::format("{}: mean of {} adaptive renders: error {:.4g}, of which noise {:.4g}: bias {:.4g} (target {})\n",
                             what, renders, ofMean, noise, bias, target);
    return std::pair{ofMean, bias};
  };
  const std::string point = "--exact off --estimator point --adaptive-tile 8";
  // The point estimator's 16-spp pilot overstates its error (a pixel of mostly
  // zero samples has no good denominator); the first stage's cap and the
  // stages after it bring its renders back near the target: 6 of them, 2 biased.
  const auto [error, bias] = biasOf("s.json", point, exact, 6, "unbiased");
  EXPECT_LT(error, target);
  EXPECT_LT(bias, target / 2);
  const auto [biasedError, biasedBias] = biasOf("biased.json", point, exact, 2, "biased");
  EXPECT_GT(biasedError, target);
  EXPECT_GT(biasedBias, target);
  replans = 0;
  const auto [scatterError, scatterBias] = biasOf("scatter.json", "--technique fnee --adaptive-tile 4", scatterReference, 8, "scatter");
  EXPECT_GE(replans, 4u) << "the scattering renders should take several stages";
  EXPECT_LT(scatterError, target);
  EXPECT_LT(scatterBias, target / 2);
}

// Stopped by --time in the middle of its plan and resumed, an adaptive render
// ends with the image and film of one uninterrupted run, bit for bit. A
// uniform render resumed with --adaptive goes on from its samples.
TEST(Adaptive, ResumeEndsWhereOneRunEnds) {
  const fs::path dir = freshWorkDir("ember_adaptive", "resume");
  writeText(dir / "s.json", scene(32, 0.5, 0.006));
  const std::string args = "--technique fnee --adaptive --target-error 0.04 --adaptive-tile 8 --quiet --no-preview";
  ASSERT_EQ(runEmber(fmt::format("render s.json {} -o whole.exr --stats-json whole.json", args), dir).exitCode, 0);
  const nlohmann::json whole = nlohmann::json::parse(slurp(dir / "whole.json"));
  // Cut halfway through the planned samples, after the pilot (a cut inside the pilot has nothing to resume).
  const double pilot = whole["adaptive"]["pilot_seconds"].get<double>(), seconds = whole["seconds"].get<double>();
  ASSERT_GT(seconds - pilot, 0.8) << "the render is too short to be cut";
  CliResult cut = runEmber(fmt::format("render s.json {} -o part.exr --time {:.2f} --stats-json part.json", args,
                                       pilot + (seconds - pilot) / 2), dir);
  ASSERT_EQ(cut.exitCode, 0) << cut.err;
  const FilmState part = readFilmState(dir / "part.exr.film");
  ASSERT_FALSE(part.adaptive.empty());
  double partSamples = 0;
  for (const auto& p : part.pixels) partSamples += p.samples;
  EXPECT_LT(partSamples / part.pixels.size(), whole["adaptive"]["mean_spp"].get<double>()) << "the cut render should hold fewer";
  CliResult resumed = runEmber(fmt::format("render s.json {} --resume part.exr --stats-json resumed.json", args), dir);
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  const FilmState a = readFilmState(dir / "whole.exr.film"), b = readFilmState(dir / "part.exr.film");
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(gpu::FilmPixel)), 0);
  EXPECT_EQ(a.adaptive.planned, b.adaptive.planned);
  const Image ia = readExr(dir / "whole.exr"), ib = readExr(dir / "part.exr");
  EXPECT_EQ(std::memcmp(ia.rgb.data(), ib.rgb.data(), ia.rgb.size() * sizeof(glm::vec3)), 0);

  // Uniform, then adaptive from there.
  ASSERT_EQ(runEmber("render s.json --technique fnee --spp 16 -o uniform.exr --quiet --no-preview", dir).exitCode, 0);
  CliResult on = runEmber(fmt::format("render s.json {} --resume uniform.exr --stats-json on.json", args), dir);
  ASSERT_EQ(on.exitCode, 0) << on.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "on.json"));
  EXPECT_TRUE(j["target_met"].get<bool>());
  EXPECT_GE(j["adaptive"]["min_spp"].get<uint32_t>(), 16u);
}

TEST(Adaptive, MistakesAreOneLineErrors) {
  const fs::path dir = freshWorkDir("ember_adaptive", "mistakes");
  writeText(dir / "s.json", scene(16, 0.0, 0.006));
  for (const char* args : {"--adaptive", "--adaptive --target-error 0.05 --adaptive-tile 2",
                           "--adaptive --target-error 0.05 --samples 0:16"}) {
    CliResult r = runEmber(fmt::format("render s.json --exact off {} -o x.exr --quiet", args), dir);
    EXPECT_EQ(r.exitCode, 1) << args;
    EXPECT_EQ(r.errLines().size(), 1u) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr")) << args;
  }
  ASSERT_EQ(runEmber("render s.json --exact off --adaptive --target-error 0.1 --adaptive-tile 4 -o a.exr --quiet --no-preview", dir)
                .exitCode, 0);
  // An adaptive film resumes adaptively only, in its own tiles, and is no shard to merge.
  for (const char* args : {"--exact off --resume a.exr --spp 64", "--exact off --resume a.exr --adaptive --target-error 0.05",
                           "--exact off --resume a.exr --target-error 0.05"}) {
    CliResult r = runEmber(fmt::format("render s.json {} --quiet", args), dir);
    EXPECT_EQ(r.exitCode, 1) << args;
    EXPECT_EQ(r.errLines().size(), 1u) << args << ": " << r.err;
    EXPECT_NE(r.err.find("adaptive"), std::string::npos) << args << ": " << r.err;
  }
  CliResult m = runEmber("merge a.exr -o m.exr --quiet", dir);
  EXPECT_EQ(m.exitCode, 1);
  EXPECT_EQ(m.errLines().size(), 1u) << m.err;
  EXPECT_NE(m.err.find("adaptive"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(dir / "m.exr"));
}
