// `ember converge` on a tiny scene: the CSV's error falls with spp at the Monte
// Carlo rate (log RMSE against log spp has slope in [-0.7, -0.3]), the summary
// and the plots exist, and the PNGs are valid images.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/convergence.h"
#include "support/cli_runner.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;

std::vector<std::map<std::string, std::string>> readCsv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    size_t i = 0;
    for (std::string v; std::getline(ls, v, ',') && i < header.size(); ++i) row[header[i]] = v;
    rows.push_back(row);
  }
  return rows;
}

void expectValidPng(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  std::ifstream f(p, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
  auto in = OIIO::ImageInput::open(p.string());
  ASSERT_TRUE(in) << p;
  EXPECT_GT(in->spec().width, 100);
  EXPECT_GT(in->spec().height, 100);
}

}  // namespace

TEST(Converge, ErrorFallsAtTheMonteCarloRateAndPlotsAreWritten) {
  fs::path dir = fs::temp_directory_path() / "ember_converge_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = fmt::format("'{}'", (kScenes / "explosion.json").string());
  // The point estimator is cheap and noisy; the reference has 64x the runs' last spp.
  CliResult ref = runEmber("render " + scene + " -o ref.exr --width 8 --height 8 --spp 65536 --estimator point --seed 99 "
                           "--quiet --no-preview", dir);
  ASSERT_EQ(ref.exitCode, 0) << ref.err;
  CliResult r = runEmber("converge " + scene + " --reference ref.exr --width 8 --height 8 --estimators point "
                         "--budget 1 --repeats 3 --max-spp 1024 --out conv", dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto rows = readCsv(dir / "conv" / "convergence.csv");
  ASSERT_GE(rows.size(), 3u * 8u);
  // Mean RMSE over repeats per spp.
  std::map<double, std::pair<double, int>> bySpp;
  for (auto& row : rows) {
    auto& e = bySpp[std::stod(row.at("spp"))];
    e.first += std::stod(row.at("rmse"));
    e.second += 1;
  }
  std::vector<double> spp, rmse;
  for (auto& [n, e] : bySpp)
    if (e.second == 3) {
      spp.push_back(n);
      rmse.push_back(e.first / 3);
    }
  ASSERT_GE(spp.size(), 8u);
  double slope = logLogSlope(spp, rmse);
  EXPECT_GE(slope, -0.7);
  EXPECT_LE(slope, -0.3);
  EXPECT_TRUE(fs::exists(dir / "conv" / "summary.md"));
  EXPECT_NE(slurp(dir / "conv" / "summary.md").find("| pt/point |"), std::string::npos);
  expectValidPng(dir / "conv" / "convergence.png");
  expectValidPng(dir / "conv" / "crops.png");
}

TEST(Converge, BadArgumentsAreRefused) {
  fs::path dir = fs::temp_directory_path() / "ember_converge_bad";
  fs::create_directories(dir);
  const std::string scene = fmt::format("'{}'", (kScenes / "explosion.json").string());
  for (const char* args : {"--techniques bdpt", "--storages u4", "--budget 0", "--max-depths 0", "--baseline nope",
                           "--reference missing.exr"}) {
    CliResult r = runEmber("converge " + scene + " --width 4 --height 4 --no-plots --out c " + args, dir);
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.err.find("error"), std::string::npos) << args << ": " << r.err;
  }
}

// Without a working plotting interpreter the CSV and summary are still written
// and the command succeeds with a warning.
TEST(Converge, WritesTheCsvWhenPlottingIsUnavailable) {
  fs::path dir = fs::temp_directory_path() / "ember_converge_noplot";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = fmt::format("'{}'", (kScenes / "explosion.json").string());
  CliResult r = runEmber("converge " + scene + " --width 4 --height 4 --estimators point --budget 0.2 --repeats 1 "
                         "--reference-spp 64 --out conv",
                         dir, "EMBER_PYTHON=/bin/false");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "conv" / "convergence.csv"));
  EXPECT_TRUE(fs::exists(dir / "conv" / "summary.md"));
  EXPECT_TRUE(fs::exists(dir / "conv" / "reference.exr"));
  EXPECT_FALSE(fs::exists(dir / "conv" / "convergence.png"));
  EXPECT_NE(r.err.find("plotting failed"), std::string::npos) << r.err;
}
