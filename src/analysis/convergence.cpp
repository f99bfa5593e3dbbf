#include "analysis/convergence.h"

#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "io/exr.h"

namespace ember {

std::vector<Checkpoint> measureConvergence(const vkx::Context& ctx, const BrickGrid& grid, RenderSettings settings,
                                           const std::string& label, const Image& reference,
                                           const ConvergenceOptions& options, uint32_t repeat, Image* finalImage) {
  settings.seed = options.baseSeed + repeat;
  Renderer renderer(ctx, grid, settings);
  // Warm-up: pipelines are created on first use; that is not rendering time.
  renderer.renderSamples(0, 1);
  renderer.clearFilm();
  std::vector<Checkpoint> out;
  uint32_t done = 0;
  double seconds = 0;
  auto render = [&](uint32_t count) {
    auto t0 = std::chrono::steady_clock::now();
    renderer.renderSamples(done, count);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    done += count;
  };
  auto record = [&] {
    Checkpoint c;
    c.label = label;
    c.repeat = repeat;
    c.seed = settings.seed;
    c.spp = done;
    c.seconds = seconds;
    c.metrics = compareImages(renderer.readImage(), reference);
    out.push_back(c);
  };
  // Doubling spp while the next doubling fits the budget, then one last step
  // sized by the measured time per sample so the run ends at the budget.
  uint32_t next = 1;
  while (done < options.maxSpp) {
    double perSample = done > 0 ? seconds / done : 0.0;
    uint32_t step = next - done;
    if (done > 0 && seconds + step * perSample > options.budgetSeconds) {
      double fit = (options.budgetSeconds - seconds) / perSample;
      step = uint32_t(std::min<double>(fit, options.maxSpp - done));
      if (step >= 1) {
        render(step);
        record();
      }
      break;
    }
    render(std::min(step, options.maxSpp - done));
    record();
    if (next > (1u << 30)) break;
    next *= 2;
  }
  if (finalImage) *finalImage = renderer.readImage();
  return out;
}

void writeConvergenceCsv(const std::filesystem::path& path, const std::vector<ConvergenceConfig>& configs,
                         const std::vector<Checkpoint>& checkpoints) {
  std::map<std::string, const ConvergenceConfig*> byLabel;
  for (auto& c : configs) byLabel[c.label] = &c;
  std::string f =
      "config,technique,estimator,combined_weight,storage,filter,max_depth,repeat,seed,spp,seconds,rmse,relmse,mean,"
      "reference_mean\n";
  for (const Checkpoint& p : checkpoints) {
    const ConvergenceConfig& c = *byLabel.at(p.label);
    f += fmt::format("{},{},{},{},{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.8g},{:.8g}\n", c.label,
                       techniqueName(c.technique), estimatorName(c.estimator), combinedWeightName(c.combinedWeight),
                       storageName(c.storage), filterName(c.filter), c.maxDepth, p.repeat, p.seed, p.spp, p.seconds,
                     p.metrics.rmse, p.metrics.relMse, p.metrics.meanA, p.metrics.meanB);
  }
  writeFileAtomically(path, f);
}

namespace {

struct Final {
  double spp = 0, seconds = 0, rmse = 0, mse = 0, relMse = 0, relMseSd = 0, timeToTarget = 0;
  int reached = 0, repeats = 0;
};

// Time at which one repeat's relMSE first falls to `target` (log-log
// interpolation between checkpoints), or < 0 when it never does.
double timeToReach(const std::vector<const Checkpoint*>& run, double target) {
  for (size_t i = 0; i < run.size(); ++i) {
    if (run[i]->metrics.relMse > target) continue;
    if (i == 0) return run[0]->seconds;
    double x0 = std::log(run[i - 1]->seconds), x1 = std::log(run[i]->seconds);
    double y0 = std::log(run[i - 1]->metrics.relMse), y1 = std::log(run[i]->metrics.relMse);
    if (!(y1 < y0) || !(run[i - 1]->seconds > 0)) return run[i]->seconds;
    return std::exp(x0 + (std::log(target) - y0) * (x1 - x0) / (y1 - y0));
  }
  return -1;
}

}  // namespace

std::string convergenceSummary(const std::vector<ConvergenceConfig>& configs, const std::vector<Checkpoint>& checkpoints,
                               const std::string& baseline, double targetRelMse) {
  std::map<std::string, Final> finals;
  for (const ConvergenceConfig& c : configs) {
    std::map<uint32_t, std::vector<const Checkpoint*>> runs;
    for (const Checkpoint& p : checkpoints)
      if (p.label == c.label) runs[p.repeat].push_back(&p);
    Final f;
    std::vector<double> rel;
    double ttt = 0;
    for (auto& [r, run] : runs) {
      if (run.empty()) continue;
      const Checkpoint& last = *run.back();
      f.spp += last.spp;
      f.seconds += last.seconds;
      f.rmse += last.metrics.rmse;
      f.mse += last.metrics.rmse * last.metrics.rmse;
      rel.push_back(last.metrics.relMse);
      double t = timeToReach(run, targetRelMse);
      if (t >= 0) {
        ++f.reached;
        ttt += t;
      }
      ++f.repeats;
    }
    if (f.repeats == 0) continue;
    double n = f.repeats;
    f.spp /= n;
    f.seconds /= n;
    f.rmse /= n;
    f.mse /= n;
    for (double v : rel) f.relMse += v / n;
    for (double v : rel) f.relMseSd += (v - f.relMse) * (v - f.relMse);
    f.relMseSd = rel.size() > 1 ? std::sqrt(f.relMseSd / (n - 1)) : 0.0;
    f.timeToTarget = f.reached ? ttt / f.reached : -1;
    finals[c.label] = f;
  }
  auto efficiency = [](const Final& f) { return f.mse > 0 && f.seconds > 0 ? 1.0 / (f.mse * f.seconds) : 0.0; };
  double base = finals.count(baseline) ? efficiency(finals[baseline]) : 0.0;
  std::string s = fmt::format(
      "| configuration | spp | seconds | RMSE | relMSE (+- sd over repeats) | time to relMSE {:g} | efficiency 1/(MSE*s) | "
      "vs {} |\n|---|---|---|---|---|---|---|---|\n",
      targetRelMse, baseline);
  for (const ConvergenceConfig& c : configs) {
    if (!finals.count(c.label)) continue;
    const Final& f = finals[c.label];
    std::string ttt = f.reached == f.repeats ? fmt::format("{:.3g} s", f.timeToTarget)
                      : f.reached ? fmt::format("{:.3g} s ({} of {} repeats)", f.timeToTarget, f.reached, f.repeats)
                                  : std::string("not reached");
    s += fmt::format("| {} | {:.0f} | {:.3g} | {:.4g} | {:.4g} +- {:.2g} | {} | {:.4g} | {:.3g}x |\n", c.label, f.spp,
                     f.seconds, f.rmse, f.relMse, f.relMseSd, ttt, efficiency(f), base > 0 ? efficiency(f) / base : 0.0);
  }
  return s;
}

double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0)) continue;
    double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  double d = n * sxx - sx * sx;
  return n >= 2 && d != 0 ? (n * sxy - sx * sy) / d : 0.0;
}

}  // namespace ember
