#include "cli/render_job.h"


#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analysis/image_error.h"
#include "analysis/replicate_error.h"
#include "cli/peak_memory.h"
#include "io/atomic_file.h"
#include "render/adaptive_sampling.h"
#include "render/progressive.h"
#include "render/renderer.h"
#include "scene/effects.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/grid_names.h"
#include "volume/vdb/vdb_loader.h"
#include "volume/loading/volume_loading.h"

namespace ember::cli {
namespace {

std::string formatDuration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

// Prints the device time per pass (--profile: where a sample's time goes,
// docs/performance.md "Where the time goes"); returns it as {pass: seconds}.
nlohmann::json reportProfile(const vkx::PassProfiler& prof, double renderSeconds) {
  nlohmann::json passSeconds = nlohmann::json::object();
  const double total = prof.totalSeconds();
  std::cerr << fmt::format("ember: profile: {:.2f} s of device time in passes ({:.0f}% of the render's {:.2f} s)\n", total,
                           renderSeconds > 0 ? 100.0 * total / renderSeconds : 0.0, renderSeconds);
  for (const auto& e : prof.entries()) {
    std::cerr << fmt::format("ember: profile: {:<24} {:>7} dispatches {:>8.3f} s {:>5.1f}%\n", e.pass, e.dispatches, e.seconds,
                             total > 0 ? 100.0 * e.seconds / total : 0.0);
    passSeconds[e.pass] = e.seconds;
  }
  if (prof.missed()) std::cerr << fmt::format("ember: profile: {} dispatches not timed (too many in one submit)\n", prof.missed());
  return passSeconds;
}

}  // namespace

// --samples A:B: the global sample indices [A, B) of every pixel (a shard of a
// render split across processes or machines; `ember merge` adds shards).
SampleRange parseSampleRange(const std::string& text) {
  const size_t colon = text.find(':');
  auto number = [&](const std::string& t) -> int64_t {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 10) return -1;
    return std::stoll(t);
  };
  const int64_t a = colon == std::string::npos ? -1 : number(text.substr(0, colon));
  const int64_t b = colon == std::string::npos ? -1 : number(text.substr(colon + 1));
  if (a < 0 || b < 0) throw InputError(fmt::format("--samples {}: must be A:B, two sample indices (e.g. 0:256)", text));
  if (!(a < b) || b > (int64_t(1) << 31))
    throw InputError(fmt::format("--samples {}: must have 0 <= A < B <= 2^31", text));
  return SampleRange{uint32_t(a), uint32_t(b)};
}

void checkOutputPath(const std::filesystem::path& out) {
  if (out.extension() != ".exr") throw InputError(out.string() + ": output must be an .exr file");
  std::filesystem::path dir = out.parent_path().empty() ? "." : out.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw OutputError(out.string() + ": output folder does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw OutputError(out.string() + ": output folder is not writable");
  if (std::filesystem::is_directory(out, ec)) throw OutputError(out.string() + ": is a directory");
}

void writeRenderOutput(const std::filesystem::path& out, const Image& image, const FilmState& film,
                       const RenderIdentity& identity, const Attributes& extra, bool withError, bool preview, float exposure) {
  Attributes attr;
  for (auto& [name, val] : identity.fields) attr["ember:" + name] = val;
  for (auto& [name, val] : extra) attr[name] = val;
  writeExr(out, image, attr, withError);
  writeFilmState(filmStatePath(out), film);
  if (preview) writePreviewPng(std::filesystem::path(out.string() + ".png"), image, exposure);
}

bool runRenderJob(const RenderJob& a, const Scene& frameScene) {
  Scene scene = frameScene;
  const std::vector<std::string> gridChoices = resolveGridNames(scene.volume);
  std::filesystem::path out = !a.out.empty()    ? std::filesystem::path(a.out)
                              : !a.resume.empty() ? std::filesystem::path(a.resume)
                                                  : std::filesystem::path(scene.path.stem().string() + ".exr");
  checkOutputPath(out);

  const bool tty = !a.quiet && ::isatty(STDERR_FILENO);
  auto warn = [](const std::string& m) { std::cerr << "ember: warning: " << m << "\n"; };
  const auto loadStart = std::chrono::steady_clock::now();
  VolumeLoadOptions lo;
  lo.cache = parseBrickCacheMode(a.cache, "--cache");
  lo.cacheDir = a.cacheDir;
  lo.shutter = scene.camera.shutter;
  LoadedVolume loaded = loadVolume(scene.volume, lo, warn);
  BrickGrid& grid = loaded.grid;
  const VolumeField& field = loaded.field;
  const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loadStart).count();
  const BrickGridStats& st = grid.stats;
  auto environment = loadEnvironment(scene.path, scene.environment, warn);
  // An empty grid (a simulation's first frames) was warned about and renders
  // black; a volume that has voxels but emits nothing is a scene mistake.
  const bool emits = std::max(st.maxValue[1], std::max(st.maxValue[2], st.maxValue[3])) > 0.0f;
  const std::string whyDark = emits ? "" : explainNoEmission(scene.volume, field);
  if (!field.empty() && !emits && !environment)
    throw InputError(scene.path.string() + ": the scene has no emission (volume.emission absent or zero) and no environment: it "
                     "renders black" + (whyDark.empty() ? "" : "; " + whyDark));
  if (!whyDark.empty()) warn(scene.path.string() + ": nothing emits: " + whyDark);
  vkx::ContextOptions co;
  co.device = a.device;
  co.allowOldDriver = a.allowOldDriver;
  vkx::Context ctx(co);
  RenderSettings rs = settingsFromScene(scene, environment);
  rs.velocity = loaded.velocity.cells;
  // Velocity blur reads a shifted lattice cell through whichever brick holds
  // it, and each quantised brick decodes its own block: a voxel on a brick
  // face would decode two ways (the point estimator -2.2% in a 1D model,
  // issue 30). Refused rather than biased.
  if (rs.advects() && grid.storage != EMBER_STORAGE_FLOAT)
    throw InputError(fmt::format("{}: volume.storage \"{}\" with velocity blur: quantised bricks decode a voxel on a brick face "
                                 "two ways under the shifted lookups (a bias); use \"float\" or no velocity blur",
                                 scene.path.string(), storageName(grid.storage)));
  // Test hook: pages of at most N voxel blocks (a small volume over many pages; tests/cli/faults_test.cpp).
  if (const char* pages = std::getenv("EMBER_TEST_VOXEL_PAGE_BLOCKS")) rs.voxelPageBlocks = std::stoull(pages);
  if (!a.quiet) {
    std::cerr << fmt::format("ember: {} ({}), {}x{}, {} spp, estimator {}\n", ctx.deviceName(), ctx.driverInfo(),
                             scene.width, scene.height, scene.integrator.spp, estimatorName(rs.estimator));
    for (auto& c : gridChoices) std::cerr << "ember: " << c << "\n";
    for (auto& e : sceneEffects(scene, grid.stats, environment.get(), loaded.velocity.cells.get(), loaded.velocity.grids)) std::cerr << "ember: " << formatEffect(e) << "\n";
  }
  if (a.kernel != "wavefront" && a.kernel != "compacted" && a.kernel != "megakernel")
    throw InputError(fmt::format("--kernel {}: must be wavefront, compacted or megakernel", a.kernel));
  rs.megakernel = a.kernel == "megakernel";
  rs.compactPaths = a.kernel == "compacted";
  rs.specialise = !a.generalKernel;
  if (a.wavePaths >= 0) {
    if (a.wavePaths < 1 || a.wavePaths > int64_t(1) << 30)
      throw InputError(fmt::format("--wave-paths {}: must lie in [1, 2^30]", a.wavePaths));
    rs.wavePaths = uint32_t(a.wavePaths);
  }
  // Everything the samples depend on (render/render_identity.h): a resumed
  // render must match it, and the image's metadata is written from it.
  const RenderIdentity identity = renderIdentity(rs, scene.volume, scene.environment, grid);
  // The samples of this film: [0, spp), or a shard's [A, B) (--samples).
  const SampleRange range = a.samples.empty() ? SampleRange{0, scene.integrator.spp} : parseSampleRange(a.samples);
  uint32_t firstSample = range.first;  // where this run starts (a resumed film holds [range.first, firstSample))
  uint32_t resumedUniformSpp = 0;      // --adaptive on a resumed uniform film: its spp
  double earlierSeconds = 0.0;         // a resumed film's rendering time
  FilmState state;
  if (!a.resume.empty()) {
    state = readFilmState(filmStatePath(a.resume));
    RenderIdentity saved;
    try {
      saved = RenderIdentity::parse(state.settings);
    } catch (const InputError&) {
      saved = {};
    }
    if (!saved.find("film_format"))
      throw InputError(fmt::format("--resume {}: its film was written by an older ember (film format 1, this one writes {}); "
                                   "render it again",
                                   a.resume, kFilmFormatVersion));
    if (*saved.find("film_format") != *identity.find("film_format"))
      throw InputError(fmt::format("--resume {}: its film is in film format {}, this ember reads format {}; render it again",
                                   a.resume, *saved.find("film_format"), kFilmFormatVersion));
    const std::string differences = describeDifferences(saved, identity);
    if (!differences.empty())
      throw InputError(fmt::format("--resume {}: it is another render: {}", a.resume, differences));
    if (!state.adaptive.empty() && !a.adaptive)
      throw InputError(fmt::format("--resume {}: an adaptive render (its pixels hold different sample counts): resume it "
                                   "with --adaptive --target-error E", a.resume));
    if (!state.adaptive.empty() && state.adaptive.tileSize != a.tileSize)
      throw InputError(fmt::format("--resume {}: adaptive in tiles of {} pixels, not {}", a.resume, state.adaptive.tileSize,
                                   a.tileSize));
    if (state.pixels.size() != size_t(rs.filmRect().width) * rs.filmRect().height)
      throw InputError(fmt::format("--resume {}: its film holds {} pixels, not the {}x{} of this render", a.resume,
                                   state.pixels.size(), rs.width, rs.height));
    // A film continues where its one range ends, inside the range asked for.
    if (state.ranges.size() != 1 || state.ranges[0].first != range.first)
      throw InputError(fmt::format("--resume {}: it holds samples {}, which is not the start of the range {} asked for{}",
                                   a.resume, describeRanges(state.ranges), describeRanges({range}),
                                   state.ranges.size() == 1 && state.ranges[0].first > 0
                                       ? fmt::format(" (a shard: resume it with --samples {}:B)", state.ranges[0].first)
                                       : ""));
    // The sums hold state.spp samples: a target below it would write a smaller
    // count over them (and a later resume would mix the two), so refuse it.
    const uint32_t heldEnd = state.ranges[0].end;
    if (range.end < heldEnd)
      throw InputError(fmt::format("--resume {}: it holds {} spp (samples {}), more than the samples {} asked for (--spp, "
                                   "--samples or integrator.spp); ask for up to {} or more",
                                   a.resume, state.spp, describeRanges(state.ranges), describeRanges({range}), heldEnd));
    if (range.end == heldEnd && !a.adaptive) {
      if (!a.quiet) std::cerr << fmt::format("ember: {} already holds samples {}; nothing to render\n", a.resume,
                                             describeRanges(state.ranges));
      return false;  // its image and film state stay as they are
    }
    firstSample = heldEnd;
    earlierSeconds = state.seconds;
    resumedUniformSpp = state.adaptive.empty() ? heldEnd : 0;
    if (!a.quiet) std::cerr << fmt::format("ember: resuming {} at sample {}\n", a.resume, firstSample);
  }

  checkRenderFitsMemory(ctx, rs, grid, scene.path.string());
  Renderer renderer(ctx, grid, rs);
  const double voxelMiB = double(grid.voxels.bytes()) / (1 << 20);
  const bool paged = grid.voxels.fileBacked() && renderer.poolInPlace();
  grid.voxels.release();  // the device's pages hold them now (on lavapipe: host memory too)
  if (a.profile) renderer.enableProfiling();
  if (firstSample > range.first) {
    renderer.loadFilm(state.pixels);
    state.pixels = {};  // the renderer holds the sums now
  }
  if (!a.quiet) {
    std::cerr << "ember: memory: " << describeMemory(renderer.plan()) << "\n";
    std::cerr << fmt::format("ember: voxel pool: {:.1f} MiB of {} storage in {} device buffer{} (read by device address{}); "
                             "volume loaded and bricked in {:.2f} s, peak memory so far {:.0f} MiB; brick cache: {}\n",
                             voxelMiB, storageName(grid.storage), renderer.voxelPageCount(),
                             renderer.voxelPageCount() == 1 ? "" : "s",
                             paged ? "; mapped from the brick cache in place, paged in and out by the OS" : "", loadSeconds, peakMemoryMiB(), loaded.cache);
  }

  ProgressiveOptions po;
  po.firstSample = firstSample;
  po.spp = range.end;
  po.timeLimit = a.time;
  po.writeEvery = a.writeEvery;
  po.stop = a.stop;

  // --target-error (analysis/replicate_error.h): the film's two replicates
  // estimate its error, and the render stops once the estimate's upper bound
  // is at or below the target (at kTargetMinSpp or more). Each check lands
  // where the last one predicts the bound meets the target, on the sample
  // grid (m 2^k, m in 8..15: even counts, equal replicates), at most a
  // doubling on. The prediction uses the rate the last two estimates fell at
  // (e ~ spp^-a, a in [0.5, 2]: QMC on smooth pixels falls faster than Monte
  // Carlo's 0.5, measured 1.85 on the jittered exact integrator), 0.5 before.
  struct TargetCheck {
    ErrorEstimate estimate;     // at the last check
    uint32_t atSpp = 0;
    double seconds = 0.0;
    double previousError = NAN; // the estimate at the check before
    uint32_t previousSpp = 0;
  } err;
  constexpr uint32_t kTargetMinSpp = 16;
  if (a.targetError > 0.0 && !a.adaptive) {
    po.firstCheck = roundUpToSampleGrid(std::max<uint64_t>(kTargetMinSpp, uint64_t(firstSample) + 1));
    po.atCheck = [&](const Progress& p) -> uint32_t {
      const uint32_t n = p.samplesDone;
      err.previousError = err.estimate.error;
      err.previousSpp = err.atSpp;
      err.estimate = estimateFilmError(renderer.film(), rs.filmRect().width);
      err.atSpp = n;
      err.seconds = p.seconds;
      if (err.estimate.valid() && err.estimate.upper <= a.targetError) return 0;
      double rate = 0.5;
      if (err.previousSpp > 0 && err.previousError > err.estimate.error && err.estimate.error > 0)
        rate = std::clamp(std::log(err.previousError / err.estimate.error) / std::log(double(n) / err.previousSpp), 0.5, 2.0);
      const double need = err.estimate.valid() ? double(n) * std::pow(err.estimate.upper / a.targetError, 1.0 / rate) : 2.0 * n;
      const uint64_t next = uint64_t(std::clamp(std::ceil(need), double(n) + 1.0, 2.0 * n));
      // Where QMC gains (the replicates' error well under the samples' own
      // spread), the error is lowest where each replicate holds a power of
      // two (a net) and can be higher just past one: check there.
      const bool nets = err.estimate.valid() && err.estimate.error < 0.7 * err.estimate.independent;
      uint64_t power = 16;
      while (power < next) power *= 2;
      return nets && power <= 2u * uint64_t(n) ? uint32_t(power) : roundUpToSampleGrid(next);
    };
  }

  uint32_t writtenSpp = firstSample - range.first;  // spp of the image and film state on disk (a resumed one's until the first write)
  // The image and film state of samples `held` of every pixel, or with
  // `adaptive` of [0, n) of each pixel, n its tile's (held is [0, the largest n)).
  auto writeImage = [&](SampleRange held, double seconds, const AdaptiveFilm* adaptive) {
    Image img = renderer.readImage();
    FilmState saved;
    saved.pixels = renderer.film();
    if (adaptive) {
      held = {0, 0};
      for (const auto& f : saved.pixels) held.end = std::max(held.end, uint32_t(f.samples));
    }
    // What is not identity: progress and provenance.
    Attributes attr;
    attr["ember:spp"] = int(held.count());
    attr["ember:samples"] = describeRanges({held});
    if (adaptive) {
      double least = 1e300, most = 0, sum = 0;
      for (const auto& f : saved.pixels) least = std::min(least, f.samples), most = std::max(most, f.samples), sum += f.samples;
      const double mean = saved.pixels.empty() ? 0.0 : sum / double(saved.pixels.size());
      attr["ember:spp"] = int(std::lround(mean));
      attr["ember:samples"] = fmt::format("adaptive: [0, n) of each pixel, n {:.0f} to {:.0f} (mean {:.1f}) in tiles of {}", least,
                                          most, mean, adaptive->tileSize);
      attr["ember:adaptive_tile"] = int(adaptive->tileSize);
      saved.adaptive = *adaptive;
    }
    attr["ember:seconds"] = float(earlierSeconds + seconds);
    attr["ember:scene"] = std::filesystem::absolute(scene.path).string();
    attr["ember:volume.file"] = scene.volume.file.string();
    attr["ember:device"] = ctx.deviceName();
    if (a.targetError > 0.0) attr["ember:target_error"] = float(a.targetError);
    // The film's own error estimate (both replicates hold samples in every pixel): every image says it.
    const ErrorEstimate written = rs.estimatesError() ? estimateFilmError(saved.pixels, rs.filmRect().width) : ErrorEstimate{};
    if (written.valid()) {
      attr["ember:estimated_error"] = float(written.error);
      attr["ember:estimated_error_bound"] = float(written.upper);
    }
    saved.width = rs.filmRect().width;
    saved.height = rs.filmRect().height;
    saved.spp = held.count();
    saved.ranges = {held};
    saved.seconds = earlierSeconds + seconds;
    saved.settings = identity.serialise();
    writeRenderOutput(out, img, saved, identity, attr, a.withError, !a.noPreview, float(a.exposure));
    writtenSpp = held.count();
  };
  auto write = [&](const Progress& p) {
    if (p.samplesDone == range.first) return;  // stopped before any sample: keep whatever OUT holds
    writeImage({range.first, p.samplesDone}, p.seconds, nullptr);
  };
  auto progress = [&](const Progress& p) {
    if (a.progressLines)
      std::cout << fmt::format("progress {} {} {:.3f}\n", p.samplesDone - range.first, p.samplesTarget - range.first, p.seconds)
                << std::flush;
    if (!tty) return;
    double frac = double(p.samplesDone - range.first) / double(p.samplesTarget - range.first);
    if (a.time > 0) frac = std::max(frac, std::min(1.0, p.seconds / a.time));
    double eta = frac > 0 ? p.seconds * (1 - frac) / frac : NAN;
    std::string error;
    if (a.targetError > 0.0) {
      // Error falls as 1/sqrt(spp): the target needs (estimated / target)^2 times the samples so far.
      frac = 0.0;
      eta = NAN;
      if (err.estimate.valid()) {
        const double need = std::max(1.0, std::pow(err.estimate.upper / a.targetError, 2.0));
        frac = std::min(1.0, 1.0 / need);
        eta = err.seconds * need - p.seconds;
        error = fmt::format("  error {:.3g}, bound {:.3g} (target {:.3g})", err.estimate.error, err.estimate.upper, a.targetError);
      }
    }
    int bar = int(frac * 30);
    std::cerr << fmt::format("\r[{:<30}] {}/{} spp  {:.3g} Msamples/s{}  ETA {}   ", std::string(size_t(bar), '#'),
                             p.samplesDone - range.first, p.samplesTarget - range.first, p.samplesPerSecond * 1e-6,
                             error, formatDuration(std::isnan(eta) ? eta : std::max(0.0, eta)))
              << std::flush;
  };
  // --adaptive: the pilot, the plan, its rounds (render/adaptive_sampling.h).
  AdaptiveFilm adaptiveState = std::move(state.adaptive);
  AdaptiveResult ar;
  AdaptiveOptions ao;
  ao.targetError = a.targetError;
  ao.tileSize = a.tileSize;
  ao.maxSpp = range.end;
  ao.timeLimit = a.time;
  ao.writeEvery = a.writeEvery;
  ao.stop = a.stop;
  auto adaptiveProgress = [&](const AdaptiveProgress& p) {
    if (a.progressLines)
      std::cout << fmt::format("progress {} {} {:.3f}\n", p.samplesDone, p.samplesPlanned, p.seconds) << std::flush;
    if (!tty) return;
    const double frac = p.samplesPlanned ? double(p.samplesDone) / double(p.samplesPlanned) : 0.0;
    const double eta = frac > 0 ? p.seconds * (1 - frac) / frac : NAN;
    std::cerr << fmt::format("\r[{:<30}] {:.1f} of {:.1f} spp planned (mean){}  error {} (target {:.3g})  ETA {}   ",
                             std::string(size_t(std::min(1.0, frac) * 30), '#'), double(p.samplesDone) / rs.filmRect().width / rs.filmRect().height,
                             double(p.samplesPlanned) / rs.filmRect().width / rs.filmRect().height,
                             p.refinements ? fmt::format(", stage {}", p.refinements + 1) : "",
                             std::isnan(p.estimatedError) ? std::string("?") : fmt::format("{:.3g}", p.estimatedError),
                             a.targetError, formatDuration(eta))
              << std::flush;
  };
  auto adaptiveCheckpoint = [&](const AdaptiveProgress& p) {
    if (p.samplesDone == p.samplesAtStart) return;  // nothing rendered in this run: keep whatever OUT holds
    writeImage({}, p.seconds, &adaptiveState);
  };
  ProgressiveResult r;
  try {
    if (a.adaptive) {
      ar = renderAdaptive(renderer, ao, adaptiveState, resumedUniformSpp, adaptiveProgress, adaptiveCheckpoint);
      r.spp = ar.maxSpp;
      r.seconds = ar.seconds;
      r.stopped = ar.stopped;
      r.converged = ar.met;
    } else {
      r = renderProgressive(renderer, po, progress, write);
    }
  } catch (const vkx::DeviceLost& e) {
    if (tty) std::cerr << "\n";
    // Every write is atomic: what is on disk is a whole image of writtenSpp samples.
    throw std::runtime_error(writtenSpp > 0 ? fmt::format("{}; {} keeps the last image written, {} spp: continue it with "
                                                          "--resume {}", e.what(), out.string(), writtenSpp, out.string())
                                            : fmt::format("{}; no image was written", e.what()));
  }
  if (tty) std::cerr << "\n";
  FilmTotals t = renderer.totals();
  // Rates of this run only: a resumed film also holds the earlier run's samples and steps
  // (this run's steps are taken as its share of the samples).
  const double share = a.adaptive ? (ar.samples ? double(ar.samplesThisRun) / double(ar.samples) : 0.0)
                     : r.spp > range.first ? double(r.spp - std::min(r.spp, firstSample)) / double(r.spp - range.first) : 0.0;
  t.samples = uint64_t(double(t.samples) * share + 0.5);
  t.steps *= share;
  double sps = r.seconds > 0 ? double(t.samples) / r.seconds : 0.0;
  const bool summary = !a.quiet || !tty;
  if (summary)
    std::cerr << fmt::format("ember: {} spp in {:.2f}s ({:.3g} Msamples/s, {:.3g} Gsteps/s){}{} -> {}\n",
                             a.adaptive ? fmt::format("adaptive {:.1f} (mean; {} to {})", ar.meanSpp, ar.minSpp, ar.maxSpp)
                             : a.samples.empty() ? fmt::format("{}", r.spp) : fmt::format("samples {}", describeRanges({{range.first, r.spp}})),
                             r.seconds,
                             sps * 1e-6, r.seconds > 0 ? t.steps / r.seconds * 1e-9 : 0.0,
                             t.nonFinite ? fmt::format(", {} non-finite samples skipped", t.nonFinite) : "",
                             r.stopped ? " (interrupted)" : "", out.string());
  if (a.adaptive) {
    const std::string estimate = fmt::format(
        "estimated error {:.3g} +- {:.2g}, bound {:.3g} (its worst {}-pixel tile {:.3g}); pilot {:.2f} s{}{}", ar.estimate.error,
        ar.estimate.standardError, ar.estimate.upper, a.tileSize, ar.worstTileError, ar.pilotSeconds,
        fmt::format(", {} stage{}", ar.refinements + 1, ar.refinements ? "s" : ""),
        ar.pilotSkipped ? fmt::format("; rendered uniformly: its first check ({:.0f} spp) predicted too few samples for a pilot "
                                      "to pay", ar.firstCheckSpp)
        : ar.uniform && ar.pilotSeconds > 0
            ? fmt::format("; rendered uniformly: the plan with its pilot would have taken {:.2f}x a uniform render's time",
                          1.0 / ar.planSpeedup)
        : ar.uniform ? "; met at its uniform first check"
                     : "");
    if (r.converged) {
      if (summary) std::cerr << fmt::format("ember: target error {:.3g} reached: {}\n", a.targetError, estimate);
    } else if (!r.stopped) {
      std::cerr << fmt::format("ember: warning: target error {:.3g} not reached: {}; {} spp was the limit (--spp, --time)\n",
                               a.targetError, estimate, range.end);
    }
  } else if (a.targetError > 0.0) {
    if (!r.converged && r.spp > err.atSpp) {  // the estimate of what was rendered, past the last check
      err.estimate = estimateFilmError(renderer.film(), rs.filmRect().width);
      err.atSpp = r.spp;
    }
    const std::string estimate = err.estimate.valid()
        ? fmt::format("estimated error {:.3g} +- {:.2g}, bound {:.3g} at {} spp (two independent replicates)", err.estimate.error,
                      err.estimate.standardError, err.estimate.upper, err.atSpp)
        : std::string("no error estimate yet (it needs a sample of each replicate in every pixel)");
    if (r.converged) {
      if (summary) std::cerr << fmt::format("ember: target error {:.3g} reached: {}\n", a.targetError, estimate);
    } else if (!r.stopped) {
      std::cerr << fmt::format("ember: warning: target error {:.3g} not reached: {}; {} spp was the limit (--spp, --time)\n",
                               a.targetError, estimate, r.spp);
    }
  }
  // Both are biases the image cannot show: say them even with --quiet.
  if (t.nonFinite && !summary) std::cerr << fmt::format("ember: warning: {} non-finite samples were skipped\n", t.nonFinite);
  if (t.cutWalks)
    std::cerr << fmt::format("ember: warning: {} tracking walks reached the step limit ({} tentative collisions) and were cut "
                             "short, biasing their samples (an extreme majorant? see docs/design.md)\n",
                             t.cutWalks, rs.maxSteps);
  if (t.aboveMajorant)
    std::cerr << fmt::format("ember: warning: {} velocity-blurred lookups read a density above their cell's majorant, "
                             "biasing their samples (docs/design.md \"Velocity blur\")\n",
                             t.aboveMajorant);
  const nlohmann::json passSeconds = renderer.profiler() ? reportProfile(*renderer.profiler(), r.seconds) : nlohmann::json();
  if (!a.statsJson.empty()) {
    nlohmann::json j = {{"spp", r.spp - range.first},
                        {"samples", {range.first, r.spp}},
                        {"seconds", r.seconds},
                        {"samples_per_second", sps},
                        {"steps_per_second", r.seconds > 0 ? t.steps / r.seconds : 0.0},
                        {"steps_per_sample", t.samples ? t.steps / double(t.samples) : 0.0},
                        {"non_finite_samples", t.nonFinite},
                        {"cut_walks", t.cutWalks},
                        {"above_majorant", t.aboveMajorant},
                        {"largest_sample", t.largestSample},
                        {"width", rs.width},
                        {"height", rs.height},
                        {"estimator", estimatorName(rs.estimator)},
                        {"technique", techniqueName(rs.technique)},
                        {"kernel", a.kernel},
                        {"effects", renderer.effects()},
                        {"pipeline_seconds", renderer.pipelineSeconds()},
                        {"device", ctx.deviceName()},
                        {"driver", ctx.driverInfo()},
                        {"interrupted", r.stopped},
                        {"load_seconds", loadSeconds},
                        {"brick_cache", loaded.fromCache ? "used" : loaded.cache.substr(0, loaded.cache.find(' '))}};
    if (renderer.profiler()) j["pass_seconds"] = passSeconds;
    if (a.targetError > 0.0) {
      j["target_error"] = a.targetError;
      j["target_met"] = r.converged;
      auto number = [](double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); };
      j["estimated_error"] = number(err.estimate.error);
      j["estimated_error_se"] = number(err.estimate.standardError);
      j["estimated_error_bound"] = number(err.estimate.upper);
      j["estimated_error_independent"] = number(err.estimate.independent);
      j["estimated_error_spp"] = err.atSpp;
    }
    if (a.adaptive) {
      j["adaptive"] = {{"tile_size", a.tileSize},      {"mean_spp", ar.meanSpp},
                       {"min_spp", ar.minSpp},          {"max_spp", ar.maxSpp},
                       {"pilot_spp", ar.pilotSeconds > 0 ? kPilotSpp : 0u},        {"pilot_seconds", ar.pilotSeconds},
                       {"refinements", ar.refinements}, {"worst_tile_error", ar.worstTileError},
                       {"plan_speedup", ar.planSpeedup}, {"uniform", ar.uniform},
                       {"pilot_skipped", ar.pilotSkipped}, {"first_check_spp", ar.firstCheckSpp}};
      j["spp"] = ar.meanSpp;
      j["samples"] = ar.samples;
      auto number = [](double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); };
      j["estimated_error"] = number(ar.estimate.error);
      j["estimated_error_se"] = number(ar.estimate.standardError);
      j["estimated_error_bound"] = number(ar.estimate.upper);
      j["estimated_error_spp"] = nlohmann::json();
    }
    writeFileAtomically(a.statsJson, j.dump(2) + "\n");
  }
  return r.stopped;
}

}  // namespace ember::cli
