// ember study-1d: the seed's 1D study (supplemental Fig. 1) with ember's GPU
// estimators; writes DIR/study_1d.csv and, through tools/plot_study_1d.py,
// DIR/study_1d.png.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "analysis/study_1d.h"
#include "cli/commands.h"
#include "cli/python.h"
#include "io/exr.h"
#include "scene/scene.h"

namespace ember::cli {
namespace {

struct StudyArgs {
  std::string out = "out/study-1d", device;
  uint32_t samples = 32, side = 64, points = 16;
  bool noPlots = false;
};

void run(const StudyArgs& a) {
  if (a.samples < 1 || a.side < 2 || a.side > 1024 || a.points < 2 || a.points > 200)
    throw InputError("study-1d: --samples >= 1, --side in [2, 1024], --points in [2, 200]");
  std::filesystem::path dir = a.out;
  std::filesystem::create_directories(dir);
  vkx::ContextOptions co;
  co.device = a.device;
  vkx::Context ctx(co);
  std::string f = "profile,estimator,transmittance,density_scale,emission_scale,exact,mean,std_error,rmse,estimates,samples\n";
  uint32_t seed = 1;
  for (const Study1dProfile& p : study1dProfiles()) {
    for (uint32_t k = 0; k < a.points; ++k) {
      // log-spaced transmittance from 0.99 down to 1e-6
      double T = std::exp(std::log(0.99) + (std::log(1e-6) - std::log(0.99)) * k / (a.points - 1));
      for (const Study1dEstimator& e : study1dEstimators()) {
        Study1dPoint r = runStudy1d(ctx, p, T, e.estimator, e.combinedWeight, a.samples, a.side, seed++);
        f += fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.9g},{:.9g},{:.6g},{:.6g},{},{}\n", p.name, e.name, T,
                         r.densityScale, r.emissionScale, r.exact, r.mean, r.stdError, r.rmse, r.estimates, r.samples);
        std::cerr << fmt::format("ember: {:<12} T {:<10.3g} {:<18} mean {:.5f} +- {:.5f}  RMSE {:.4g}\n", p.name, T, e.name,
                                 r.mean, r.stdError, r.rmse);
      }
    }
  }
  const std::filesystem::path csv = dir / "study_1d.csv";
  writeFileAtomically(csv, f);
  if (!a.noPlots) runPlotScript("plot_study_1d.py", {dir.string()}, csv);
}

}  // namespace

void addStudy1dCommand(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* c = app.add_subcommand("study-1d", "The seed's 1D study of point / line / combined estimators");
  c->add_option("--out", a->out, "Output folder (default out/study-1d)");
  c->add_option("--samples", a->samples, "Samples per estimate (default 32, as the seed)");
  c->add_option("--side", a->side, "side^2 independent estimates per point (default 64)");
  c->add_option("--points", a->points, "Transmittance values from 0.99 to 1e-6 (default 16)");
  c->add_option("--device", a->device, "Vulkan device index or name (default: lavapipe)");
  c->add_flag("--no-plots", a->noPlots, "Write the CSV only");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli
