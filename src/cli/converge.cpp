// ember converge SCENE.json: error versus time of techniques and quality knobs
// against a reference (rendered here, or given), over independent seeds.
// Writes DIR/convergence.csv, DIR/summary.md, DIR/images/*.exr|png (the
// equal-time images) and, through tools/plot_convergence.py (matplotlib),
// DIR/convergence.png and DIR/crops.png.
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "analysis/convergence.h"
#include "cli/commands.h"
#include "cli/python.h"
#include "io/exr.h"
#include "light/environment_light.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/vdb_loader.h"
#include "volume/loading/volume_loading.h"

namespace ember::cli {
namespace {

struct ConvergeArgs {
  std::string scene, reference, out, techniques, estimators, weights, storages, filters, maxDepths, baseline, device;
  uint32_t referenceSpp = 4096, repeats = 3, maxSpp = 1u << 30;
  int64_t width = -1, height = -1;
  double budget = 10.0, targetRelMse = 1e-2;
  bool noPlots = false;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

template <class F>
std::vector<uint32_t> parseList(const std::string& flag, const std::string& list, uint32_t def, F parse) {
  if (list.empty()) return {def};
  std::vector<uint32_t> v;
  for (auto& item : splitList(list)) v.push_back(parse(flag, item));
  if (v.empty()) throw InputError(flag + ": empty list");
  return v;
}

uint32_t parseDepth(const std::string& where, const std::string& v) {
  char* end = nullptr;
  long long d = std::strtoll(v.c_str(), &end, 10);
  if (!end || *end || !(d == -1 || (d >= 1 && d < (long long)kUnboundedDepth)))
    throw InputError(fmt::format("{} {}: must be -1 (unbounded) or an integer >= 1", where, v));
  return d == -1 ? kUnboundedDepth : uint32_t(d);
}

std::string fileName(const std::string& label) {
  std::string s = label;
  for (char& c : s)
    if (c == '/') c = '_';
  return s;
}

void run(const ConvergeArgs& a) {
  Scene scene = loadScene(a.scene);
  overrideFilmSize(scene, "command line", a.width, a.height);
  if (!(a.budget > 0) || !std::isfinite(a.budget)) throw InputError("--budget must be > 0 seconds");
  if (a.repeats < 1 || a.repeats > 1000) throw InputError("--repeats must lie in [1, 1000]");
  if (a.referenceSpp < 1) throw InputError("--reference-spp must be >= 1");
  if (!(a.targetRelMse > 0)) throw InputError("--target-relmse must be > 0");

  // The configurations: every combination of the lists (defaults: the scene's).
  const IntegratorSpec& in = scene.integrator;
  auto techniques = parseList("--techniques", a.techniques, in.technique, parseTechnique);
  auto estimators = parseList("--estimators", a.estimators, in.estimator, parseEstimator);
  auto weights = parseList("--weights", a.weights, in.combinedWeight, parseCombinedWeight);
  auto storages = parseList("--storages", a.storages, scene.volume.storage, parseStorage);
  auto filters = parseList("--filters", a.filters, scene.volume.filter, parseFilter);
  auto depths = parseList("--max-depths", a.maxDepths, in.maxDepth, parseDepth);
  std::vector<ConvergenceConfig> configs;
  for (uint32_t t : techniques)
    for (uint32_t e : estimators)
      for (uint32_t w : weights)
        for (uint32_t st : storages)
          for (uint32_t f : filters)
            for (uint32_t d : depths) {
              if (e != EMBER_ESTIMATOR_COMBINED && w != weights.front()) continue;  // the weight is unused
              ConvergenceConfig c{"", t, e, w, st, f, d};
              c.label = fmt::format("{}/{}", techniqueName(t), estimatorName(e));
              if (weights.size() > 1 && e == EMBER_ESTIMATOR_COMBINED) c.label += fmt::format("/{}", combinedWeightName(w));
              if (storages.size() > 1) c.label += fmt::format("/{}", storageName(st));
              if (filters.size() > 1) c.label += fmt::format("/{}", filterName(f));
              if (depths.size() > 1) c.label += fmt::format("/depth{}", d);
              configs.push_back(c);
            }
  std::string baseline = a.baseline.empty() ? configs.front().label : a.baseline;
  bool found = false;
  for (auto& c : configs) found |= c.label == baseline;
  if (!found) throw InputError(fmt::format("--baseline {}: not one of the configurations", baseline));

  std::filesystem::path dir = a.out.empty() ? std::filesystem::path("out") / ("converge-" + scene.path.stem().string())
                                            : std::filesystem::path(a.out);
  std::filesystem::create_directories(dir / "images");

  auto warn = [](const std::string& m) { std::cerr << "ember: warning: " << m << "\n"; };
  for (auto& c : resolveGridNames(scene.volume)) std::cerr << "ember: " << c << "\n";
  VolumeField field = loadVolumeField(scene.volume, warn);
  auto environment = loadEnvironment(scene.path, scene.environment, warn);
  std::map<uint32_t, BrickGrid> grids;
  auto grid = [&](uint32_t storage) -> const BrickGrid& {
    auto it = grids.find(storage);
    if (it == grids.end()) it = grids.emplace(storage, buildBrickGrid(field, storage)).first;
    return it->second;
  };
  // Velocity blur's cells per storage (their p_V is dilated from that grid's).
  std::map<uint32_t, std::shared_ptr<const VelocityCells>> velocities;
  auto velocity = [&](uint32_t storage) {
    auto it = velocities.find(storage);
    if (it == velocities.end())
      it = velocities.emplace(storage, loadVelocity(scene.volume, grid(storage), field.temperatureRefine, scene.camera.shutter,
                                                    warn).cells).first;
    return it->second;
  };
  vkx::ContextOptions co;
  co.device = a.device;
  vkx::Context ctx(co);
  const RenderSettings base = settingsFromScene(scene, environment);

  // The reference: float storage, trilinear, deep paths, the scene's technique
  // and estimator, a seed no repeat uses.
  Image reference;
  if (!a.reference.empty()) {
    reference = readExr(a.reference);
    if (reference.width != scene.width || reference.height != scene.height)
      throw InputError(fmt::format("{}: reference is {}x{}, the film {}x{}", a.reference, reference.width,
                                   reference.height, scene.width, scene.height));
  } else {
    RenderSettings rs = base;
    rs.filter = EMBER_FILTER_TRILINEAR;
    uint32_t deepest = 0;
    for (uint32_t d : depths) deepest = std::max(deepest, d);
    rs.maxDepth = std::max<uint32_t>(64, deepest);
    rs.seed = 0x5EEDu;
    std::cerr << fmt::format("ember: reference: {} spp, {}/{}, float, trilinear, max depth {}\n", a.referenceSpp,
                             techniqueName(rs.technique), estimatorName(rs.estimator), depthName(rs.maxDepth));
    rs.velocity = velocity(EMBER_STORAGE_FLOAT);
    Renderer r(ctx, grid(EMBER_STORAGE_FLOAT), rs);
    auto t0 = std::chrono::steady_clock::now();
    for (uint32_t done = 0; done < a.referenceSpp;) {
      uint32_t n = std::min<uint32_t>(256, a.referenceSpp - done);
      r.renderSamples(done, n);
      done += n;
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reference = r.readImage();
    Attributes attr;
    attr["ember:spp"] = int(a.referenceSpp);
    attr["ember:seconds"] = float(secs);
    attr["ember:reference"] = std::string("rendered by ember converge");
    attr["ember:technique"] = std::string(techniqueName(rs.technique));
    attr["ember:estimator"] = std::string(estimatorName(rs.estimator));
    attr["ember:max_depth"] = int(rs.maxDepth);
    attr["ember:seed"] = int(rs.seed);
    attr["ember:scene"] = std::filesystem::absolute(scene.path).string();
    writeExr(dir / "reference.exr", reference, attr, true);
  }
  writePreviewPng(dir / "images" / "reference.png", reference, 0.0f);

  ConvergenceOptions opt;
  opt.budgetSeconds = a.budget;
  opt.repeats = a.repeats;
  opt.maxSpp = a.maxSpp;
  opt.baseSeed = scene.integrator.seed;
  std::vector<Checkpoint> all;
  for (const ConvergenceConfig& c : configs) {
    RenderSettings rs = base;
    rs.technique = c.technique;
    rs.estimator = c.estimator;
    rs.combinedWeight = c.combinedWeight;
    rs.filter = c.filter;
    rs.maxDepth = c.maxDepth;
    rs.velocity = velocity(c.storage);
    for (uint32_t r = 0; r < a.repeats; ++r) {
      Image final;
      auto points = measureConvergence(ctx, grid(c.storage), rs, c.label, reference, opt, r, r == 0 ? &final : nullptr);
      if (points.empty()) continue;
      const Checkpoint& last = points.back();
      std::cerr << fmt::format("ember: {} repeat {}: {} spp in {:.2f}s, relMSE {:.4g}\n", c.label, r, last.spp,
                               last.seconds, last.metrics.relMse);
      if (r == 0) {
        Attributes attr;
        attr["ember:spp"] = int(last.spp);
        attr["ember:seconds"] = float(last.seconds);
        attr["ember:configuration"] = c.label;
        writeExr(dir / "images" / (fileName(c.label) + ".exr"), final, attr, false);
        writePreviewPng(dir / "images" / (fileName(c.label) + ".png"), final, 0.0f);
      }
      all.insert(all.end(), points.begin(), points.end());
    }
    writeConvergenceCsv(dir / "convergence.csv", configs, all);  // after each configuration: partial results survive
  }

  std::string table = convergenceSummary(configs, all, baseline, a.targetRelMse);
  writeFileAtomically(
      dir / "summary.md",
      "# Convergence of " + scene.path.filename().string() + "\n\n" +
          fmt::format("{}x{}, {} s per configuration and repeat, {} repeats (seeds {}..{}), device {}.\n", scene.width,
                      scene.height, a.budget, a.repeats, opt.baseSeed, opt.baseSeed + a.repeats - 1, ctx.deviceName()) +
          (a.reference.empty() ? fmt::format("Reference: reference.exr, {} spp.\n\n", a.referenceSpp)
                               : fmt::format("Reference: {}.\n\n", a.reference)) +
          "Values at the end of the budget, means over repeats. The error of a knob is measured against the "
          "float/trilinear/deep reference, so its bias shows as a floor.\n\n" +
          table);
  std::cout << table;

  if (!a.noPlots) runPlotScript("plot_convergence.py", {dir.string(), "--baseline", baseline}, dir / "convergence.csv");
}

}  // namespace

void addConvergeCommand(CLI::App& app) {
  auto a = std::make_shared<ConvergeArgs>();
  CLI::App* c = app.add_subcommand("converge", "Measure error versus time of techniques and quality knobs");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("--reference", a->reference, "Reference EXR (default: render one, DIR/reference.exr)");
  c->add_option("--reference-spp", a->referenceSpp, "Samples per pixel of the rendered reference (default 4096)");
  c->add_option("--techniques", a->techniques, "Comma list of pt,nee,nee-rr,fnee,fnee-connected (default: the scene's)");
  c->add_option("--estimators", a->estimators, "Comma list of point,line,combined (default: the scene's)");
  c->add_option("--weights", a->weights, "Comma list of combined weights majorant,local,residual");
  c->add_option("--storages", a->storages, "Comma list of float,u16,u8");
  c->add_option("--filters", a->filters, "Comma list of trilinear,nearest");
  c->add_option("--max-depths", a->maxDepths, "Comma list of max depths");
  c->add_option("--budget", a->budget, "Render seconds per configuration and repeat (default 10)");
  c->add_option("--repeats", a->repeats, "Independent seeds per configuration (default 3)");
  c->add_option("--max-spp", a->maxSpp, "Stop a run at this spp even before the budget");
  c->add_option("--target-relmse", a->targetRelMse, "The summary's time-to-error column (default 0.01)");
  c->add_option("--baseline", a->baseline, "Configuration the efficiency ratios refer to (default: the first)");
  c->add_option("--width", a->width, "Film width");
  c->add_option("--height", a->height, "Film height");
  c->add_option("--out", a->out, "Output folder (default out/converge-<scene>)");
  c->add_option("--device", a->device, "Vulkan device index or name (default: lavapipe)");
  c->add_flag("--no-plots", a->noPlots, "Write the CSV and summary only");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli
